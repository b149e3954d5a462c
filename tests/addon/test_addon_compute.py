"""mesh.surface_coords_compute driven through bpy.ops on the installed extension."""

import pytest
from sc_harness import in_blender


@in_blender
def test_compute_writes_point_attributes_equal_to_core():
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    ob = B.grid(20, 20)
    corners = [
        B.nearest_vertex(ob, p) for p in ((-0.6, -0.6, 0), (0.6, -0.6, 0), (0.6, 0.6, 0), (-0.6, 0.6, 0))
    ]
    B.edit_select(ob, corners)
    assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}
    assert ob.mode == "EDIT", "Edit Mode must be restored"
    bpy.ops.object.mode_set(mode="OBJECT")
    me = ob.data
    ref = core.surface_coordinates(B.positions(ob, world=True), B.triangles(ob), corners)
    corner_vals, dt, dom = B.attr(ob, "surface_coord_corner")
    assert (dt, dom) == ("INT", "POINT")
    expect = np.full(len(me.vertices), -1)
    expect[corners] = np.arange(4)
    assert np.array_equal(corner_vals.ravel(), expect)
    inside, dt, dom = B.attr(ob, "surface_coord_inside")
    assert (dt, dom) == ("BOOLEAN", "POINT")
    assert set(np.flatnonzero(inside.ravel())) == set(ref.vertices.tolist())
    for i in range(4):
        vals, dt, dom = B.attr(ob, f"surface_coord_{i}")
        assert (dt, dom) == ("FLOAT", "POINT")
        assert np.allclose(vals.ravel()[ref.vertices], ref.weights[:, i], atol=1e-6)
        assert np.all(vals.ravel()[~inside.ravel()] == 0.0)
    assert "surface_coord_4" not in me.attributes


@in_blender
def test_compute_takes_geometry_in_world_space():
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    ob = B.grid(16, 16)
    ob.scale = (3.0, 1.0, 1.0)
    ob.location = (5.0, -2.0, 1.0)
    bpy.context.view_layer.update()
    # five corners: with three, barycentric coordinates would be affine-invariant
    corners = [
        B.nearest_vertex(ob, p)
        for p in ((-0.7, -0.7, 0), (0.7, -0.5, 0), (0.6, 0.4, 0), (0.0, 0.7, 0), (-0.7, 0.3, 0))
    ]
    B.edit_select(ob, corners)
    bpy.ops.mesh.surface_coords_compute()
    bpy.ops.object.mode_set(mode="OBJECT")
    world = core.surface_coordinates(B.positions(ob, world=True), B.triangles(ob), corners)
    local = core.surface_coordinates(B.positions(ob), B.triangles(ob), corners)
    got = np.stack([B.attr(ob, f"surface_coord_{i}")[0].ravel() for i in range(5)], 1)
    assert np.allclose(got[world.vertices], world.weights, atol=1e-6)
    common = np.intersect1d(world.vertices, local.vertices)
    wl = local.weights[np.searchsorted(local.vertices, common)]
    assert np.abs(got[common] - wl).max() > 1e-3, "object scale must change the coordinates"


@in_blender
def test_click_order_numbers_the_corners():
    import bpy
    import sc_blender as B

    ob = B.grid(10, 10)
    corners = [
        B.nearest_vertex(ob, p) for p in ((-0.6, 0.6, 0), (0.6, 0.6, 0), (0.6, -0.6, 0), (-0.6, -0.6, 0))
    ]
    order = [corners[0], corners[3], corners[2], corners[1]]  # reversed orientation, same polygon
    B.edit_select(ob, order)
    bpy.ops.mesh.surface_coords_compute()
    bpy.ops.object.mode_set(mode="OBJECT")
    vals = B.attr(ob, "surface_coord_corner")[0].ravel()
    assert [int(vals[c]) for c in order] == [0, 1, 2, 3]
    for i, c in enumerate(order):
        assert B.attr(ob, f"surface_coord_{i}")[0].ravel()[c] == pytest.approx(1.0, abs=1e-6)


