"""Place Decal through bpy.ops on the installed zip: at the 3D cursor on a
sphere and on Suzanne, real size on the surface (pygeodesic path lengths between the corners,
inserted by a plain face split written here), rotation, redo reuse, bad placements."""

from sc_harness import in_blender


def _helpers():
    import numpy as np

    def stored_corners(me):
        core = __import__("sc_blender").ext("core")
        st = me["surface_coords_placement"].to_dict()
        return [core.SurfacePoint(int(c[0]), c[1:]) for c in st["corners"]], st

    def geodesic_sides(V, F, pts):
        """pygeodesic (the bundled wheel) path lengths between consecutive points, on the whole mesh
        with the points inserted by a plain 1-to-3 split (independent of core's insertion)."""
        import pygeodesic.geodesic as pg

        VV, F0, FF, idx, nv = [V], F.copy(), [], [], len(V)
        for p in pts:
            b = np.asarray(p.barycentric)
            a, bb, c = F0[p.face]
            VV.append((b @ V[[a, bb, c]])[None])
            if b.min() > 1e-9:
                F0[p.face] = [a, bb, nv]
                FF.append(np.array([[bb, c, nv], [c, a, nv]]))
            else:  # on an edge: split the faces on both sides
                k = int(np.argmin(b))
                u, w = F0[p.face][(k + 1) % 3], F0[p.face][(k + 2) % 3]
                for t in np.flatnonzero((F0 == u).any(1) & (F0 == w).any(1)):
                    g = F0[t]
                    r = int(np.flatnonzero((g != u) & (g != w))[0])
                    g = np.roll(g, -((r + 1) % 3))
                    F0[t] = [g[0], nv, g[2]]
                    FF.append(np.array([[nv, g[1], g[2]]]))
            idx.append(nv)
            nv += 1
        alg = pg.PyGeodesicAlgorithmExact(np.concatenate(VV), np.concatenate([F0] + FF).astype(np.int32))
        return np.array([alg.geodesicDistance(idx[k], idx[(k + 1) % len(idx)])[0] for k in range(len(idx))])

    def loop_uv(me):
        uv = np.empty(len(me.loops) * 2, np.float32)
        me.uv_layers["SurfaceDecal"].uv.foreach_get("vector", uv)
        lv = np.empty(len(me.loops), np.int32)
        me.loops.foreach_get("vertex_index", lv)
        return uv.reshape(-1, 2), lv

    return stored_corners, geodesic_sides, loop_uv


@in_blender
def test_place_decal_at_cursor_on_a_sphere_has_its_size_on_the_surface():
    import bpy
    import numpy as np
    import sc_blender as B

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)  # new objects appear at the cursor
    stored_corners, geodesic_sides, loop_uv = _helpers()
    core = B.ext("core")
    ob = B.uv_sphere(96, 48)
    ob.location = (0.3, -0.2, 0.1)
    ob.scale = (2.0, 2.0, 2.0)  # scene units, not mesh units
    bpy.context.view_layer.update()
    bpy.context.scene.cursor.location = (0.3 + 0.5, -0.2 - 0.4, 0.1 + 2.3)  # off the surface: projected
    snap = B.snapshot(ob)
    assert bpy.ops.mesh.surface_coords_place_decal(
        output="MATERIAL", width=1.2, height=0.8, rotation=0.3
    ) == {"FINISHED"}
    me = ob.data
    pts, st = stored_corners(me)
    V, F = B.positions(ob, True), B.triangles(ob)
    L = geodesic_sides(V, F, pts)
    np.testing.assert_allclose(L, [1.2, 0.8, 1.2, 0.8], rtol=1e-6)
    # the UV map is the decal of those coordinates (recomputed here from the stored corners)
    res = core.surface_coordinates(V, F, pts)
    want = dict(zip(res.vertices.tolist(), core.decal_uv(res.weights)))
    uv, lv = loop_uv(me)
    for k in np.flatnonzero(np.isin(lv, res.vertices)):
        assert np.allclose(uv[k], want[int(lv[k])], atol=1e-5)
    assert len(res.vertices) > 20 and st["inside"] == len(res.vertices)
    # the centre is the cursor's closest surface point
    c = np.array(st["center"][1:]) @ V[F[int(st["center"][0])]]
    cur = np.array(bpy.context.scene.cursor.location)
    assert np.linalg.norm(c - np.array(ob.location)) > 1.99
    assert np.allclose(np.cross(c - np.array(ob.location), cur - np.array(ob.location)), 0, atol=0.05)
    assert me.uv_layers.active.name == "SurfaceDecal"
    assert any(s.material and s.material.name.endswith("(SurfaceDecal)") for s in ob.material_slots)
    # the decal's own inside mask is exactly its inside vertices; the material reads the decal-UV mask
    # (inside and the ring just outside: tests/addon/test_addon_decal_edge.py), never the stored polygon's
    mask = B.attr(ob, "surface_coord_decal_inside")[0].ravel().astype(bool)
    assert set(np.flatnonzero(mask).tolist()) == set(res.vertices.tolist())
    mat = next(s.material for s in ob.material_slots if s.material)
    attrs = {n.attribute_name for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeAttribute"}
    assert attrs == {"surface_coord_decal_uv"}
    B.assert_untouched(ob, snap)


@in_blender
def test_place_decal_on_suzanne_and_polygon_shape():
    import bpy
    import numpy as np
    import sc_blender as B

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)  # new objects appear at the cursor
    stored_corners, geodesic_sides, loop_uv = _helpers()
    bpy.ops.mesh.primitive_monkey_add()
    ob = bpy.context.active_object
    bpy.ops.object.modifier_add(type='SUBSURF')
    ob.modifiers[-1].levels = 2
    bpy.ops.object.modifier_apply(modifier=ob.modifiers[-1].name)
    bpy.context.scene.cursor.location = (0.0, -0.95, 0.42)  # in front of the forehead
    assert bpy.ops.mesh.surface_coords_place_decal(output="MATERIAL", width=0.3, height=0.18) == {"FINISHED"}
    pts, st = stored_corners(ob.data)
    V, F = B.positions(ob, True), B.triangles(ob)
    np.testing.assert_allclose(geodesic_sides(V, F, pts), [0.3, 0.18, 0.3, 0.18], rtol=1e-6)
    assert st["inside"] > 30
    # a regular hexagon: every corner at half the width from the centre along the surface
    assert bpy.ops.mesh.surface_coords_place_decal(
        output="MATERIAL", shape="POLYGON", sides=6, width=0.3
    ) == {"FINISHED"}
    pts, st = stored_corners(ob.data)
    assert len(pts) == 6 and st["shape"] == "POLYGON"
    cen = B.ext("core").SurfacePoint(int(st["center"][0]), st["center"][1:])
    import pygeodesic.geodesic as pg  # noqa: F401

    d = geodesic_sides(V, F, [cen, pts[0]])[0]
    np.testing.assert_allclose(d, 0.15, rtol=1e-6)


