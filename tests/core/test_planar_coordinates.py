"""Planar coordinates (the building block): the defining properties of each kind."""
import numpy as np
import pytest

import core
from core.planar import PLANAR_KINDS, planar_coordinates

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
HEXAGON = np.stack([np.cos(np.arange(6) * np.pi / 3), np.sin(np.arange(6) * np.pi / 3)], 1)
L_SHAPE = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)


def _inside(poly, x):
    """Even-odd point in polygon."""
    res = np.zeros(len(x), dtype=bool)
    n = len(poly)
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        cond = (a[1] > x[:, 1]) != (b[1] > x[:, 1])
        xi = a[0] + (x[:, 1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1] + 1e-300)
        res ^= cond & (x[:, 0] < xi)
    return res


def _sample(poly, k=300, seed=0):
    rng = np.random.default_rng(seed)
    lo, hi = poly.min(0), poly.max(0)
    x = lo + (hi - lo) * rng.uniform(0.01, 0.99, (k * 4, 2))
    return x[_inside(poly, x)][:k]


@pytest.mark.parametrize("kind", PLANAR_KINDS)
@pytest.mark.parametrize("poly", [SQUARE, HEXAGON], ids=["square", "hexagon"])
def test_partition_of_unity_and_linear_precision(kind, poly):
    x = _sample(poly)
    b = planar_coordinates(poly[None] - x[:, None], kind)
    assert np.isfinite(b).all()
    np.testing.assert_allclose(b.sum(1), 1.0, atol=1e-12)
    np.testing.assert_allclose(b @ poly, x, atol=1e-10)


@pytest.mark.parametrize("kind", PLANAR_KINDS)
def test_lagrange_property(kind):
    for j in range(len(HEXAGON)):
        b = planar_coordinates((HEXAGON - HEXAGON[j])[None], kind)[0]
        np.testing.assert_array_equal(b, np.eye(len(HEXAGON))[j])


@pytest.mark.parametrize("kind", PLANAR_KINDS)
@pytest.mark.parametrize("eps", [0.0, 1e-300, 1e-200, 1e-100, 1e-15, 1e-9])
def test_edge_linearity_and_finite_near_sides(kind, eps):
    t = 0.3
    x = np.array([t, eps])                        # on / just inside side 0 of the square
    b = planar_coordinates((SQUARE - x)[None], kind)[0]
    assert np.isfinite(b).all()
    np.testing.assert_allclose(b, [1 - t, t, 0, 0], atol=1e-8 + 10 * eps)


def test_uniqueness_on_triangles():
    tri = np.array([[0.0, 0.0], [3.0, 0.2], [1.0, 2.0]])
    x = _sample(tri)
    ref = planar_coordinates(tri[None] - x[:, None], "wachspress")
    for kind in PLANAR_KINDS:
        np.testing.assert_allclose(planar_coordinates(tri[None] - x[:, None], kind), ref, atol=1e-10)


@pytest.mark.parametrize("kind", PLANAR_KINDS)
def test_similarity_invariance(kind):
    x = _sample(HEXAGON, 50)
    g = HEXAGON[None] - x[:, None]
    rot = np.array([[np.cos(0.7), -np.sin(0.7)], [np.sin(0.7), np.cos(0.7)]])
    b1 = planar_coordinates(g, kind)
    b2 = planar_coordinates(1e-7 * g @ rot.T, kind)
    np.testing.assert_allclose(b1, b2, atol=1e-10)


def test_mean_value_non_convex_polygon():
    x = _sample(L_SHAPE)
    b = core.mean_value(L_SHAPE[None] - x[:, None])
    np.testing.assert_allclose(b.sum(1), 1.0, atol=1e-12)
    np.testing.assert_allclose(b @ L_SHAPE, x, atol=1e-10)
    assert (b.sum(1) > 0).all()


def test_unknown_kind_is_refused():
    with pytest.raises(ValueError, match="choose one of"):
        planar_coordinates(SQUARE[None], "bilinear")
