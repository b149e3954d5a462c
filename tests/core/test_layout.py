"""Seamless adjacent decals: several quads sharing sides, one UV map (core.layout_uv).

The surface is a sheet rolled onto a cylinder (developable: lengths along it are those of the flat
sheet), meshed on a grid whose lines are geodesics (rulings along the axis, circles around it), so the
layout's sides pass through mesh vertices: the UV of both polygons at the same vertex is compared
directly, and values along a side are checked against the closed form (linear in arc length).
"""

import numpy as np
import pytest

import core

NX, NY, STEP = 25, 17, 8  # grid vertices; corners every STEP vertices -> 3 x 2 quads
R = 1.2  # cylinder radius
H = 0.05  # grid spacing along the surface


def rolled_sheet():
    u = np.arange(NX) * H  # arc length around the cylinder
    v = np.arange(NY) * H  # along the axis
    uu, vv = np.meshgrid(u, v)  # (NY, NX)
    verts = np.stack([R * np.sin(uu / R), vv, R * (1 - np.cos(uu / R))], -1).reshape(-1, 3)
    idx = np.arange(NX * NY).reshape(NY, NX)
    a, b, c, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, 1:], idx[1:, :-1]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return verts, faces, idx, uu.ravel(), vv.ravel()


def layout(idx):
    cols = (NX - 1) // STEP
    rows = (NY - 1) // STEP
    quads = []
    for r in range(rows):
        for c in range(cols):
            x0, x1, y0, y1 = c * STEP, (c + 1) * STEP, r * STEP, (r + 1) * STEP
            quads.append([idx[y0, x0], idx[y0, x1], idx[y1, x1], idx[y1, x0]])
    return np.array(quads), cols


@pytest.fixture(scope="module")
def computed():
    verts, faces, idx, u, v = rolled_sheet()
    quads, cols = layout(idx)
    return verts, faces, idx, u, v, quads, cols, core.layout_uv(verts, faces, quads, cols)


def _shared(res_a, res_b):
    common, ia, ib = np.intersect1d(res_a.vertices, res_b.vertices, return_indices=True)
    return common, ia, ib


def test_uv_jump_across_every_shared_side_is_below_a_thousandth_of_a_cell(computed):
    verts, faces, idx, u, v, quads, cols, lay = computed
    k = len(quads)
    pairs = [(a, b) for a in range(k) for b in range(a + 1, k) if len(set(quads[a]) & set(quads[b])) == 2]
    assert len(pairs) == 7, pairs  # 3 x 2 cells: 4 vertical + 3 horizontal sides
    for a, b in pairs:
        ra, rb = lay.coordinates[a], lay.coordinates[b]
        common, ia, ib = _shared(ra, rb)
        assert len(common) == STEP + 1, f"side {a}|{b}: {len(common)} vertices on it"
        uva = ra.weights[ia] @ lay.targets[a]
        uvb = rb.weights[ib] @ lay.targets[b]
        jump = np.max(np.abs(uva - uvb)) / lay.cell
        assert jump < 1e-3, f"UV jump {jump:.2e} cells across the side of polygons {a} and {b}"
    assert lay.shared_jump < 1e-3


def test_uv_layout_covers_the_layout_and_puts_corners_on_the_regular_grid(computed):
    verts, faces, idx, u, v, quads, cols, lay = computed
    inside = (u <= (NX - 1) * H + 1e-12) & (v <= (NY - 1) * H + 1e-12)
    assert not np.isnan(lay.uv[inside]).any(), "a vertex of the layout got no UV"
    for j, quad in enumerate(quads):
        c, r = j % cols, j // cols
        want = np.array([(c, r), (c + 1, r), (c + 1, r + 1), (c, r + 1)]) * lay.cell
        assert np.allclose(lay.uv[quad], want, atol=1e-12)
    # every UV lies in the layout's rectangle and increases with the surface's own coordinates
    assert lay.uv[:, 0].min() >= -1e-9 and lay.uv[:, 0].max() <= cols * lay.cell + 1e-9
    assert np.corrcoef(lay.uv[:, 0], u)[0, 1] > 0.99 and np.corrcoef(lay.uv[:, 1], v)[0, 1] > 0.99


