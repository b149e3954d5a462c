"""Scripts give the polygon directly to Set Polygon and Compute (vertex indices, or
world-space locations snapped onto the surface: corners on the faces), and every corner-based
operator works with a stored surface-point polygon (from locations or from Place Decal); the panel
says where the polygon came from. References are closed forms on flat sheets (planar reproduction:
sum_i b_i(p) x_i = p; linear precision for attributes; similarity invariance for Correspond), not
the add-on's own output."""

from sc_harness import in_blender


def _square_locations(ob, r=0.55, lift=0.2, turn=0.3):
    """World locations above a turned square on the sheet (off the vertices: corners on faces)."""
    import numpy as np

    m = np.array(ob.matrix_world)
    a = turn + np.pi / 4 + np.pi / 2 * np.arange(4)
    local = np.c_[r * np.sqrt(2) * np.cos(a), r * np.sqrt(2) * np.sin(a), np.full(4, lift)]
    world = local @ m[:3, :3].T + m[:3, 3]
    on_sheet = np.c_[local[:, :2], np.zeros(4)] @ m[:3, :3].T + m[:3, 3]
    return [tuple(p) for p in world], on_sheet


def _weights(B, ob, n):
    import numpy as np

    return np.stack([B.attr(ob, f"surface_coord_{i}")[0].ravel() for i in range(n)], 1)


@in_blender
def test_compute_takes_corner_locations_as_exact_surface_points_and_reproduces_the_plane():
    import bpy
    import numpy as np
    import sc_blender as B

    sel = B.ext("addon.selection")
    ob = B.grid(17, 17)
    ob.location = (1.0, 2.0, 0.5)
    bpy.context.view_layer.update()
    assert ob.mode == "OBJECT" and "surface_coord_corner" not in ob.data.attributes
    locs, want = _square_locations(ob)
    assert bpy.ops.mesh.surface_coords_compute(corner_locations=[{"name": "", "co": p} for p in locs]) == {
        "FINISHED"
    }
    pts = sel.stored_points(ob.data)
    assert pts is not None and sel.polygon_source(ob.data) == "LOCATIONS"
    V, F = B.positions(ob, True), B.triangles(ob)
    got = np.array([np.asarray(p.barycentric) @ V[F[p.face]] for p in pts])
    np.testing.assert_allclose(got, want, atol=1e-6)  # the closest points: straight below
    assert min(np.linalg.norm(V - g, axis=1).min() for g in got) > 1e-3, "a corner snapped to a vertex"
    # planar reproduction on the flat sheet: sum_i b_i(p) x_i = p for every vertex inside
    inside = B.attr(ob, "surface_coord_inside")[0].ravel().astype(bool)
    assert inside.sum() > 40
    W = _weights(B, ob, 4)[inside].astype(np.float64)
    np.testing.assert_allclose(W.sum(1), 1.0, atol=1e-6)
    np.testing.assert_allclose(W @ got, V[inside], atol=2e-6)
    # the same through corner_vertices (no Set Polygon, no Edit Mode)
    quad = [B.nearest_vertex(ob, p) for p in ((-0.6, -0.6, 0), (0.6, -0.6, 0), (0.6, 0.6, 0), (-0.6, 0.6, 0))]
    assert bpy.ops.mesh.surface_coords_compute(corner_vertices=[{"name": "", "index": v} for v in quad]) == {
        "FINISHED"
    }
    assert list(sel.stored_polygon(ob.data)) == quad and sel.polygon_source(ob.data) == "VERTICES"
    assert sel.stored_points(ob.data) is None, "one polygon is stored at a time"
    inside = B.attr(ob, "surface_coord_inside")[0].ravel().astype(bool)
    np.testing.assert_allclose(_weights(B, ob, 4)[inside] @ V[quad], V[inside], atol=2e-6)


