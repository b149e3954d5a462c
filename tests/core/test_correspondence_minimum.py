"""Correspondence refinement lands on the minimiser of U(x) = sum_i b_i d^2(x, u_i), also next to
the polygon's corners: against pairs whose map is known (an isometric fold, and a fold of a sheet
stretched 1.5x along x: the truth is the same vertex index), and on held-out real poses. U is
recomputed independently with pygeodesic on the whole target: at vertices from the corners, and at
each refined point by inserting the point into its triangle and propagating from it."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import triangles

import core
from core.mesh import shapes
from core.reconstruct.center_of_mass import MINIMUM_TOL

N = 41  # grid vertices per side; spacing H on [-1, 1]
H = 2.0 / (N - 1)


def _pygeodesic():
    from pygeodesic import geodesic

    return geodesic


def _distances(V, F, sources):
    """(M, s) exact distances from each of ``sources`` over the whole mesh."""
    alg = _pygeodesic().PyGeodesicAlgorithmExact(
        np.ascontiguousarray(V, float), np.ascontiguousarray(F, np.int32)
    )
    out = [alg.geodesicDistances(np.array([int(s)], np.int32), None)[0] for s in sources]
    return np.stack([np.asarray(d, float) for d in out], 1)


def _distances_from_point(V, F, face, bary, targets):
    """(len(targets),) exact distances from the surface point ``bary`` of triangle ``face``: the
    point is inserted as a vertex (into the triangle, or into the edge it lies on)."""
    b = np.where(bary < 1e-4, 0.0, bary)  # no sliver triangles (pygeodesic needs angles > 1e-5)
    b /= b.sum()
    tri = F[face]
    if (b > 0).sum() == 1:
        return _distances(V, F, [tri[np.argmax(b)]])[targets, 0]
    p = len(V)
    V2 = np.r_[V, [b @ V[tri]]]
    keep = np.ones(len(F), bool)
    keep[face] = False
    new = []
    if (b > 0).all():
        new = [[tri[0], tri[1], p], [tri[1], tri[2], p], [tri[2], tri[0], p]]
    else:  # on the edge a -> c opposite the zero coordinate
        k = int(np.argmin(b))
        a, c, o = tri[(k + 1) % 3], tri[(k + 2) % 3], tri[k]
        new = [[a, p, o], [p, c, o]]
        twin = np.flatnonzero(((F == c) | (F == a)).sum(1) == 2)
        twin = twin[twin != face]
        for t in twin:  # the triangle across the edge runs c -> a
            keep[t] = False
            d = next(v for v in F[t] if v not in (a, c))
            new += [[c, p, d], [p, a, d]]
    F2 = np.r_[F[keep], np.array(new)]
    return _distances(V2, F2, [p])[targets, 0]


def _one_ring(F, face):
    """The vertices of the triangles around the corners of triangle ``face``."""
    return np.unique(F[np.isin(F, F[face]).any(1)])


def _off_minimum(V, F, corners, m, rows):
    """Rows of ``rows`` whose refined point (of correspondence ``m``) has a larger U (independent
    distances) than a vertex of its triangle's one-ring, beyond the stated tolerance:
    [(row, excess in units of the triangle's longest edge squared)]."""
    weights = m.weights
    D2 = _distances(V, F, corners) ** 2
    bad = []
    for r in rows:
        f = int(m.target_faces[r])
        Ux = weights[r] @ _distances_from_point(V, F, f, m.target_barycentric[r], corners) ** 2
        ring = _one_ring(F, f)
        P = V[F[f]]
        e2 = max(((P - np.roll(P, 1, axis=0)) ** 2).sum(1))
        excess = (Ux - (D2[ring] @ weights[r]).min()) / e2
        if excess > MINIMUM_TOL:
            bad.append((int(r), round(float(excess), 3)))
    return bad


def _fold(V, x0, angle):
    """Isometric fold of a sheet in z = 0 along the line x = x0 by ``angle`` (radians)."""
    s = np.maximum(V[:, 0] - x0, 0.0)
    out = V.copy()
    out[:, 0] = np.where(V[:, 0] > x0, x0 + s * np.cos(angle), V[:, 0])
    out[:, 2] = np.where(V[:, 0] > x0, s * np.sin(angle), 0.0)
    return out


def _folded_pair(stretch):
    """A jittered flat sheet with a pentagon, and the same sheet (x scaled by ``stretch``) folded
    by 2.6 rad along the column of edges next to corner 3: same vertex indices, so the true image
    of source vertex v is target vertex v (a fold along edges is an isometry, and on a flat sheet
    the centre of mass is the affine combination, which the stretch preserves)."""
    V, F = shapes.grid(N, size=2.0, jitter=0.3, seed=1)
    corners = [int(c) for c in core.geodesic_polygon(V, F, 20 * N + 20, 0.6, 5, snap=True, rotation=0.3)]
    j = corners[3] % N + 1
    V[np.arange(N) * N + j, 0] = -1.0 + j * H  # the crease column straight, on edges
    T = V * [stretch, 1.0, 1.0]
    return V, F, corners, _fold(T, stretch * (-1.0 + j * H), 2.6)


def _near_corners(F, corners, rows_of, rings=2):
    """Indices into ``rows_of`` (source vertices) within ``rings`` edges of a corner."""
    near = np.zeros(F.max() + 1, bool)
    near[corners] = True
    for _ in range(rings):
        near[F[near[F].any(1)].ravel()] = True
    return np.flatnonzero(near[rows_of])


@pytest.mark.parametrize("stretch", [1.0, 1.5])
def test_points_next_to_corners_land_on_the_truth_at_local_minima_of_U(stretch):
    """Every source vertex maps within 0.75 edges of its true image (the fast exp^{-1} estimate on
    the crease costs up to ~0.7 edges: measured 0.66 for the fold, 0.57 stretched; starting from
    the smallest |grad U| instead put points 1.9 and 1.5 edges away), and the refined points of
    the source vertices within 2 edges of a corner are local minimisers of U: no vertex of their
    triangle's one-ring has a U lower by more than the stated tolerance."""
    V, F, corners, T = _folded_pair(stretch)
    m = core.correspond(V, F, corners, T, F, corners)
    rows = _near_corners(F, corners, m.source_vertices)
    assert len(rows) > 30, "the test needs source points next to the corners"
    h = np.median(np.linalg.norm(T[F] - T[np.roll(F, 1, axis=1)], axis=-1))  # the target's edge
    err = np.linalg.norm(m.target_points - T[m.source_vertices], axis=1) / h
    assert err.max() < 0.75, f"{(err > 0.75).sum()} points off the truth, up to {err.max():.2f} edges"
    # a source vertex on a side maps onto the target's side, where inside is either answer
    assert m.target_minimum.all() and m.target_inside.mean() > 0.99
    assert _off_minimum(T, F, corners, m, rows) == []
    # the discrete answer is the whole mesh's vertex minimising U
    D2 = _distances(T, F, corners) ** 2
    np.testing.assert_array_equal(m.target_vertices, np.argmin(m.weights @ D2.T, axis=1))


# (a 0.108 pentagon at 2286 winds around a leg of pose 07: its sides enclose 704 vertices reaching
# 0.41 away, what the directions do not, and it is refused)
@pytest.mark.parametrize("center,radius,n", [(446, 0.083, 6), (2286, 0.09, 5)])
def test_camel_poses_map_to_local_minima_of_U(shared_mesh, center, radius, n):
    """Held-out real data: a polygon on the camel in one gallop pose (10) mapped onto another (07,
    a remeshing: no shared connectivity; the corners by position). Every mapped point's vertex is
    the whole target's minimiser of U and the point lies within one edge of it; no vertex of the
    point's one-ring has a lower U (U at the point from its triangle's corners, as for a plane:
    U(x) = sum_k l_k (U_k - |p_k - x|^2); exactly, by a propagation from the point, for the
    points next to corners). Starting from the smallest |grad U| put a point 8 edges from the
    minimiser on the first; on the second the zero of the estimated grad U is off the minimum at
    one point (by half an edge squared in U). Points whose minimiser lies past the searched margin
    are outside the target polygon (one on the second, flagged not a verified minimum)."""
    Vs, fs = shared_mesh("camel-gallop-10.off")
    Vt, ft = shared_mesh("camel-gallop-07.off")
    Fs, Ft = triangles(fs), triangles(ft)
    ct = [int(c) for c in core.geodesic_polygon(Vt, Ft, center, radius, n, snap=True)]
    shift = Vt.mean(0) - Vs.mean(0)  # the poses are near each other
    cs = [int(np.argmin(((Vs + shift - Vt[c]) ** 2).sum(1))) for c in ct]
    m = core.correspond(Vs, Fs, cs, Vt, Ft, ct, workers=1)
    assert len(m.source_vertices) > 40
    inside = m.target_inside
    assert m.target_minimum[inside].all() and inside.mean() > 0.95
    D2 = _distances(Vt, Ft, ct) ** 2
    U = m.weights @ D2.T  # (r, M)
    best = np.argmin(U, axis=1)
    np.testing.assert_array_equal(m.target_vertices[inside], best[inside])
    ring_edge = np.array(
        [
            np.linalg.norm(Vt[_one_ring(Ft, int(np.flatnonzero((Ft == b).any(1))[0]))] - Vt[b], axis=1).max()
            for b in best
        ]
    )
    gap = np.linalg.norm(m.target_points - Vt[best], axis=1)
    assert (gap <= ring_edge)[inside].all(), np.flatnonzero(inside & (gap > ring_edge))
    tri = Ft[m.target_faces]
    P = Vt[tri]
    Ux = np.einsum(
        "rk,rk->r",
        m.target_barycentric,
        np.take_along_axis(U, tri, 1) - ((P - m.target_points[:, None]) ** 2).sum(-1),
    )
    e2 = ((P - np.roll(P, 1, axis=1)) ** 2).sum(-1).max(1)
    ring_min = np.array([U[r, _one_ring(Ft, f)].min() for r, f in enumerate(m.target_faces)])
    excess = (Ux - ring_min) / e2
    assert (excess[inside] <= MINIMUM_TOL).all(), [
        (int(r), round(float(excess[r]), 3)) for r in np.flatnonzero(inside & (excess > MINIMUM_TOL))
    ]
    near = _near_corners(Fs, cs, m.source_vertices)
    assert len(near) > 10
    assert _off_minimum(Vt, Ft, ct, m, near[:: max(1, len(near) // 12)]) == []


def test_the_minimiser_over_a_triangle_is_that_of_the_quadratic():
    """core.reconstruct.center_of_mass.minimise_on_triangles against dense sampling of each triangle: U(x) =
    |x - c|^2 + u0 (Hessian 2 I) given by its corner values, with c inside, outside and on the
    far side of random triangles."""
    from core.reconstruct.center_of_mass import minimise_on_triangles

    rng = np.random.default_rng(0)
    P = rng.normal(size=(200, 3, 3))
    c = P.mean(1) + rng.normal(scale=1.5, size=(200, 3))
    U = ((P - c[:, None]) ** 2).sum(-1) + rng.normal(size=(200, 1))
    lam, val = minimise_on_triangles(U, P)
    assert (lam >= -1e-12).all() and np.allclose(lam.sum(1), 1)
    a, b = np.meshgrid(np.linspace(0, 1, 201), np.linspace(0, 1, 201))
    keep = a + b <= 1
    L = np.stack([1 - a[keep] - b[keep], a[keep], b[keep]], -1)  # (s, 3)
    X = np.einsum("sk,qkd->qsd", L, P)
    sampled = (((X - c[:, None]) ** 2).sum(-1) + (U[:, 0] - ((P[:, 0] - c) ** 2).sum(-1))[:, None]).min(1)
    assert (val <= sampled + 1e-12).all()
    assert np.allclose(val, sampled, atol=1e-3 * np.abs(sampled).max())
