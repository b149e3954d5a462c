"""Place Decal on Blender's own UV sphere where a decal's corner triangles hold no inside vertex:
the decal covers every vertex its sides enclose (it used to report success on 0 vertices)."""

from sc_harness import in_blender


@in_blender
def test_a_decal_whose_corner_triangles_hold_no_inside_vertex_covers_its_inside():
    import bpy
    import numpy as np
    import sc_blender as B

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32)
    ob = bpy.context.object
    bpy.context.scene.cursor.location = (0.0, -0.3, 0.954)
    assert bpy.ops.mesh.surface_coords_place_decal(
        output="MATERIAL", width=0.5, height=0.3, rotation=1.2
    ) == {"FINISHED"}
    st = ob.data["surface_coords_placement"].to_dict()
    V = B.positions(ob, True)
    # the spherical rectangle's inside, off a band around its great-circle sides (closed form)
    core = B.ext("core")
    F = B.triangles(ob)
    C = np.array([np.asarray(c[1:]) @ V[F[int(c[0])]] for c in st["corners"]])
    C /= np.linalg.norm(C, axis=1)[:, None]
    nrm = np.cross(C, np.roll(C, -1, axis=0))
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    s = V @ nrm.T
    o = np.sign((C.mean(0) @ nrm.T).sum())
    inside, band = (o * s > 0).all(1), (np.abs(s) < 0.02).any(1)
    mask = B.attr(ob, "surface_coord_decal_inside")[0].ravel().astype(bool)
    assert (inside & ~band).sum() >= 40
    assert not (inside & ~band & ~mask).any() and not (~inside & ~band & mask).any()
    assert st["inside"] == int(mask.sum())
    # the vertex next to the centre is mapped next to the decal's centre, (0.5, 0.5) in its UVs
    uv = B.uv_by_vertex(ob, "SurfaceDecal")
    c = np.array(st["center"][1:]) @ V[F[int(st["center"][0])]]
    k = int(np.argmin(np.linalg.norm(V - c, axis=1)))
    assert np.linalg.norm(V[k] - c) < 0.02 and np.allclose(uv[k], 0.5, atol=0.1), uv[k]
    assert core is not None


@in_blender
def test_layout_quads_of_collinear_or_non_ascii_corners_are_refused():
    """Four vertices on one grid line span no area; '١ ٢ ٣ ٤' (Arabic-Indic digits) are not vertex
    numbers, though int() reads them as 1 to 4. Both refused, nothing written."""
    import bpy
    import sc_blender as B

    ob = B.grid(10, 10)
    snap = B.snapshot(ob)
    B.expect_error(lambda: bpy.ops.mesh.surface_coords_layout(polygons="52 54 56 58"), "collinear")
    B.expect_error(
        lambda: bpy.ops.mesh.surface_coords_layout(polygons="\u0661 \u0662 \u0663 \u0664"), "digits 0-9"
    )
    B.assert_untouched(ob, snap)
