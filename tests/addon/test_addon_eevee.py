"""EEVEE, headless (the decal edge and the heat map claim it): the per-pixel heat map's iso-lines and the
decal's pixel-sharp edge rendered with EEVEE, the same closed-form checks as the Cycles tests.

EEVEE runs here without a display on Mesa's software OpenGL 4.5 (llvmpipe) through EGL: Blender prints
a few EGL_BAD_MATCH errors while it looks for a context, then finds one. With its defaults (shadows,
ray tracing, 64 samples) a 64 x 48 render of the default cube takes about 2 minutes on this 2-core
machine; with shadows and ray tracing off and few samples the first render takes ~20 s (shader
compilation) and later ones a few seconds, so these tests keep to that."""

from sc_harness import in_blender


@in_blender
def test_eevee_heat_material_shows_the_iso_lines_at_the_closed_form_places():
    from test_addon_heatmap_material import iso_lines_at_closed_form_places

    iso_lines_at_closed_form_places("EEVEE", 4)


@in_blender
def test_eevee_decal_edge_lies_on_the_projected_geodesic_sides():
    from test_addon_decal_edge import _edge_deviation, _note, _place_on_sphere, _placed, _render

    ob = _place_on_sphere()
    c, corners = _placed(ob)
    d, count, contrast = _edge_deviation(*_render(ob, c, 200, 150, 4, corners, engine="EEVEE"))
    assert contrast > 0.4 and count > 250
    _note(
        f"EEVEE rectangle edge vs projected geodesic sides: {count} crossings, max {d.max():.2f} px, "
        f"mean {d.mean():.2f} px"
    )
    assert d.max() <= 1.5, d.max()
