"""Bad input: every operator raises RuntimeError carrying our message, writes nothing, never crashes."""

import pytest
from sc_harness import in_blender

MESH_OPS = ["surface_coords_compute", "surface_coords_decal", "surface_coords_colors", "surface_coords_show"]


def _ours(ob):
    me = ob.data
    return sorted(
        [a.name for a in me.attributes if a.name.startswith(("surface_", "Surface"))]
        + [u.name for u in me.uv_layers if u.name == "SurfaceDecal"]
    )


@pytest.mark.parametrize("op", MESH_OPS)
@in_blender
def test_too_few_corners_is_refused(op):
    import bpy
    import sc_blender as B

    ob = B.grid(8, 8)
    B.edit_select(ob, [0, 5])
    B.expect_error(lambda: getattr(bpy.ops.mesh, op)(), "too few corners", "at least 3")
    assert ob.mode == "EDIT"
    bpy.ops.object.mode_set(mode="OBJECT")
    assert _ours(ob) == []


@pytest.mark.parametrize("op", MESH_OPS)
@in_blender
def test_unordered_selection_is_refused(op):
    import bpy
    import sc_blender as B

    ob = B.grid(8, 8)
    B.edit_select(ob, [0, 1, 9, 10, 20], history=False)  # a patch, no click order, no loop
    B.expect_error(lambda: getattr(bpy.ops.mesh, op)(), "unordered selection", "shift-click")
    bpy.ops.object.mode_set(mode="OBJECT")
    assert _ours(ob) == []


@in_blender
def test_partly_clicked_selection_is_refused():
    import bmesh
    import bpy
    import sc_blender as B

    ob = B.grid(8, 8)
    B.edit_select(ob, [0, 7, 63])
    bm = bmesh.from_edit_mesh(ob.data)
    bm.verts.ensure_lookup_table()
    bm.verts[56].select = True  # selected without a click
    bmesh.update_edit_mesh(ob.data)
    B.expect_error(bpy.ops.mesh.surface_coords_compute, "unordered selection", "3 clicked")


@in_blender
def test_object_mode_without_a_stored_polygon_says_how_to_make_one():
    import bpy
    import sc_blender as B

    ob = B.grid(8, 8)
    for op in MESH_OPS:
        B.expect_error(getattr(bpy.ops.mesh, op), "has no polygon yet", "edit mode")
    assert _ours(ob) == []


@in_blender
def test_non_manifold_fin_is_refused_and_writes_nothing():
    import bmesh
    import bpy
    import sc_blender as B

    ob = B.grid(10, 10)
    center = B.nearest_vertex(ob, (0, 0, 0))
    corners = B.ring_polygon(B.positions(ob), B.triangles(ob), center, 3, 4)
    bm = bmesh.new()
    bm.from_mesh(ob.data)
    bm.verts.ensure_lookup_table()
    e = next(e for e in bm.verts[center].link_edges)
    top = bm.verts.new((0, 0, 0.3))
    bm.faces.new((e.verts[0], e.verts[1], top))  # a fin: that edge now has 3 faces
    bm.to_mesh(ob.data)
    bm.free()
    snap = B.snapshot(ob)
    B.edit_select(ob, corners)
    B.expect_error(bpy.ops.mesh.surface_coords_compute, "non-manifold")
    bpy.ops.object.mode_set(mode="OBJECT")
    assert _ours(ob) == []
    B.assert_untouched(ob, snap)


@in_blender
def test_defective_region_of_shared_camel_is_refused_but_clean_region_works():
    import bpy
    import numpy as np
    import sc_blender as B

    for name in ("camel-gallop-01.off", "camel-gallop-04.off", "camel-gallop-07.off", "camel-gallop-10.off"):
        ob = B.shared_mesh(name)
        v, t = B.positions(ob, True), B.triangles(ob)
        e = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), 1)
        u, cnt = np.unique(e, axis=0, return_counts=True)
        bad = u[cnt > 2]
        if len(bad):
            break
        bpy.data.objects.remove(ob)
    else:
        raise AssertionError("no camel pose with non-manifold edges found")
    snap = B.snapshot(ob)
    B.edit_select(ob, B.ring_polygon(v, t, int(bad[0][0]), 3, 4))
    B.expect_error(bpy.ops.mesh.surface_coords_compute, "near the polygon")
    bpy.ops.object.mode_set(mode="OBJECT")
    assert _ours(ob) == []
    B.assert_untouched(ob, snap)
    # away from the defects the same mesh works
    far = np.linalg.norm(v - v[bad[0][0]], axis=1)
    good = int(np.flatnonzero(np.isin(np.arange(len(v)), np.unique(t)))[np.argmax(far[np.unique(t)])])
    B.edit_select(ob, B.ring_polygon(v, t, good, 3, 4))
    assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}