@in_blender
def test_closed_edge_loop_gives_corners_in_loop_order():
    import bpy
    import numpy as np
    import sc_blender as B

    ob = B.uv_sphere(16, 8)
    co = B.positions(ob)
    # a latitude ring just above the equator, ordered by angle
    z = np.unique(np.round(co[:, 2], 4))
    zr = z[len(z) // 2 + 1]
    ring = np.flatnonzero(np.abs(co[:, 2] - zr) < 1e-3)
    ring = ring[np.argsort(np.arctan2(co[ring, 1], co[ring, 0]))]
    loop_edges = [(ring[i], ring[(i + 1) % len(ring)]) for i in range(len(ring))]
    B.edit_select(ob, ring, history=False, edges=loop_edges)
    assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    vals = B.attr(ob, "surface_coord_corner")[0].ravel()
    assert np.all(vals[ring] >= 0) and np.sum(vals >= 0) == len(ring)
    seq = vals[ring]
    steps = (np.roll(seq, -1) - seq) % len(ring)
    assert np.all(steps == 1) or np.all(steps == len(ring) - 1), f"corners not in loop order: {seq}"


@in_blender
def test_object_mode_and_empty_edit_selection_reuse_the_stored_polygon():
    import bpy
    import numpy as np
    import sc_blender as B

    ob = B.grid(12, 12)
    corners = [B.nearest_vertex(ob, p) for p in ((-0.5, -0.5, 0), (0.5, -0.5, 0), (0.0, 0.6, 0))]
    B.edit_select(ob, corners)
    bpy.ops.mesh.surface_coords_compute()
    bpy.ops.object.mode_set(mode="OBJECT")
    first = B.attr(ob, "surface_coord_1")[0].copy()
    assert bpy.ops.mesh.surface_coords_compute(planar="wachspress") == {"FINISHED"}
    assert ob.data["surface_coords"]["planar"] == "wachspress"
    B.edit_select(ob, [])
    assert bpy.ops.mesh.surface_coords_compute(planar="mean_value") == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    assert np.allclose(B.attr(ob, "surface_coord_1")[0], first)
    assert [int(x) for x in np.flatnonzero(B.attr(ob, "surface_coord_corner")[0].ravel() >= 0)] == sorted(
        corners
    )


@in_blender
def test_rerun_replaces_only_our_attributes():
    import bpy
    import numpy as np
    import sc_blender as B

    ob = B.grid(12, 12)
    me = ob.data
    n = len(me.vertices)
    w = me.attributes.new("weight", "FLOAT", "POINT")
    w.data.foreach_set("value", np.linspace(0, 1, n).astype(np.float32))
    c = me.color_attributes.new("Paint", "BYTE_COLOR", "CORNER")
    c.data.foreach_set("color", np.tile([0.2, 0.4, 0.6, 1.0], len(me.loops)).astype(np.float32))
    me.attributes.new("surface_coords_mine", "INT", "FACE")  # looks like ours, is not
    snap = B.snapshot(ob)
    five = [
        B.nearest_vertex(ob, (0.6 * np.cos(t), 0.6 * np.sin(t), 0)) for t in np.linspace(0, 2 * np.pi, 6)[:-1]
    ]
    B.edit_select(ob, five)
    bpy.ops.mesh.surface_coords_compute()
    B.edit_select(ob, five[:3])
    bpy.ops.mesh.surface_coords_compute()
    bpy.ops.mesh.surface_coords_compute()
    bpy.ops.object.mode_set(mode="OBJECT")
    ours = sorted(a.name for a in me.attributes if a.name.startswith("surface_coord_"))
    assert ours == [
        "surface_coord_0",
        "surface_coord_1",
        "surface_coord_2",
        "surface_coord_corner",
        "surface_coord_inside",
    ]
    assert "surface_coords_mine" in me.attributes
    B.assert_untouched(ob, snap)


@pytest.mark.parametrize("planar", ["mean_value", "wachspress", "discrete_harmonic", "maximum_entropy"])
@pytest.mark.parametrize("tangent", ["project", "flatten"])
@in_blender
def test_planar_kind_and_tangent_mode_reach_core(planar, tangent):
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    ob = B.uv_sphere(24, 12)
    corners = B.ring_polygon(B.positions(ob), B.triangles(ob), B.nearest_vertex(ob, (1, 0, 0)), 3, 4)
    B.edit_select(ob, corners)
    bpy.ops.mesh.surface_coords_compute(planar=planar, tangent=tangent)
    bpy.ops.object.mode_set(mode="OBJECT")
    ref = core.surface_coordinates(
        B.positions(ob, True), B.triangles(ob), corners, planar=planar, tangent=tangent
    )
    got = np.stack([B.attr(ob, f"surface_coord_{i}")[0].ravel() for i in range(4)], 1)[ref.vertices]
    assert np.allclose(got, ref.weights, atol=1e-6)
    st = ob.data["surface_coords"]
    assert (st["planar"], st["tangent"]) == (planar, tangent)


@in_blender
def test_bare_call_uses_preference_defaults():
    import bpy
    import sc_blender as B

    prefs = bpy.context.preferences.addons[B.PKG].preferences
    prefs.planar = "discrete_harmonic"
    prefs.tangent = "flatten"
    ob = B.grid(10, 10)
    B.edit_select(ob, [B.nearest_vertex(ob, p) for p in ((-0.5, -0.5, 0), (0.5, -0.5, 0), (0, 0.5, 0))])
    bpy.ops.mesh.surface_coords_compute()
    st = ob.data["surface_coords"]
    assert (st["planar"], st["tangent"]) == ("discrete_harmonic", "flatten")


@in_blender
def test_compute_on_shared_meshes_spot_and_bunny():
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    for name, center in (("spot.obj", 100), ("stanford-bunny.obj", 20000)):
        ob = B.shared_mesh(name)
        v, t = B.positions(ob, True), B.triangles(ob)
        used = np.unique(t)
        center = int(used[np.argmin(np.abs(used - center))])
        corners = B.ring_polygon(v, t, center, 4, 5)
        B.edit_select(ob, corners)
        assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}
        bpy.ops.object.mode_set(mode="OBJECT")
        ref = core.surface_coordinates(v, t, corners)
        inside = np.flatnonzero(B.attr(ob, "surface_coord_inside")[0].ravel())
        assert np.array_equal(np.sort(inside), np.sort(ref.vertices))
        got = B.attr(ob, "surface_coord_0")[0].ravel()[ref.vertices]
        assert np.allclose(got, ref.weights[:, 0], atol=1e-6)