@in_blender
def test_place_decal_rotation_turns_the_corners_about_the_normal():
    import math

    import bpy
    import numpy as np
    import sc_blender as B

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)  # new objects appear at the cursor
    stored_corners, _, loop_uv = _helpers()
    ob = B.grid(20, 20)
    for rot in (0.0, math.pi / 2, 0.7):
        assert bpy.ops.mesh.surface_coords_place_decal(
            output="MATERIAL",
            use_cursor=False,
            location=(0.1, 0.05, 0.3),
            width=0.8,
            height=0.4,
            rotation=rot,
            use_material=False,
        ) == {"FINISHED"}
        pts, st = stored_corners(ob.data)
        X = np.array(st["corner_xyz"]).reshape(-1, 3)
        u = np.array([math.cos(rot), math.sin(rot), 0])
        v = np.array([-u[1], u[0], 0])
        c = np.array([0.1, 0.05, 0.0])
        want = np.array([c + sx * 0.4 * u + sy * 0.2 * v for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
        np.testing.assert_allclose(X, want, atol=1e-6)
    # offset moves the centre along the decal's own axes
    assert bpy.ops.mesh.surface_coords_place_decal(
        output="MATERIAL",
        use_cursor=False,
        location=(0.1, 0.05, 0.0),
        width=0.4,
        height=0.2,
        rotation=0.7,
        offset=(0.2, 0.1),
        use_material=False,
    ) == {"FINISHED"}
    _, st = stored_corners(ob.data)
    X = np.array(st["corner_xyz"]).reshape(-1, 3)
    u = np.array([math.cos(0.7), math.sin(0.7), 0])
    v = np.array([-u[1], u[0], 0])
    np.testing.assert_allclose(X.mean(0), np.array([0.1, 0.05, 0]) + 0.2 * u + 0.1 * v, atol=1e-6)


@in_blender
def test_place_decal_at_round_sizes_on_a_grid_with_corners_on_its_lines():
    """Blender's 30 x 30 grid: decals at (-0.4, -0.3) of 0.3 x 0.2 and 0.4 x 0.3 put their corners on
    the grid lines (up to float32 rounding); they were refused as "does not exist". They are the
    planar rectangles (closed form)."""
    import bpy
    import numpy as np
    import sc_blender as B

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    stored_corners, _, _ = _helpers()
    ob = B.grid(30, 30)
    for w, h in ((0.3, 0.2), (0.4, 0.3)):
        assert bpy.ops.mesh.surface_coords_place_decal(
            output="MATERIAL",
            use_cursor=False,
            location=(-0.4, -0.3, 0.0),
            width=w,
            height=h,
            rotation=0.0,
            use_material=False,
        ) == {"FINISHED"}
        _, st = stored_corners(ob.data)
        X = np.array(st["corner_xyz"]).reshape(-1, 3)
        want = np.array(
            [[-0.4 + sx * w / 2, -0.3 + sy * h / 2, 0.0] for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        )
        np.testing.assert_allclose(X, want, atol=1e-6)


@in_blender
def test_place_decal_redo_reuses_the_placement_and_only_re_places_on_size_changes():
    import bpy
    import sc_blender as B

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)  # new objects appear at the cursor
    P = B.ext("addon.ops.placing")
    ob = B.uv_sphere(32, 16)
    bpy.context.scene.cursor.location = (0.0, 0.0, 1.5)
    assert bpy.ops.mesh.surface_coords_place_decal(output="MATERIAL", width=0.5, height=0.3) == {"FINISHED"}
    placed, reused, snapped = P.stats["placed"], P.stats["reused"], P.stats["snapped"]
    loc = tuple(ob.data["surface_coords_placement"]["location"])
    # what the redo panel does: undo, then the same operator with a changed property
    bpy.ops.ed.undo_push(message="placed")
    for kwargs in ({"flip": True}, {"use_material": False}, {"image_name": ""}):
        assert bpy.ops.mesh.surface_coords_place_decal(
            output="MATERIAL", use_cursor=False, location=loc, width=0.5, height=0.3, **kwargs
        ) == {"FINISHED"}
    assert (P.stats["placed"], P.stats["reused"], P.stats["snapped"]) == (placed, reused + 3, snapped), (
        P.stats
    )
    assert bpy.ops.mesh.surface_coords_place_decal(
        output="MATERIAL", use_cursor=False, location=loc, width=0.6, height=0.3
    ) == {"FINISHED"}
    assert P.stats["placed"] == placed + 1 and P.stats["snapped"] == snapped  # the snap is reused
    assert abs(ob.data["surface_coords_placement"]["width"] - 0.6) < 1e-6
    # Clear removes the placement record with the rest
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    assert "surface_coords_placement" not in ob.data and "SurfaceDecal" not in ob.data.uv_layers


@in_blender
def test_place_decal_bad_placements_say_what_to_fix_and_write_nothing():
    import bpy
    import sc_blender as B

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)  # new objects appear at the cursor
    ob = B.uv_sphere(32, 16)
    snap = B.snapshot(ob)
    slots = [s.material for s in ob.material_slots]
    bpy.context.scene.cursor.location = (0.0, 0.0, 40.0)
    B.expect_error(
        lambda: bpy.ops.mesh.surface_coords_place_decal(output="MATERIAL", width=0.3, height=0.2),
        "cursor",
        "surface",
    )
    bpy.context.scene.cursor.location = (0.0, 0.0, 1.2)
    B.expect_error(
        lambda: bpy.ops.mesh.surface_coords_place_decal(output="MATERIAL", width=4.0, height=3.0), "smaller"
    )
    assert "SurfaceDecal" not in ob.data.uv_layers
    assert "surface_coords_placement" not in ob.data
    assert [s.material for s in ob.material_slots] == slots
    B.assert_untouched(ob, snap)


@in_blender
def test_set_polygon_takes_corner_indices_or_world_locations_from_a_script_in_object_mode():
    import bpy
    import numpy as np
    import sc_blender as B

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)  # new objects appear at the cursor
    core = B.ext("core")
    ob = B.grid(16, 16)
    ob.location = (1.0, 2.0, 0.5)
    bpy.context.view_layer.update()
    assert ob.mode == "OBJECT"
    quad = [B.nearest_vertex(ob, p) for p in ((-0.6, -0.6, 0), (0.6, -0.6, 0), (0.6, 0.6, 0), (-0.6, 0.6, 0))]
    op = bpy.ops.mesh.surface_coords_set_polygon
    assert op(corner_vertices=[{"name": "", "index": v} for v in quad]) == {"FINISHED"}
    assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}
    sel = B.ext("addon.selection")
    assert list(sel.stored_polygon(ob.data)) == quad
    ref = core.surface_coordinates(B.positions(ob, True), B.triangles(ob), quad)
    vals = B.attr(ob, "surface_coord_2")[0].ravel()
    np.testing.assert_allclose(vals[ref.vertices], ref.weights[:, 2], atol=1e-6)
    # world-space locations (the object is moved: they are world, not local) snap onto the closest
    # surface point, exactly (not to a vertex): on the flat sheet, straight below
    W = B.positions(ob, True)
    locs = [tuple(W[v] + np.array([0.013, -0.011, 0.2])) for v in quad[::-1]]
    assert op(corner_locations=[{"name": "", "co": p} for p in locs]) == {"FINISHED"}
    assert sel.stored_polygon(ob.data) is None
    pts = sel.stored_points(ob.data)
    F = B.triangles(ob)
    got = np.array([np.asarray(p.barycentric) @ W[F[p.face]] for p in pts])
    np.testing.assert_allclose(got, W[quad[::-1]] + np.array([0.013, -0.011, 0.0]), atol=1e-6)
    # bad input says what to fix and stores nothing new
    B.expect_error(
        lambda: op(corner_vertices=[{"name": "", "index": v} for v in (0, 1)]), "3 or more corners"
    )
    B.expect_error(
        lambda: op(corner_vertices=[{"name": "", "index": v} for v in (0, 10**6, 3)]),
        "corner_vertices[1].index",
        "must be a whole number from 0 to",
        "(got 1000000)",
    )
    assert sel.stored_points(ob.data) == pts