@in_blender
def test_polygon_wrapping_around_a_sphere_is_refused():
    import bpy
    import numpy as np
    import sc_blender as B

    ob = B.uv_sphere(16, 8)
    co = B.positions(ob)
    eq = np.flatnonzero(np.abs(co[:, 2]) < 1e-4)
    eq = eq[np.argsort(np.arctan2(co[eq, 1], co[eq, 0]))]
    B.edit_select(ob, eq[::4])  # 4 corners around the equator: no unique inside
    # the refusal that distinguishes a wrapping polygon (not the self-crossing one, not bad input)
    B.expect_error(bpy.ops.mesh.surface_coords_compute, "too large to be injective")
    bpy.ops.object.mode_set(mode="OBJECT")
    assert _ours(ob) == []


@in_blender
def test_wrong_mode_is_refused_by_poll_with_our_message():
    import bpy
    import sc_blender as B

    ob = B.grid(6, 6)
    B.activate(ob)
    bpy.ops.object.mode_set(mode="SCULPT")
    for op in MESH_OPS:
        B.expect_error(getattr(bpy.ops.mesh, op), "switch to edit mode or object mode")
    bpy.ops.object.mode_set(mode="OBJECT")
    B.edit_select(ob, [0, 5, 30])
    B.expect_error(bpy.ops.object.surface_coords_correspond, "switch to object mode")


@in_blender
def test_non_mesh_object_is_refused_by_poll_with_our_message():
    import bpy
    import sc_blender as B

    bpy.ops.object.camera_add()
    for op in MESH_OPS:
        B.expect_error(getattr(bpy.ops.mesh, op), "is a camera, not a mesh")
    B.expect_error(bpy.ops.object.surface_coords_correspond, "not a mesh")
    bpy.ops.object.select_all(action="DESELECT")
    bpy.context.view_layer.objects.active = None
    B.expect_error(bpy.ops.mesh.surface_coords_compute, "no active object")


@in_blender
def test_damaged_stored_polygon_is_reported():
    import bpy
    import numpy as np
    import sc_blender as B

    ob = B.grid(6, 6)
    a = ob.data.attributes.new("surface_coord_corner", "INT", "POINT")
    vals = np.full(len(ob.data.vertices), -1, np.int32)
    vals[[0, 3, 9]] = [0, 1, 1]
    a.data.foreach_set("value", vals)
    B.expect_error(bpy.ops.mesh.surface_coords_compute, "damaged")


@in_blender
def test_failed_rerun_keeps_the_previous_result():
    import bpy
    import numpy as np
    import sc_blender as B

    ob = B.grid(10, 10)
    B.edit_select(ob, [B.nearest_vertex(ob, p) for p in ((-0.5, -0.5, 0), (0.5, -0.5, 0), (0, 0.5, 0))])
    bpy.ops.mesh.surface_coords_compute()
    bpy.ops.object.mode_set(mode="OBJECT")
    before = {n: B.attr(ob, n)[0].copy() for n in _ours(ob)}
    B.edit_select(ob, [1, 2])
    B.expect_error(bpy.ops.mesh.surface_coords_compute, "too few corners")
    bpy.ops.object.mode_set(mode="OBJECT")
    assert _ours(ob) == sorted(before)
    for n, v in before.items():
        assert np.array_equal(B.attr(ob, n)[0], v)


@in_blender
def test_bad_option_values_are_reported():
    import bpy
    import sc_blender as B

    ob = B.grid(10, 10)
    B.edit_select(ob, [B.nearest_vertex(ob, p) for p in ((-0.5, -0.5, 0), (0.5, -0.5, 0), (0, 0.5, 0))])
    bpy.ops.mesh.surface_coords_compute()
    B.expect_error(
        lambda: bpy.ops.mesh.surface_coords_show(index=3), "coordinate 3 does not exist", "3 corners"
    )
    B.expect_error(lambda: bpy.ops.mesh.surface_coords_decal(image_name="nope"), "no image named 'nope'")
    B.expect_error(lambda: bpy.ops.mesh.surface_coords_decal(image_path="/nonexistent/x.png"), "not found")
    B.expect_error(
        lambda: bpy.ops.mesh.surface_coords_colors(corner_colors=[{"name": "", "color": (1, 0, 0, 1)}]),
        "1 corner colors given",
        "give 3",
    )
    B.expect_error(
        lambda: bpy.ops.mesh.surface_coords_colors(source="ATTRIBUTE", attribute="missing"),
        "no attribute 'missing'",
    )
    B.expect_error(lambda: bpy.ops.mesh.surface_coords_colors(source="COLOR_ATTRIBUTE"), "no color attribute")
