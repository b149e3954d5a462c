"""Through bpy.ops: Seamless Layout UV (mesh.surface_coords_layout)."""

from sc_harness import in_blender


def _grid_layout(B, bpy):
    """A 25 x 17-vertex grid (Blender's primitive, 24 x 16 faces) and a 3 x 2 layout of quads on
    its vertices every 8 steps; vertex (column i, row j) found by position."""
    import numpy as np

    ob = B.grid(24, 16, size=2.0)
    co = B.positions(ob)
    xs, ys = np.unique(np.round(co[:, 0], 6)), np.unique(np.round(co[:, 1], 6))
    vid = {}
    for k, (x, y) in enumerate(np.round(co[:, :2], 6)):
        vid[(int(np.searchsorted(xs, x)), int(np.searchsorted(ys, y)))] = k
    quads = []
    for r in range(2):
        for c in range(3):
            i0, i1, j0, j1 = 8 * c, 8 * (c + 1), 8 * r, 8 * (r + 1)
            quads.append([vid[(i0, j0)], vid[(i1, j0)], vid[(i1, j1)], vid[(i0, j1)]])
    return ob, quads


@in_blender
def test_layout_uv_map_is_seamless_across_shared_sides_and_cleared():
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    ob, quads = _grid_layout(B, bpy)
    snap = B.snapshot(ob)
    text = "; ".join(" ".join(str(v) for v in q) for q in quads)
    B.activate(ob)
    assert bpy.ops.mesh.surface_coords_layout(polygons=text, columns=3) == {"FINISHED"}
    me = ob.data
    assert me.uv_layers.active.name == "SurfaceLayout"
    uv = np.empty(len(me.loops) * 2, np.float32)
    me.uv_layers["SurfaceLayout"].uv.foreach_get("vector", uv)
    uv = uv.reshape(-1, 2)
    lv = np.empty(len(me.loops), np.int32)
    me.loops.foreach_get("vertex_index", lv)
    per_vertex = np.full((len(me.vertices), 2), np.nan)
    per_vertex[lv] = uv
    cell = 1.0 / 3
    for j, q in enumerate(quads):  # corners on the regular grid of cells
        c, r = j % 3, j // 3
        want = np.array([(c, r), (c + 1, r), (c + 1, r + 1), (c, r + 1)]) * cell
        assert np.allclose(per_vertex[q], want, atol=1e-6)
    # reference: each quad's own coordinates (core, computed here), mapped to its cell
    verts, tris = B.positions(ob, True), B.triangles(ob)
    refs = [core.surface_coordinates(verts, tris, q) for q in quads]
    sides = 0
    for a in range(6):
        for b in range(a + 1, 6):
            if len(set(quads[a]) & set(quads[b])) != 2:
                continue
            common, ia, ib = np.intersect1d(refs[a].vertices, refs[b].vertices, return_indices=True)
            assert len(common) >= 9
            ta = (np.array([(0, 0), (1, 0), (1, 1), (0, 1)]) + (a % 3, a // 3)) * cell
            tb = (np.array([(0, 0), (1, 0), (1, 1), (0, 1)]) + (b % 3, b // 3)) * cell
            jump = np.max(np.abs(refs[a].weights[ia] @ ta - refs[b].weights[ib] @ tb)) / cell
            assert jump < 1e-3, f"UV jump {jump:.1e} cells across the side of quads {a} and {b}"
            assert np.max(np.abs(per_vertex[common] - refs[a].weights[ia] @ ta)) / cell < 1e-5
            sides += 1
    assert sides == 7
    bpy.ops.mesh.surface_coords_clear()
    assert "SurfaceLayout" not in me.uv_layers
    B.assert_untouched(ob, snap)


@in_blender
def test_layout_errors_say_what_to_fix_and_write_nothing():
    import bpy
    import sc_blender as B

    ob, quads = _grid_layout(B, bpy)
    B.activate(ob)
    B.expect_error(
        lambda: bpy.ops.mesh.surface_coords_layout(polygons="0 1 2", columns=1), "4 corners per quad"
    )
    B.expect_error(
        lambda: bpy.ops.mesh.surface_coords_layout(polygons="0 1 2 99999", columns=1), "use vertices"
    )
    B.expect_error(
        lambda: bpy.ops.mesh.surface_coords_layout(polygons="", columns=1), "give the layout's quads"
    )
    q = list(quads)
    q[1] = q[1][1:] + q[1][:1]
    text = "; ".join(" ".join(str(v) for v in x) for x in q)
    B.expect_error(
        lambda: bpy.ops.mesh.surface_coords_layout(polygons=text, columns=3), "different cell corners"
    )
    assert "SurfaceLayout" not in ob.data.uv_layers


def _grid_vertex_ids(B, ob):
    import numpy as np

    co = B.positions(ob)
    xs, ys = np.unique(np.round(co[:, 0], 6)), np.unique(np.round(co[:, 1], 6))
    return {
        (int(np.searchsorted(xs, x)), int(np.searchsorted(ys, y))): k
        for k, (x, y) in enumerate(np.round(co[:, :2], 6))
    }


def _loop_edges(vid, xs, ys, x_range, y_range):
    e = [(vid[(x, y)], vid[(x, y + 1)]) for x in xs for y in range(*y_range)]
    return e + [(vid[(x, y)], vid[(x + 1, y)]) for y in ys for x in range(*x_range)]


@in_blender
def test_layout_from_edge_loops_selected_in_edit_mode_is_the_corner_list_layout():
    """The 3 x 2 layout marked by selecting its edge loops (the grid lines every 8 edges) gives exactly the
    UV map of the same quads given as corner lists."""
    import bpy
    import numpy as np
    import sc_blender as B

    ob, quads = _grid_layout(B, bpy)
    vid = _grid_vertex_ids(B, ob)
    text = "; ".join(" ".join(str(v) for v in q) for q in quads)
    B.activate(ob)
    assert bpy.ops.mesh.surface_coords_layout(polygons=text, columns=3) == {"FINISHED"}
    want = B.uv_by_vertex(ob, "SurfaceLayout")
    bpy.ops.mesh.surface_coords_clear()
    snap = B.snapshot(ob)
    B.edit_select(ob, edges=_loop_edges(vid, [0, 8, 16, 24], [0, 8, 16], (0, 24), (0, 16)))
    assert bpy.ops.mesh.surface_coords_layout() == {"FINISHED"}
    assert ob.mode == "EDIT"  # the user's mode is given back
    bpy.ops.object.mode_set(mode="OBJECT")
    got = B.uv_by_vertex(ob, "SurfaceLayout")
    known = ~np.isnan(want[:, 0])
    assert known.sum() == len(ob.data.vertices)
    np.testing.assert_allclose(got, want, atol=1e-6)
    # a strip of two cells inside the grid, its rim away from the border: cells left to right
    bpy.ops.mesh.surface_coords_clear()
    B.edit_select(ob, edges=_loop_edges(vid, [4, 10, 16], [3, 11], (4, 16), (3, 11)))
    assert bpy.ops.mesh.surface_coords_layout() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    got = B.uv_by_vertex(ob, "SurfaceLayout")
    corners = [(4, 3), (10, 3), (16, 3), (4, 11), (10, 11), (16, 11)]
    uv = np.array([got[vid[c]] for c in corners])
    np.testing.assert_allclose(uv, [(0, 0), (0.5, 0), (1, 0), (0, 0.5), (0.5, 0.5), (1, 0.5)], atol=1e-6)
    bpy.ops.mesh.surface_coords_clear()
    B.assert_untouched(ob, snap)


@in_blender
def test_layout_from_edges_that_bound_no_grid_says_what_to_fix_and_writes_nothing():
    import bpy
    import sc_blender as B

    ob, _ = _grid_layout(B, bpy)
    vid = _grid_vertex_ids(B, ob)
    snap = B.snapshot(ob)
    B.edit_select(ob, edges=_loop_edges(vid, [4, 10], [3], (4, 10), (3, 11)))  # a U: loose ends
    B.expect_error(lambda: bpy.ops.mesh.surface_coords_layout(), "end at vertex")
    B.edit_select(ob, verts=[0, 1, 2])
    B.expect_error(lambda: bpy.ops.mesh.surface_coords_layout(), "select the layout's edge loops")
    bpy.ops.object.mode_set(mode="OBJECT")
    assert "SurfaceLayout" not in ob.data.uv_layers
    B.assert_untouched(ob, snap)
