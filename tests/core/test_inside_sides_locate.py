"""Where a traced side's points lie on the mesh (core.inside.sides.locate_path): the vertex or edge of
each point, against the definition measured over every edge of the mesh by brute force."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import triangles

import core
from core.distances.geodesic import GeodesicSolver
from core.errors import MeshError
from core.inside.sides import locate_path, side_strip
from core.mesh.shapes import grid


def nearest_element(points: np.ndarray, V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The definition, point by point: the nearest of all the mesh's edges (sorted (a, b), the first
    in sorted order among equally near ones), (vertex, -1) when the point is at one of its ends."""
    E = np.unique(np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1), axis=0)
    a, b = [], []
    for q in points:
        A, B = V[E[:, 0]], V[E[:, 1]]
        ab = B - A
        t = np.clip(((q - A) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-300), 0, 1)
        e = int(np.argmin(((A + t[:, None] * ab - q) ** 2).sum(1)))
        span = np.linalg.norm(ab[e])
        if t[e] * span <= 1e-9 * span:
            a.append(E[e, 0]), b.append(-1)
        elif (1 - t[e]) * span <= 1e-9 * span:
            a.append(E[e, 1]), b.append(-1)
        else:
            a.append(E[e, 0]), b.append(E[e, 1])
    return np.array(a), np.array(b)


def polygon_side_paths(V, F, corners):
    """[(points, strip vertices, strip faces)] of every side of the polygon on ``corners``: the MMP
    path on the strip the sides are traced on."""
    pol = core.SurfacePolygon(V, F, corners, workers=1)
    n = len(pol.local_corners)
    L = pol.corner_distances[(np.arange(n) + 1) % n, np.arange(n)]
    out = []
    for i in range(n):
        sub, s, t = side_strip(pol.region, pol.dist, pol.local_corners, L, i)
        out.append((GeodesicSolver(sub.vertices, sub.faces).path(s, t)[1], sub.vertices, sub.faces))
    return out


@pytest.mark.parametrize("name", ["stanford-bunny.obj", "spot.obj", "camel-gallop-01.off"])
def test_the_traced_sides_points_are_located_on_the_nearest_edge_of_the_whole_strip(shared_mesh, name):
    """On real meshes: every point of every side's exact geodesic gets the element the brute force
    over all the strip's edges gives (edges crossed and vertices passed alike)."""
    V, faces = shared_mesh(name)
    F = triangles(faces)
    rng = np.random.default_rng(3)
    area = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1).sum()
    checked = 0
    for _ in range(6):
        c = int(rng.integers(len(V)))
        try:
            corners = core.geodesic_polygon(
                V,
                F,
                c,
                radius=0.05 * float(np.sqrt(area)),
                n=4,
                rotation=float(rng.uniform(0, 6.3)),
                snap=True,
            )
            sides = polygon_side_paths(V, F, corners)
        except core.PolygonError:
            continue
        for pts, SV, SF in sides:
            a, b = locate_path(pts, SV, SF)
            ra, rb = nearest_element(pts, SV, SF)
            np.testing.assert_array_equal(np.c_[a, b], np.c_[ra, rb])
            checked += len(pts)
    assert checked >= 100


def test_a_path_along_grid_diagonals_is_located_at_the_vertices_it_passes():
    """A geodesic on a flat grid along the triangles' diagonals passes through vertices only: each
    of its points is that vertex, with no edge; points on edges between them get that edge."""
    V, F = grid(9, 2.0)
    n = 9
    diag = np.array([i * n + i for i in range(n)])
    mid = 0.5 * (V[diag[:-1]] + V[diag[1:]])  # on the diagonals (the edges (k, k + n + 1))
    pts = np.concatenate([V[diag], mid])
    a, b = locate_path(pts, V, F)
    np.testing.assert_array_equal(a[:n], diag)
    assert (b[:n] == -1).all()
    np.testing.assert_array_equal(np.c_[a[n:], b[n:]], np.c_[diag[:-1], diag[1:]])
    ra, rb = nearest_element(pts, V, F)
    np.testing.assert_array_equal(np.c_[a, b], np.c_[ra, rb])


def test_random_points_on_edges_of_a_jittered_sheet_are_located_as_by_brute_force():
    """Points anywhere on the edges of an irregular sheet (ends included, near the grid cells'
    borders or not) get the brute force's element."""
    V, F = grid(15, 1.0, jitter=0.4, seed=2)
    V[:, 2] = 0.1 * np.sin(4 * V[:, 0])
    rng = np.random.default_rng(5)
    E = np.unique(np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1), axis=0)
    e = rng.integers(len(E), size=300)
    t = rng.choice([0.0, 1.0, 0.5, rng.uniform()], size=300)
    pts = V[E[e, 0]] + t[:, None] * (V[E[e, 1]] - V[E[e, 0]])
    a, b = locate_path(pts, V, F)
    ra, rb = nearest_element(pts, V, F)
    np.testing.assert_array_equal(np.c_[a, b], np.c_[ra, rb])


def test_a_point_on_no_edge_of_the_strip_is_refused():
    """A path point off every edge (a side that left its strip) raises instead of being put on the
    nearest edge."""
    V, F = grid(9, 2.0)
    pts = np.array([V[0], [0.1, 0.13, 0.0]])  # inside a triangle, on no edge
    with pytest.raises(MeshError, match="left the faces"):
        locate_path(pts, V, F)
    with pytest.raises(MeshError, match="left the faces"):
        locate_path(np.array([V[0], V[0] + [0, 0, 0.5]]), V, F)  # above the sheet