@in_blender
def test_corner_inputs_say_what_to_fix_and_store_nothing():
    import bpy
    import sc_blender as B
    import sc_userdata as U

    B.grid(12, 12)
    before = U.user_data()
    for op in (bpy.ops.mesh.surface_coords_compute, bpy.ops.mesh.surface_coords_set_polygon):
        B.expect_error(
            lambda op=op: op(
                corner_locations=[{"name": "", "co": p} for p in ((0, 0, 0), (0.5, 0, 0), (0, 0.5, 9.0))]
            ),
            "corner 2's location on (or near) the surface",
        )
        B.expect_error(
            lambda op=op: op(
                corner_locations=[
                    {"name": "", "co": p} for p in ((0.1, 0.1, 0.3), (0.5, 0, 0), (0.1, 0.1, -0.2))
                ]
            ),
            "distinct corners",
            "locations 0 and 2",
        )
        B.expect_error(
            lambda op=op: op(corner_vertices=[{"name": "", "index": v} for v in (3, 40, 3)]),
            "distinct corners",
        )
        B.expect_error(
            lambda op=op: op(
                corner_vertices=[{"name": "", "index": 3}],
                corner_locations=[{"name": "", "co": (0, 0, 0)}] * 3,
            ),
            "not both",
        )
        B.expect_error(
            lambda op=op: op(corner_locations=[{"name": "", "co": (0, 0, 0)}, {"name": "", "co": (1, 0, 0)}]),
            "3 or more corners",
        )
    U.assert_same(before, U.user_data())


@in_blender
def test_operators_work_on_a_surface_point_polygon_from_locations():
    """Decal, Colors (corner colours and any attribute), Show, Reorder on corners that lie on faces."""
    import bpy
    import numpy as np
    import sc_blender as B

    sel = B.ext("addon.selection")
    core = B.ext("core")
    ob = B.grid(17, 17)
    locs, want = _square_locations(ob, r=0.5, turn=0.2)
    assert bpy.ops.mesh.surface_coords_set_polygon(
        corner_locations=[{"name": "", "co": p} for p in locs]
    ) == {"FINISHED"}
    assert "surface_coord_corner" not in ob.data.attributes
    assert bpy.ops.mesh.surface_coords_show.poll() and bpy.ops.mesh.surface_coords_decal.poll()
    V, F = B.positions(ob, True), B.triangles(ob)
    # Decal: the UV map is core's decal of core's coordinates for those surface points
    assert bpy.ops.mesh.surface_coords_decal(use_material=False) == {"FINISHED"}
    pts = sel.stored_points(ob.data)
    ref = core.surface_coordinates(V, F, pts)
    uv = np.empty(len(ob.data.loops) * 2, np.float32)
    ob.data.uv_layers["SurfaceDecal"].uv.foreach_get("vector", uv)
    lv = np.empty(len(ob.data.loops), np.int32)
    ob.data.loops.foreach_get("vertex_index", lv)
    want_uv = dict(zip(ref.vertices.tolist(), core.decal_uv(ref.weights)))
    hits = np.flatnonzero(np.isin(lv, ref.vertices))
    assert len(hits) > 100
    for k in hits:
        assert np.allclose(uv.reshape(-1, 2)[k], want_uv[int(lv[k])], atol=1e-5)
    # Colors from any attribute: f = 3x - 2y + 1 is linear, so the interpolation reproduces it exactly
    # (the corner values are read on the faces the corners lie on)
    f = 3 * V[:, 0] - 2 * V[:, 1] + 1
    a = ob.data.attributes.new("height", "FLOAT", "POINT")
    a.data.foreach_set("value", f.astype(np.float32))
    assert bpy.ops.mesh.surface_coords_colors(source="ATTRIBUTE", attribute="height") == {"FINISHED"}
    out = B.attr(ob, "height_surface")[0].ravel()
    np.testing.assert_allclose(out[ref.vertices], f[ref.vertices], atol=2e-5)
    # corner colours
    cols = [(1, 0, 0, 1), (0, 1, 0, 1), (0, 0, 1, 1), (1, 1, 0, 1)]
    assert bpy.ops.mesh.surface_coords_colors(corner_colors=[{"name": "", "color": c} for c in cols]) == {
        "FINISHED"
    }
    got = B.attr(ob, "SurfaceColors")[0][ref.vertices]
    np.testing.assert_allclose(got, ref.weights @ np.array(cols, float), atol=1e-5)
    # Show: coordinate 2 as the heat map, its sides drawn
    assert bpy.ops.mesh.surface_coords_show(index=2) == {"FINISHED"}
    np.testing.assert_allclose(
        B.attr(ob, "surface_coord_2")[0].ravel()[ref.vertices], ref.weights[:, 2], atol=1e-6
    )
    # Reorder: the coordinates follow the corners (renumbered, not recomputed)
    w_before = _weights(B, ob, 4).copy()
    assert bpy.ops.mesh.surface_coords_reorder(first=1, reverse=True) == {"FINISHED"}
    new = sel.stored_points(ob.data)
    order = [1, 0, 3, 2]
    assert new == [pts[i] for i in order] and sel.polygon_source(ob.data) == "LOCATIONS"
    np.testing.assert_allclose(_weights(B, ob, 4), w_before[:, order], atol=0)
    # Clear removes the stored surface points with the rest
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    assert sel.stored_corners(ob.data) is None
    assert "surface_coords_corner_points" not in ob.data and "surface_coords_polygon_source" not in ob.data