def test_interpolation_from_all_layout_corners_is_continuous_and_linear_along_the_sides(computed):
    """The paper's continuous interpolant from tiling: values at every corner of the layout,
    interpolated in each quad, agree on the shared sides and equal the closed form there (linear in
    the side's arc length between its two corner values)."""
    verts, faces, idx, u, v, quads, cols, lay = computed
    rng = np.random.default_rng(7)
    corner_vertices = np.unique(quads)
    f = dict(zip(corner_vertices.tolist(), rng.normal(size=len(corner_vertices))))
    k = len(quads)
    checked = 0
    for a in range(k):
        for b in range(a + 1, k):
            side = sorted(set(quads[a]) & set(quads[b]))
            if len(side) != 2:
                continue
            ra, rb = lay.coordinates[a], lay.coordinates[b]
            common, ia, ib = _shared(ra, rb)
            fa = core.interpolate(ra.weights[ia], np.array([f[int(c)] for c in quads[a]]))
            fb = core.interpolate(rb.weights[ib], np.array([f[int(c)] for c in quads[b]]))
            assert np.max(np.abs(fa - fb)) < 1e-9, f"interpolant jumps across the side of {a} and {b}"
            p, q = side
            length = np.hypot(u[q] - u[p], v[q] - v[p])  # the side is a grid line: arc length exact
            t = np.hypot(u[common] - u[p], v[common] - v[p]) / length
            closed = (1 - t) * f[p] + t * f[q]
            assert np.max(np.abs(fa - closed)) < 1e-9, f"side {p}-{q} is not linear in arc length"
            checked += 1
    assert checked == 7


def test_inconsistent_layout_is_refused_naming_the_vertex():
    verts, faces, idx, u, v = rolled_sheet()
    quads, cols = layout(idx)
    quads[1] = np.roll(quads[1], 1)  # second quad's corners rotated: its cell corners disagree
    with pytest.raises(core.PolygonError, match="lands on different cell corners"):
        core.layout_uv(verts, faces, quads, cols)
    with pytest.raises(core.PolygonError, match="quads"):
        core.layout_uv(verts, faces, quads[:, :3], cols)


# ---- a layout marked by edge loops (what a user selects in Edit Mode) ----------------------------------


def _grid_line_edges(idx, xs, ys, x_range, y_range):
    """Mesh edges along the grid lines x = xs (from y_range[0] to y_range[1]) and y = ys."""
    e = []
    for x in xs:
        e += [(idx[y, x], idx[y + 1, x]) for y in range(y_range[0], y_range[1])]
    for y in ys:
        e += [(idx[y, x], idx[y, x + 1]) for x in range(x_range[0], x_range[1])]
    return np.array(e)


def test_layout_from_edge_loops_gives_the_cells_corner_lists():
    verts, faces, idx, *_ = rolled_sheet()
    want, cols = layout(idx)
    xs, ys = [c * STEP for c in range(cols + 1)], [r * STEP for r in range(len(want) // cols + 1)]
    edges = _grid_line_edges(idx, xs, ys, (0, xs[-1]), (0, ys[-1]))
    rng = np.random.default_rng(3)
    quads, got_cols = core.layout_from_edges(verts, faces, edges[rng.permutation(len(edges))][:, ::-1])
    assert got_cols == cols
    np.testing.assert_array_equal(quads, want)
    # a strip (one row) somewhere inside the sheet, its rim away from the mesh's border
    edges = _grid_line_edges(idx, [2, 7, 12, 17], [3, 9], (2, 17), (3, 9))
    quads, got_cols = core.layout_from_edges(verts, faces, edges)
    assert got_cols == 3 and len(quads) == 3
    np.testing.assert_array_equal(quads[1], [idx[3, 7], idx[3, 12], idx[9, 12], idx[9, 7]])
    lay = core.layout_uv(verts, faces, quads, got_cols)
    assert lay.shared_jump < 1e-3


def test_layout_from_edges_on_a_closed_surface_takes_the_smaller_piece():
    from core.mesh import shapes

    V, F = shapes.icosphere(3)
    # a quad of great-circle-ish edge runs: the 4 sides of a small cell found by walking the mesh
    tri = F[0]
    a, b, c = (int(x) for x in tri)
    other = [int(x) for x in F[(np.isin(F, [a, c]).sum(1) == 2) & ~(F == b).any(1)][0] if x not in (a, c)][0]
    edges = np.array([(a, b), (b, c), (c, other), (other, a)])
    quads, cols = core.layout_from_edges(V, F, edges, turn_degrees=10.0)
    assert cols == 1 and len(quads) == 1 and set(quads[0].tolist()) == {a, b, c, other}
    # counter-clockwise about the outward normal (not mirrored)
    P = V[quads[0]]
    assert np.dot(np.cross(P[1] - P[0], P[3] - P[0]), P.mean(0)) > 0


def test_layout_from_edges_refuses_what_is_not_a_grid():
    verts, faces, idx, *_ = rolled_sheet()
    with pytest.raises(core.PolygonError, match="end at vertex"):
        core.layout_from_edges(verts, faces, _grid_line_edges(idx, [2, 7], [3], (2, 7), (3, 9)))
    # an L of three cells: not a full grid
    e = np.r_[
        _grid_line_edges(idx, [0, 8, 16], [0, 8], (0, 16), (0, 8)),
        _grid_line_edges(idx, [0, 8], [16], (0, 8), (8, 16)),
    ]
    with pytest.raises(core.PolygonError, match="do not fill"):
        core.layout_from_edges(verts, faces, e)
    with pytest.raises(core.PolygonError, match="4 sides"):
        core.layout_from_edges(verts, faces, [(0, 1), (1, 2)])
