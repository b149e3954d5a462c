"""Quads and n-gons become triangles that keep a valid mesh valid."""

import numpy as np
import pytest

from core.mesh.triangulation import triangulate


def _frame(seed):
    """A random orthonormal frame: polygons are laid in a random plane of space."""
    q = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))[0]
    return q[:, 0], q[:, 1], q[:, 2]


def _lift(P2, seed=0):
    e1, e2, n = _frame(seed)
    return P2[:, :1] * e1 + P2[:, 1:] * e2 + 3.0, n


def _shoelace(P2):
    x, y = P2.T
    return 0.5 * (x * np.roll(y, -1) - np.roll(x, -1) * y).sum()


L_HEX = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)
COMB = np.array(
    [[0, 0], [5, 0], [5, 3], [4, 3], [4, 1], [3, 1], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]],
    dtype=float,
)
STAR = np.array([[np.cos(a) * r, np.sin(a) * r] for a, r in zip(np.arange(10) * np.pi / 5, [2, 0.7] * 5)])


@pytest.mark.parametrize(
    "poly", [L_HEX, COMB, STAR, L_HEX[::-1].copy()], ids=["L", "comb", "star", "L-clockwise"]
)
@pytest.mark.parametrize("seed", [0, 1])
def test_ngon_triangles_tile_the_polygon(poly, seed):
    """k - 2 triangles on the polygon's own vertices, each turning the polygon's way, whose areas
    add up to the polygon's (shoelace): no overlap, no fold, nothing outside."""
    V, n = _lift(poly, seed)
    k = len(poly)
    tris, origin = triangulate([list(range(k))], V)
    assert tris.shape == (k - 2, 3) and (origin == 0).all()
    a = np.cross(V[tris[:, 1]] - V[tris[:, 0]], V[tris[:, 2]] - V[tris[:, 0]]) @ n / 2
    sign = np.sign(_shoelace(poly))
    assert (sign * a > 1e-12).all()
    np.testing.assert_allclose(np.abs(a).sum(), abs(_shoelace(poly)), rtol=1e-12)


def test_concave_quad_is_split_at_its_reflex_vertex():
    P = np.array([[0, 0], [2, 0.9], [4, 0], [2, 3]], dtype=float)  # reflex at vertex 1
    V, n = _lift(P)
    tris, _ = triangulate(np.array([[0, 1, 2, 3]]), V)
    assert sorted(map(tuple, tris.tolist())) == [(1, 2, 3), (1, 3, 0)]
    a = np.cross(V[tris[:, 1]] - V[tris[:, 0]], V[tris[:, 2]] - V[tris[:, 0]]) @ n
    assert (a > 0).all()


def test_convex_quad_keeps_the_first_diagonal():
    """As Blender's triangulation: 0-2 for a convex quad (so core and the operator agree)."""
    P = np.array([[0, 0], [3, 0], [3.5, 2], [0, 1]], dtype=float)
    V, _ = _lift(P)
    tris, _ = triangulate(np.array([[0, 1, 2, 3]]), V)
    assert tris.tolist() == [[0, 1, 2], [0, 2, 3]]


def test_quad_with_three_collinear_vertices_avoids_the_zero_area_triangle():
    P = np.array([[0, 0], [1, 0], [2, 0], [1, 1]], dtype=float)  # 0, 1, 2 on a line
    V, _ = _lift(P)
    tris, _ = triangulate([[0, 1, 2, 3]], V)
    assert sorted(map(tuple, tris.tolist())) == [(1, 2, 3), (1, 3, 0)]


def test_mixed_sizes_keep_face_order_and_origin():
    V, _ = _lift(np.r_[L_HEX, [[3, 3], [4, 3], [4, 4]]])
    faces = [[6, 7, 8], list(range(6)), [0, 1, 2, 3]]
    tris, origin = triangulate(faces, V)
    assert origin.tolist() == [0, 1, 1, 1, 1, 2, 2]
    assert tris[0].tolist() == [6, 7, 8]


def test_without_vertices_faces_are_fanned():
    tris, origin = triangulate(np.array([[0, 1, 2, 3, 4]]))
    assert tris.tolist() == [[0, 1, 2], [0, 2, 3], [0, 3, 4]] and origin.tolist() == [0, 0, 0]