@in_blender
def test_compute_exact_directions_option_matches_core_exact_mode():
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=1.0)
    ob = bpy.context.active_object
    pts = [(np.cos(a) * 0.45, np.sin(a) * 0.45, 0.89) for a in np.arange(5) * 2 * np.pi / 5]
    corners = [B.nearest_vertex(ob, p) for p in pts]
    B.edit_select(ob, corners)
    assert bpy.ops.mesh.surface_coords_compute(exact=True) == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    V, T = B.positions(ob, world=True), B.triangles(ob)
    exact = core.surface_coordinates(V, T, corners, exact=True)
    fast = core.surface_coordinates(V, T, corners)
    got = np.stack([B.attr(ob, f"surface_coord_{i}")[0].ravel() for i in range(5)], 1)
    assert np.allclose(got[exact.vertices], exact.weights, atol=1e-6)
    assert np.abs(exact.weights - fast.weights).max() > 1e-9, "exact mode must change something on a sphere"


@in_blender
def test_compute_with_worker_processes_preference_matches_core():
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    prefs = bpy.context.preferences.addons[B.PKG].preferences
    prefs.workers_automatic = False
    prefs.workers = 2
    ob = B.grid(30, 30)
    corners = [
        B.nearest_vertex(ob, p) for p in ((-0.6, -0.5, 0), (0.6, -0.6, 0), (0.5, 0.6, 0), (-0.6, 0.5, 0))
    ]
    B.edit_select(ob, corners)
    assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}
    # the propagations really ran in two spawned workers that imported the installed extension's
    # core and its bundled pygeodesic (this Blender has no other)
    run = B.ext("core.distances.geodesic").LAST_RUN
    assert run["mode"] == "pool" and run["workers"] == 2, run
    bpy.ops.object.mode_set(mode="OBJECT")
    ref = core.surface_coordinates(B.positions(ob, world=True), B.triangles(ob), corners, workers=1)
    got = np.stack([B.attr(ob, f"surface_coord_{i}")[0].ravel() for i in range(4)], 1)
    assert np.allclose(got[ref.vertices], ref.weights, atol=1e-6)
