"""Pinned constructions of the layout and the placer, each against a closed form of its own:

- a layout's cells are squares fitting the unit square, 1 / max(columns, rows) wide, and on a flat
  sheet each quad's UVs are the affine map of the sheet onto its cell (linear precision);
- a vertex on a shared side keeps the UV of the first quad listed (``LayoutUV.owner``);
- a moved centre (an offset, a handle) gets a region holding every face within its reach, not the
  last centre's region when its ball does not fit in it.
"""

import numpy as np

import core
from core.corners.surface_point import closest_points
from core.mesh import shapes

N, STEP = 13, 4  # a 13 x 13 sheet, quads STEP edges wide
H = 2.0 / (N - 1)  # grid spacing of shapes.grid(N, 2.0)


def _quads(columns, rows):
    idx = np.arange(N * N).reshape(N, N)  # idx[row (y), column (x)]
    out = []
    for r in range(rows):
        for c in range(columns):
            x0, x1, y0, y1 = c * STEP, (c + 1) * STEP, r * STEP, (r + 1) * STEP
            out.append([idx[y0, x0], idx[y0, x1], idx[y1, x1], idx[y1, x0]])
    return np.array(out)


def test_layout_cells_fit_the_unit_square_when_there_are_more_rows_than_columns():
    V, F = shapes.grid(N, 2.0)
    columns, rows = 2, 3
    quads = _quads(columns, rows)
    lay = core.layout_uv(V, F, quads, columns)
    assert lay.cell == 1.0 / max(columns, rows)
    covered = ~np.isnan(lay.uv[:, 0])
    assert lay.uv[covered].min() >= -1e-12 and lay.uv[covered].max() <= 1 + 1e-12
    # the sheet, scaled by cell / (quad width), shifted so that quad 0's first corner is at the origin
    side = STEP * H
    want = (V[:, :2] - V[quads[0][0], :2]) / side * lay.cell
    np.testing.assert_allclose(lay.uv[covered], want[covered], atol=1e-9)
    assert covered.sum() == (columns * STEP + 1) * (rows * STEP + 1)


def test_a_vertex_on_a_shared_side_keeps_the_uv_of_the_first_quad_listed():
    V, F = shapes.grid(N, 2.0)
    columns, rows = 3, 2
    quads = _quads(columns, rows)
    lay = core.layout_uv(V, F, quads, columns)
    cover = {}
    for j, res in enumerate(lay.coordinates):
        for k, v in enumerate(res.vertices.tolist()):
            cover.setdefault(v, []).append((j, k))
    shared = {v: js for v, js in cover.items() if len(js) > 1}
    # the inner grid lines: columns - 1 vertical, rows - 1 horizontal, crossing at (columns-1)(rows-1)
    lines = (columns - 1) * (rows * STEP + 1) + (rows - 1) * (columns * STEP + 1) - (columns - 1) * (rows - 1)
    assert len(shared) == lines
    for v, js in shared.items():
        j, k = min(js)
        assert lay.owner[v] == j, (
            f"vertex {v} on the shared side of {[q for q, _ in js]}: owner {lay.owner[v]}"
        )
        here = (lay.coordinates[j].weights @ lay.targets[j])[k]  # as layout_uv computes it
        assert np.array_equal(lay.uv[v], here), "a later quad overwrote the UV of a shared side"


def test_a_moved_centre_gets_a_region_holding_every_face_within_its_reach():
    V, F = shapes.grid(41, 2.0)  # flat: geodesic distances are Euclidean
    pl = core.Placer(V, F)
    c = closest_points(V, F, [[0.013, -0.021, 0.1]]).points()[0]
    x0 = c.position(V, F)
    reach = 0.3
    fr0 = pl.frame(c, reach)
    extent = np.linalg.norm(V[F[np.unique(fr0.origin)]].reshape(-1, 3) - x0, axis=1).max()
    # a centre still inside the first region, whose ball of the same reach sticks out of it
    moved = closest_points(V, F, [x0 + [extent - 3 * 0.05, 0.0, 0.0]]).points()[0]
    x1 = moved.position(V, F)
    assert np.linalg.norm(x1 - x0) + reach > extent
    assert moved.face in set(fr0.origin.tolist())
    fr1 = pl.frame(moved, reach)
    near = np.flatnonzero((np.linalg.norm(V[F] - x1, axis=2) <= reach).all(1))
    missing = np.setdiff1d(near, fr1.origin)
    assert len(missing) == 0, f"{len(missing)} faces within {reach} of the moved centre are not in its region"