@in_blender
def test_correspond_maps_surface_point_polygons_by_the_similarity_between_them():
    """Two flat sheets, polygons given by locations related by a similarity S (scale 1.5, turn,
    shift): mean value coordinates are similarity invariant, so every From vertex maps to S(p)."""
    import bpy
    import numpy as np
    import sc_blender as B

    src = B.grid(17, 17, name="From")
    dst = B.grid(25, 25, name="To")
    dst.location = (4.0, 0.5, 0.0)
    dst.rotation_euler = (0.0, 0.0, 0.4)
    dst.scale = (1.5, 1.5, 1.5)
    bpy.context.view_layer.update()
    quad = np.array([(-0.5, -0.45, 0.0), (0.55, -0.5, 0.0), (0.5, 0.5, 0.0), (-0.45, 0.55, 0.0)])
    Sm = np.array(dst.matrix_world)

    def S(p):
        return p @ Sm[:3, :3].T + Sm[:3, 3]

    B.activate(src)
    assert bpy.ops.mesh.surface_coords_set_polygon(
        corner_locations=[{"name": "", "co": tuple(p)} for p in quad]
    ) == {"FINISHED"}
    B.activate(dst)
    assert bpy.ops.mesh.surface_coords_set_polygon(
        corner_locations=[{"name": "", "co": tuple(S(p))} for p in quad]
    ) == {"FINISHED"}
    src.select_set(True)
    assert bpy.ops.object.surface_coords_correspond(marker_count=0) == {"FINISHED"}
    inside = B.attr(src, "surface_corr_inside")[0].ravel().astype(bool)
    assert inside.sum() > 60
    got = B.attr(src, "surface_corr_point")[0][inside]
    np.testing.assert_allclose(got, S(B.positions(src, True)[inside]), atol=1e-4)


@in_blender
def test_place_decal_stores_its_polygon_for_the_other_operators_and_the_panel_says_so():
    import bpy
    import numpy as np
    import sc_blender as B
    import test_addon_interface as TI

    sel = B.ext("addon.selection")
    coords = B.ext("addon.coords")
    polygon_state = B.ext("addon.ui.polygon_state")
    ob = B.grid(24, 24)
    quad = [B.nearest_vertex(ob, p) for p in ((-0.6, -0.6, 0), (0.6, -0.6, 0), (0.6, 0.6, 0), (-0.6, 0.6, 0))]
    assert bpy.ops.mesh.surface_coords_set_polygon(
        corner_vertices=[{"name": "", "index": v} for v in quad]
    ) == {"FINISHED"}
    assert "From vertex indices (script)" in TI.labels(TI.panel_log())
    assert bpy.ops.mesh.surface_coords_place_decal(
        output="MATERIAL",
        use_cursor=False,
        location=(0.1, 0.05, 0.2),
        width=0.6,
        height=0.4,
        use_material=False,
    ) == {"FINISHED"}
    st = ob.data["surface_coords_placement"].to_dict()
    pts = sel.stored_points(ob.data)
    assert [[p.face, *p.barycentric] for p in pts] == st["corners"]
    assert sel.polygon_source(ob.data) == "PLACEMENT"
    labels = TI.labels(TI.panel_log())
    assert "From Place Decal (corners on faces)" in labels and "0: f" + str(pts[0].face) in labels
    # Show reuses the placement's coordinates (no new computation) and writes them
    n0 = coords.stats["computed"]
    assert bpy.ops.mesh.surface_coords_show(index=1, draw_sides=False) == {"FINISHED"}
    assert coords.stats["computed"] == n0, "Show recomputed the placed decal's coordinates"
    vals = B.attr(ob, "surface_coord_1")[0].ravel()
    inside = B.attr(ob, "surface_coord_decal_inside")[0].ravel().astype(bool)
    assert np.array_equal(B.attr(ob, "surface_coord_inside")[0].ravel().astype(bool), inside)
    # the rectangle's corners are exact: planar reproduction of the placed corners on the sheet
    X = np.array(st["corner_xyz"]).reshape(-1, 3)
    W = _weights(B, ob, 4)[inside]
    np.testing.assert_allclose(W @ X, B.positions(ob, True)[inside], atol=2e-6)
    assert vals[inside].max() > 0.5
    assert polygon_state.status(ob).state == "current"