@in_blender
def test_decal_handle_moves_turns_and_scales_the_decal_on_the_surface():
    import math

    import bpy
    import mathutils
    import numpy as np
    import sc_blender as B

    H = B.ext("addon.outputs.decal_handle")
    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)  # new objects appear at the cursor
    ob = B.grid(24, 24)
    assert bpy.ops.mesh.surface_coords_place_decal(
        output="MATERIAL",
        use_cursor=False,
        location=(0.1, 0.05, 0.2),
        width=0.6,
        height=0.4,
        rotation=0.0,
        handle=True,
    ) == {"FINISHED"}
    (e,) = H.handles(ob)
    assert e.empty_display_type == "IMAGE" and e.data is not None
    m = np.array(e.matrix_world)
    np.testing.assert_allclose(m[:3, 3], [0.1, 0.05, 0.0], atol=1e-6)
    np.testing.assert_allclose([np.linalg.norm(m[:3, 0]), np.linalg.norm(m[:3, 1])], [0.6, 0.4], atol=1e-6)
    uv_before = np.empty(len(ob.data.loops) * 2, np.float32)
    ob.data.uv_layers["SurfaceDecal"].uv.foreach_get("vector", uv_before)
    # G, R, S: move it off the surface, turn it 30 deg about Z, scale X by 1.5
    rot = math.radians(30)
    e.matrix_world = (
        mathutils.Matrix.Translation((0.3, -0.1, 0.25))
        @ mathutils.Matrix.Rotation(rot, 4, "Z")
        @ mathutils.Matrix.Diagonal((0.9, 0.4, 1.0, 1.0))
    )
    n0 = B.ext("addon.ops.update_decals").stats["updates"]
    bpy.context.view_layer.update()  # the depsgraph handler runs
    assert B.ext("addon.ops.update_decals").stats["updates"] == n0 + 1, "the handle moved but the decal did not follow"
    st = ob.data["surface_coords_placement"].to_dict()
    X = np.array(st["corner_xyz"]).reshape(-1, 3)
    u = np.array([math.cos(rot), math.sin(rot), 0])
    v = np.array([-u[1], u[0], 0])
    c = np.array([0.3, -0.1, 0.0])  # snapped onto the sheet
    want = np.array([c + sx * 0.45 * u + sy * 0.2 * v for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
    np.testing.assert_allclose(X, want, atol=1e-5)
    np.testing.assert_allclose(np.array(e.matrix_world)[:3, 3], c, atol=1e-6)  # the handle snapped too
    uv_after = np.empty_like(uv_before)
    ob.data.uv_layers["SurfaceDecal"].uv.foreach_get("vector", uv_after)
    assert not np.allclose(uv_after, uv_before)
    # the UVs are the decal of the new rectangle: its corners' nearest vertices get ~ the square's corners
    core = B.ext("core")
    pts = [core.SurfacePoint(int(q[0]), q[1:]) for q in st["corners"]]
    res = core.surface_coordinates(B.positions(ob, True), B.triangles(ob), pts)
    want_uv = dict(zip(res.vertices.tolist(), core.decal_uv(res.weights)))
    lv = np.empty(len(ob.data.loops), np.int32)
    ob.data.loops.foreach_get("vertex_index", lv)
    uv_after = uv_after.reshape(-1, 2)
    for k in np.flatnonzero(np.isin(lv, res.vertices)):
        assert np.allclose(uv_after[k], want_uv[int(lv[k])], atol=1e-5)
    # nothing moved: no recomputation on further depsgraph updates
    bpy.context.view_layer.update()
    assert B.ext("addon.ops.update_decals").stats["updates"] == n0 + 1
    # a large decal waits for Update Decals
    old_limit = B.ext("addon.ops.update_decals").LIVE_LIMIT
    B.ext("addon.ops.update_decals").LIVE_LIMIT = 10
    try:
        e.location = (0.0, 0.2, 0.0)
        bpy.context.view_layer.update()
        assert B.ext("addon.ops.update_decals").stats["updates"] == n0 + 1 and e[H.STALE_PROP]
        assert bpy.ops.object.surface_coords_update_decals() == {"FINISHED"}
        assert B.ext("addon.ops.update_decals").stats["updates"] == n0 + 2 and not e[H.STALE_PROP]
        np.testing.assert_allclose(
            np.array(ob.data["surface_coords_placement"]["center_xyz"]), [0.0, 0.2, 0.0], atol=1e-6
        )
    finally:
        B.ext("addon.ops.update_decals").LIVE_LIMIT = old_limit
    # Clear removes the handle with the decal
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    assert H.handles(ob) == []


@in_blender
def test_place_decal_on_a_scan_mesh_is_found_or_says_which_size_fits():
    """On cat-00 a 3% x 2% decal (of the bounding-box diagonal) at a strongly curved point
    used to be refused ("does not exist"); it is placed now with exact sides. A larger one is
    refused with the size that fits there, nothing written, and that size then places."""
    import re

    import bpy
    import numpy as np
    import sc_blender as B

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    _, geodesic_sides, _ = _helpers()
    stored_corners = _helpers()[0]
    ob = B.shared_mesh("cat-00.off")
    V, F = B.positions(ob, True), B.triangles(ob)
    diag = float(np.linalg.norm(V.max(0) - V.min(0)))
    face, bary, rot = (
        13272,
        (0.15865173381980024, 0.17789920231940143, 0.6634490638607984),
        2.9376166571460542,
    )
    loc = tuple(np.asarray(bary) @ V[F[face]])
    import functools

    op = functools.partial(bpy.ops.mesh.surface_coords_place_decal, output="MATERIAL")
    kw = dict(use_cursor=False, location=loc, rotation=rot, use_material=False)
    assert op(width=0.03 * diag, height=0.02 * diag, **kw) == {"FINISHED"}
    pts, _ = stored_corners(ob.data)
    np.testing.assert_allclose(geodesic_sides(V, F, pts), [0.03 * diag, 0.02 * diag] * 2, rtol=1e-6)
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    snap = B.snapshot(ob)
    msg = B.expect_error(
        lambda: op(width=0.048 * diag, height=0.032 * diag, **kw),
        "make the decal at most",
        "that size fits here) or move it",
    )
    assert "SurfaceDecal" not in ob.data.uv_layers and "surface_coords_placement" not in ob.data
    B.assert_untouched(ob, snap)
    w2, h2 = (
        float(x) for x in re.search(r"^Error: Make the decal at most ([0-9.e-]+) x ([0-9.e-]+)", msg).groups()
    )
    assert w2 < 0.048 * diag and h2 < 0.032 * diag
    assert op(width=w2, height=h2, **kw) == {"FINISHED"}  # what the redo panel does next
    pts, _ = stored_corners(ob.data)
    np.testing.assert_allclose(geodesic_sides(V, F, pts), [w2, h2, w2, h2], rtol=1e-6)


def _loop_uv(me, name):
    import numpy as np

    uv = np.empty(len(me.loops) * 2, np.float32)
    me.uv_layers[name].uv.foreach_get("vector", uv)
    return uv.reshape(-1, 2)


@in_blender
def test_two_decals_on_one_object_leave_each_other_intact_and_clear_restores_the_users_data():
    """Several decals per object: each placed decal has its own UV map and masks, and the
    decal material lays every decal's image over the object's look. Placing a second decal (and
    re-placing it, as its redo does) leaves the first one's layers as they were; Clear gives back
    exactly the user's data."""
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    stored_corners, _, _ = _helpers()
    core = B.ext("core")
    ob = B.grid(30, 30)
    mat = bpy.data.materials.new("Paint")
    ob.data.materials.append(mat)
    ob.data.uv_layers.new(name="UserUV")
    before = U.user_data(internal=False)
    import functools

    op = functools.partial(bpy.ops.mesh.surface_coords_place_decal, output="MATERIAL")
    assert op(use_cursor=False, location=(-0.4, -0.3, 0.1), width=0.5, height=0.3, rotation=0.2) == {
        "FINISHED"
    }
    first = {n: _loop_uv(ob.data, "SurfaceDecal").copy() for n in ["uv"]}["uv"]
    mask0 = B.attr(ob, "surface_coord_decal_uv")[0].copy()
    assert op(use_cursor=False, location=(0.45, 0.35, 0.1), width=0.4, height=0.4, rotation=-0.5) == {
        "FINISHED"
    }
    me = ob.data
    assert {"SurfaceDecal", "SurfaceDecal.1"} <= {u.name for u in me.uv_layers}
    np.testing.assert_array_equal(_loop_uv(me, "SurfaceDecal"), first)  # the first decal is intact
    np.testing.assert_array_equal(B.attr(ob, "surface_coord_decal_uv")[0], mask0)
    # the second decal's UV map is the decal of its own coordinates
    recs = B.ext("addon.outputs.decal_records").decals_of(me)
    assert sorted(recs) == [0, 1] and recs[1]["uv"] == "SurfaceDecal.1"
    pts = [core.SurfacePoint(int(c[0]), c[1:]) for c in recs[1]["corners"]]
    V, F = B.positions(ob, True), B.triangles(ob)
    res = core.surface_coordinates(V, F, pts)
    want = dict(zip(res.vertices.tolist(), core.decal_uv(res.weights)))
    uv1 = _loop_uv(me, "SurfaceDecal.1")
    lv = np.empty(len(me.loops), np.int32)
    me.loops.foreach_get("vertex_index", lv)
    hits = np.flatnonzero(np.isin(lv, res.vertices))
    assert len(hits) > 50
    for i in hits:
        assert np.allclose(uv1[i], want[int(lv[i])], atol=1e-5)
    # the two decals do not overlap here: where decal 1 has UVs, decal 0 has none, and vice versa
    has0 = B.attr(ob, "surface_coord_decal_uv")[0].ravel().astype(bool)
    has1 = B.attr(ob, "surface_coord_decal_uv_1")[0].ravel().astype(bool)
    assert has0.any() and has1.any() and not (has0 & has1).any()
    # one material copy per slot shows both: an image layer per decal, each with its own UV map
    slot_mat = ob.material_slots[0].material
    assert slot_mat is not mat and slot_mat.name.endswith("(SurfaceDecal)")
    uvmaps = sorted(n.uv_map for n in slot_mat.node_tree.nodes if n.bl_idname == "ShaderNodeUVMap")
    assert uvmaps == ["SurfaceDecal", "SurfaceDecal.1"]
    assert mat.node_tree is None or not any(n.bl_idname == "ShaderNodeUVMap" for n in mat.node_tree.nodes)
    # re-placing decal 1 (its redo panel) moves only decal 1
    assert op(use_cursor=False, location=(0.4, 0.3, 0.1), width=0.45, height=0.4, rotation=-0.5, decal=1) == {
        "FINISHED"
    }
    np.testing.assert_array_equal(_loop_uv(me, "SurfaceDecal"), first)
    assert not np.array_equal(_loop_uv(me, "SurfaceDecal.1"), uv1)
    assert sorted(B.ext("addon.outputs.decal_records").decals_of(me)) == [0, 1]
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    U.assert_same(before, U.user_data(internal=False))


@in_blender
def test_two_decal_handles_each_move_their_own_decal():
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    H = B.ext("addon.outputs.decal_handle")
    P = B.ext("addon.outputs.decal_records")
    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    ob = B.grid(30, 30)
    before = U.user_data(internal=False)
    import functools

    op = functools.partial(bpy.ops.mesh.surface_coords_place_decal, output="MATERIAL")
    assert op(use_cursor=False, location=(-0.4, -0.3, 0.1), width=0.5, height=0.3, handle=True) == {
        "FINISHED"
    }
    assert op(use_cursor=False, location=(0.45, 0.35, 0.1), width=0.4, height=0.4, handle=True) == {
        "FINISHED"
    }
    hs = {int(e[B.ext("addon.names").DECAL_ID_PROP]): e for e in H.handles(ob)}
    assert sorted(hs) == [0, 1], "the second handle replaced the first"
    uv0, uv1 = _loop_uv(ob.data, "SurfaceDecal").copy(), _loop_uv(ob.data, "SurfaceDecal.1").copy()
    # move handle 1: decal 1 follows, decal 0 stays
    n0 = B.ext("addon.ops.update_decals").stats["updates"]
    hs[1].location = (0.3, 0.5, 0.2)
    bpy.context.view_layer.update()
    assert B.ext("addon.ops.update_decals").stats["updates"] == n0 + 1
    np.testing.assert_allclose(P.decal_record(ob.data, 1)["center_xyz"], [0.3, 0.5, 0.0], atol=1e-6)
    np.testing.assert_allclose(P.decal_record(ob.data, 0)["center_xyz"], [-0.4, -0.3, 0.0], atol=1e-6)
    np.testing.assert_array_equal(_loop_uv(ob.data, "SurfaceDecal"), uv0)
    assert not np.array_equal(_loop_uv(ob.data, "SurfaceDecal.1"), uv1)
    uv1 = _loop_uv(ob.data, "SurfaceDecal.1").copy()
    # move handle 0: decal 0 follows, decal 1 stays
    hs[0].location = (-0.5, -0.2, 0.3)
    bpy.context.view_layer.update()
    assert B.ext("addon.ops.update_decals").stats["updates"] == n0 + 2
    np.testing.assert_allclose(P.decal_record(ob.data, 0)["center_xyz"], [-0.5, -0.2, 0.0], atol=1e-6)
    np.testing.assert_array_equal(_loop_uv(ob.data, "SurfaceDecal.1"), uv1)
    assert not np.array_equal(_loop_uv(ob.data, "SurfaceDecal"), uv0)
    # both still shown by the material
    uvmaps = sorted(
        n.uv_map for n in ob.material_slots[0].material.node_tree.nodes if n.bl_idname == "ShaderNodeUVMap"
    )
    assert uvmaps == ["SurfaceDecal", "SurfaceDecal.1"]
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    assert H.handles(ob) == []
    U.assert_same(before, U.user_data(internal=False))


@in_blender
def test_a_decal_past_blenders_uv_map_limit_is_refused_and_writes_nothing():
    import bpy
    import sc_blender as B
    import sc_userdata as U
    import test_addon_interface as TI

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    ob = B.grid(16, 16)
    for i in range(6):  # the grid has 'UVMap': 7 maps of the user's
        ob.data.uv_layers.new(name=f"Mine{i}")
    import functools

    op = functools.partial(bpy.ops.mesh.surface_coords_place_decal, output="MATERIAL")
    assert op(use_cursor=False, location=(-0.4, -0.3, 0.0), width=0.5, height=0.3) == {"FINISHED"}
    labels = TI.labels(TI.draw(bpy.types.VIEW3D_PT_surface_coords_placement))
    assert "Decal 0: 0.5 x 0.3" in labels
    before = U.user_data()
    B.expect_error(
        lambda: op(use_cursor=False, location=(0.4, 0.3, 0.0), width=0.4, height=0.4),
        "remove a decal (remove decal) or a uv map first",
        "8 uv maps",
    )
    U.assert_same(before, U.user_data())


@in_blender
def test_surface_decal_from_the_stored_polygon_is_decal_0_and_keeps_the_other_placed_decals():
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    P = B.ext("addon.outputs.decal_records")
    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    ob = B.grid(30, 30)
    before = U.user_data(internal=False)
    import functools

    op = functools.partial(bpy.ops.mesh.surface_coords_place_decal, output="MATERIAL")
    assert op(use_cursor=False, location=(-0.4, -0.3, 0.0), width=0.5, height=0.3) == {"FINISHED"}
    assert op(use_cursor=False, location=(0.45, 0.35, 0.0), width=0.4, height=0.4) == {"FINISHED"}
    uv1 = _loop_uv(ob.data, "SurfaceDecal.1").copy()
    quad = [B.nearest_vertex(ob, p) for p in ((-0.7, 0.2, 0), (-0.2, 0.2, 0), (-0.2, 0.7, 0), (-0.7, 0.7, 0))]
    assert bpy.ops.mesh.surface_coords_compute(corner_vertices=[{"name": "", "index": v} for v in quad]) == {
        "FINISHED"
    }
    assert bpy.ops.mesh.surface_coords_decal() == {"FINISHED"}
    assert sorted(P.decals_of(ob.data)) == [1]  # placed decal 0 was replaced, 1 kept
    np.testing.assert_array_equal(_loop_uv(ob.data, "SurfaceDecal.1"), uv1)
    uvmaps = sorted(
        n.uv_map for n in ob.material_slots[0].material.node_tree.nodes if n.bl_idname == "ShaderNodeUVMap"
    )
    assert uvmaps == ["SurfaceDecal", "SurfaceDecal.1"]
    # a new placement takes the free number 0 again, and leaves decal 1 alone
    assert op(use_cursor=False, location=(0.4, -0.5, 0.0), width=0.3, height=0.2) == {"FINISHED"}
    assert sorted(P.decals_of(ob.data)) == [0, 1]
    np.testing.assert_array_equal(_loop_uv(ob.data, "SurfaceDecal.1"), uv1)
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    U.assert_same(before, U.user_data(internal=False))


def _layer_signatures(mat):
    """{UV map: what its decal layer is made of} of a decal material, read from the node tree alone:
    for every image node, the nodes feeding the mix that lays it on (not what lies under it), each as
    (type, operation, unlinked input values), and the image. Equal signatures: the same layer."""
    nt = mat.node_tree

    def upstream(node, seen):
        for sock in node.inputs:
            for link in sock.links:
                if link.from_node not in seen:
                    seen.add(link.from_node)
                    upstream(link.from_node, seen)
        return seen

    def describe(n):
        vals = tuple(
            round(float(v), 9) if isinstance(v, float) else repr(v)
            for s in n.inputs
            if not s.is_linked and hasattr(s, "default_value")
            for v in (s.default_value if hasattr(s.default_value, "__len__") else [s.default_value])
        )
        return (
            n.bl_idname,
            getattr(n, "operation", ""),
            getattr(n, "attribute_name", ""),
            getattr(n, "uv_map", ""),
            vals,
        )

    out = {}
    for tex in (n for n in nt.nodes if n.bl_idname == "ShaderNodeTexImage"):
        uv = tex.inputs["Vector"].links[0].from_node.uv_map
        mix = next(
            l.to_node
            for l in tex.outputs["Color"].links[0].to_node.outputs[0].links
            if l.to_node.bl_idname == "ShaderNodeMixShader"
        )
        under = upstream(mix.inputs[1].links[0].from_node, {mix.inputs[1].links[0].from_node})
        mine = {mix} | upstream(mix, set()) - under - {mix.inputs[1].links[0].from_node}
        out[uv] = (tex.image.name, sorted(describe(n) for n in mine))
    return out


def _undo_context():
    import bpy

    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return bpy.context.temp_override(window=win, area=area, region=region)


@in_blender
def test_remove_decal_removes_the_middle_of_three_and_leaves_the_others_bit_for_bit():
    """Remove Decal: of three decals with images on a sphere, the middle one goes (UV map, masks,
    record, handle, material layer); the other two keep their UV maps, masks, records, handles and
    material layers exactly (compared with what was read before the removal); the user's UV maps,
    one named like ours, stay. A decal that does not exist is refused, nothing changed; undo brings
    the decal back; the default removes the last placed one and gives the active UV map back; a new
    placement takes the free number."""
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    H = B.ext("addon.outputs.decal_handle")
    P = B.ext("addon.outputs.decal_records")
    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    ob = B.uv_sphere(48, 24)
    ob.data.materials.append(bpy.data.materials.new("Paint"))
    ob.data.uv_layers.new(name="UserUV")
    ob.data.uv_layers.new(name="SurfaceDecal.5")  # the user's, named like ours
    assert ob.data.uv_layers.active.name == "UVMap"
    imgs = [bpy.data.images.new(n, 8, 8) for n in ("A", "B", "C")]
    user = {n: _loop_uv(ob.data, n).copy() for n in ("UVMap", "UserUV", "SurfaceDecal.5")}
    before_all = U.user_data(internal=False)
    import functools

    op = functools.partial(bpy.ops.mesh.surface_coords_place_decal, output="MATERIAL")
    for loc, img, handle in (
        ((1.3, 0.0, 0.2), "A", True),
        ((0.0, 1.3, 0.2), "B", True),
        ((-1.3, 0.0, 0.2), "C", False),
    ):
        assert op(use_cursor=False, location=loc, width=0.5, height=0.4, image_name=img, handle=handle) == {
            "FINISHED"
        }
    me = ob.data
    assert sorted(P.decals_of(me)) == [0, 1, 2] and me.uv_layers.active.name == "SurfaceDecal.2"
    kept = {"SurfaceDecal": "", "SurfaceDecal.2": "_2"}
    uvs = {n: _loop_uv(me, n).copy() for n in kept}
    masks = {
        f"surface_coord_decal_{m}{s}": B.attr(ob, f"surface_coord_decal_{m}{s}")[0].copy()
        for s in kept.values()
        for m in ("inside", "uv")
    }
    recs = {k: P.decal_record(me, k) for k in (0, 2)}
    sig = _layer_signatures(ob.material_slots[0].material)
    assert sorted(sig) == ["SurfaceDecal", "SurfaceDecal.1", "SurfaceDecal.2"]
    assert [sig[n][0] for n in sorted(sig)] == ["A", "B", "C"]
    import test_addon_interface as TI

    log = TI.draw(bpy.types.VIEW3D_PT_surface_coords_placement)
    assert [e[4].decal for e in log if e[:2] == ("operator", "mesh.surface_coords_remove_decal")] == [0, 1, 2]
    handle0 = next(e for e in H.handles(ob) if e[B.ext("addon.names").DECAL_ID_PROP] == 0)
    m0 = np.array(handle0.matrix_world)
    remove = bpy.ops.mesh.surface_coords_remove_decal

    # no such decal: refused, naming the decals there are, nothing changed
    # (the error report raises here; the CANCELLED it returns is not seen through bpy.ops headless)
    snap = U.user_data()
    B.expect_error(lambda: remove(decal=7), "pick decal 0, 1 or 2", "has no decal 7")
    U.assert_same(snap, U.user_data())

    with _undo_context():
        bpy.ops.ed.undo_push(message="three decals")
        snap = U.user_data()
        assert remove(decal=1) == {"FINISHED"}
        ob = bpy.data.objects["Sphere"]
        me = ob.data
        assert "SurfaceDecal.1" not in me.uv_layers
        assert not {"surface_coord_decal_inside_1", "surface_coord_decal_uv_1"} & set(me.attributes.keys())
        assert sorted(P.decals_of(me)) == [0, 2]
        assert me["surface_coords_placement"]["decal"] == 2
        assert sorted(e[B.ext("addon.names").DECAL_ID_PROP] for e in H.handles(ob)) == [0]
        np.testing.assert_array_equal(np.array(H.handles(ob)[0].matrix_world), m0)
        for n, uv in uvs.items():
            np.testing.assert_array_equal(_loop_uv(me, n), uv)
        for n, v in masks.items():
            np.testing.assert_array_equal(B.attr(ob, n)[0], v)
        assert {k: P.decal_record(me, k) for k in (0, 2)} == recs
        for n, uv in user.items():
            np.testing.assert_array_equal(_loop_uv(me, n), uv)
        assert me.uv_layers.active.name == "SurfaceDecal.2"
        # the material: exactly the two remaining layers, each as it was
        mat = ob.material_slots[0].material
        texs = [n for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage"]
        assert sorted(t.image.name for t in texs) == ["A", "C"]
        assert sorted(n.uv_map for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeUVMap") == [
            "SurfaceDecal",
            "SurfaceDecal.2",
        ]
        after = _layer_signatures(mat)
        assert after == {n: sig[n] for n in kept}
        assert "B" in bpy.data.images  # the user's image stays (unused now)
        bpy.ops.ed.undo_push(message="Remove Decal")
        assert bpy.ops.ed.undo() == {"FINISHED"}
    U.assert_same(snap, U.user_data())
    ob = bpy.data.objects["Sphere"]
    assert sorted(P.decals_of(ob.data)) == [0, 1, 2] and "SurfaceDecal.1" in ob.data.uv_layers

    # the default removes the decal placed last (the active UV map): the user's map is active again
    assert remove(decal=1) == {"FINISHED"}
    assert remove() == {"FINISHED"}
    me = ob.data
    assert sorted(P.decals_of(me)) == [0] and "SurfaceDecal.2" not in me.uv_layers
    assert me.uv_layers.active.name == "UVMap"
    np.testing.assert_array_equal(_loop_uv(me, "SurfaceDecal"), uvs["SurfaceDecal"])
    # a new decal takes the smallest free number
    assert op(use_cursor=False, location=(0.0, -1.3, 0.2), width=0.4, height=0.3, image_name="B") == {
        "FINISHED"
    }
    assert sorted(P.decals_of(me)) == [0, 1] and me["surface_coords_placement"]["decal"] == 1
    np.testing.assert_array_equal(_loop_uv(me, "SurfaceDecal"), uvs["SurfaceDecal"])
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    U.assert_same(before_all, U.user_data(internal=False))


@in_blender
def test_remove_decal_keeps_a_users_layer_of_the_same_name_and_surface_decals_layer():
    """A UV map with the removed decal's name that the ownership registry does not list (that is what
    makes a layer the user's) stays, values and all, while the decal's masks, record and material
    layer go. Surface Decal's decal 0 (no placement record) keeps its material layer when placed
    decals are removed; the report says the stored polygon (the removed decal's corners) stays."""
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    P = B.ext("addon.outputs.decal_records")
    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    ob = B.grid(30, 30)
    for img in "ABCS":
        bpy.data.images.new(img, 8, 8)
    before_all = U.user_data(internal=False)
    import functools

    op = functools.partial(bpy.ops.mesh.surface_coords_place_decal, output="MATERIAL")
    for loc, size, img in (
        ((-0.4, -0.3, 0.0), (0.5, 0.3), "A"),
        ((0.45, 0.35, 0.0), (0.4, 0.4), "B"),
        ((0.4, -0.5, 0.0), (0.3, 0.2), "C"),
    ):
        assert op(use_cursor=False, location=loc, width=size[0], height=size[1], image_name=img) == {
            "FINISHED"
        }
    me = ob.data
    B.ext("addon.ownership").forget(me, "SurfaceDecal")
    uv0 = _loop_uv(me, "SurfaceDecal").copy()
    res, text = U.capture_reports(lambda: bpy.ops.mesh.surface_coords_remove_decal(decal=0))
    assert res == {"FINISHED"}, res
    assert "'SurfaceDecal' is yours" in text, text
    np.testing.assert_array_equal(_loop_uv(me, "SurfaceDecal"), uv0)
    assert not {"surface_coord_decal_inside", "surface_coord_decal_uv"} & set(me.attributes.keys())
    assert sorted(P.decals_of(me)) == [1, 2]
    assert sorted(_layer_signatures(ob.material_slots[0].material)) == ["SurfaceDecal.1", "SurfaceDecal.2"]
    me.uv_layers.remove(me.uv_layers["SurfaceDecal"])  # the user deletes theirs
    # Surface Decal from the stored polygon (decal 2's corners) is decal 0 ...
    assert bpy.ops.mesh.surface_coords_decal(image_name="S", rotation=0.4) == {"FINISHED"}
    assert sorted(P.decals_of(me)) == [1, 2]
    sig = _layer_signatures(ob.material_slots[0].material)
    assert (
        sorted(sig) == ["SurfaceDecal", "SurfaceDecal.1", "SurfaceDecal.2"] and sig["SurfaceDecal"][0] == "S"
    )
    # ... and removing the placed decals leaves its layer as it was (rotation and all)
    res, text = U.capture_reports(lambda: bpy.ops.mesh.surface_coords_remove_decal())
    assert res == {"FINISHED"}, res
    assert "Decal 2 removed" in text and "the stored polygon is still decal 2's corners" in text, text
    assert _layer_signatures(ob.material_slots[0].material) == {
        n: sig[n] for n in ("SurfaceDecal", "SurfaceDecal.1")
    }
    B.edit_select(ob)  # from Edit Mode too, and back to it
    assert bpy.ops.mesh.surface_coords_remove_decal() == {"FINISHED"}
    assert ob.mode == "EDIT"
    bpy.ops.object.mode_set(mode="OBJECT")
    assert P.decals_of(me) == {} and not {"SurfaceDecal.1", "SurfaceDecal.2"} & set(me.uv_layers.keys())
    assert _layer_signatures(ob.material_slots[0].material) == {"SurfaceDecal": sig["SurfaceDecal"]}
    B.expect_error(lambda: bpy.ops.mesh.surface_coords_remove_decal(), "place a decal first")
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    U.assert_same(before_all, U.user_data(internal=False))
