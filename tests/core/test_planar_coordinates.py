"""Planar coordinates (the building block): the defining properties of each kind."""

import numpy as np
import pytest

import core
from core.weights.planar import PLANAR_KINDS, planar_coordinates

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
    x = np.array([t, eps])  # on / just inside side 0 of the square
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
    # non-convex: some weights are negative (behind the reflex corner), and kept so
    assert b.min() < -1e-3


def test_unknown_kind_is_refused():
    with pytest.raises(ValueError, match="choose one of"):
        planar_coordinates(SQUARE[None], "bilinear")


# --------------------------------------------------------------------------- degenerate gradient polygons
RAY = np.array([(1, 0), (2, 0), (3, 0), (0, 1), (-1, 0), (0, -1)], dtype=float)


def _ray_polygon(rng, t, k_before=2, k_after=1):
    """Vertices t_j u (j = run) on a ray of direction u, closed by random points off the ray on
    the origin's other side, the run rotated to a random position of the polygon."""
    ang = rng.uniform(0, 2 * np.pi)
    u = np.array([np.cos(ang), np.sin(ang)])
    nu = np.array([-u[1], u[0]])
    run = np.asarray(t)[:, None] * u
    # a path from the run's end back to its start around the origin (counter-clockwise)
    a = np.sort(rng.uniform(0.3, 2 * np.pi - 0.3, k_before + k_after))
    rad = rng.uniform(0.5, 3.0, len(a))
    rest = rad[:, None] * (np.cos(a)[:, None] * u + np.sin(a)[:, None] * nu)
    poly = np.r_[run, rest]
    shift = int(rng.integers(len(poly)))
    return np.roll(poly, shift, axis=0), (np.arange(len(t)) + shift) % len(poly)


def test_wachspress_limit_on_three_vertices_on_a_ray_from_the_origin():
    """The middle vertex of a straight run weighs nothing (Wachspress ignores straight-angle
    vertices) and the two ends carry linear precision: b = (t_1, 0, -t_-1) / (t_1 - t_-1)."""
    np.testing.assert_allclose(core.wachspress(RAY[None])[0], [1.5, 0, -0.5, 0, 0, 0], atol=1e-12)
    rng = np.random.default_rng(1)
    for _ in range(50):
        t = np.sort(rng.uniform(0.2, 3.0, 3)) * rng.choice([1, -1])
        poly, idx = _ray_polygon(rng, t)
        b = core.wachspress(poly[None])[0]
        ref = np.zeros(len(poly))
        ref[idx] = np.array([t[2], 0.0, -t[0]]) / (t[2] - t[0])
        np.testing.assert_allclose(b, ref, atol=1e-9)


def test_discrete_harmonic_limit_on_three_vertices_on_a_ray_from_the_origin():
    """The cotangent form w_i = cot(angle at g_{i-1}) + cot(angle at g_{i+1}) blows up like 1/eps on
    the run's three vertices as the origin nears their line; its limit is
    b = (-t_0, t_-1 - t_1, t_0) / (t_-1 - t_1), whatever the rest of the polygon."""
    np.testing.assert_allclose(core.discrete_harmonic(RAY[None])[0], [1, 1, -1, 0, 0, 0], atol=1e-12)
    rng = np.random.default_rng(2)
    for _ in range(50):
        t = np.sort(rng.uniform(0.2, 3.0, 3)) * rng.choice([1, -1])
        t = rng.permutation(t)  # also folded runs (0 or 360 degrees)
        poly, idx = _ray_polygon(rng, t)
        b = core.discrete_harmonic(poly[None])[0]
        ref = np.zeros(len(poly))
        ref[idx] = np.array([-t[1], t[0] - t[2], t[1]]) / (t[0] - t[2])
        np.testing.assert_allclose(b, ref, atol=1e-9 * max(1.0, np.abs(ref).max()))


@pytest.mark.parametrize("kind", ["wachspress", "discrete_harmonic"])
@pytest.mark.parametrize("run", [3, 4, 5])
def test_collinear_limit_is_continuous(kind, run):
    """The value on the line is the limit from both sides and any direction of approach."""
    rng = np.random.default_rng(run)
    for _ in range(20):
        t = np.sort(rng.uniform(0.2, 3.0, run))
        poly, _ = _ray_polygon(rng, t, 2, 2)
        b = planar_coordinates(poly[None], kind)[0]
        assert np.isfinite(b).all()
        np.testing.assert_allclose(b.sum(), 1, atol=1e-12)
        np.testing.assert_allclose(b @ poly, 0, atol=1e-9 * np.abs(b).max())
        for d in rng.normal(size=(4, 2)):
            x = 1e-7 * d / np.linalg.norm(d)
            near = planar_coordinates((poly - x)[None], kind)[0]
            np.testing.assert_allclose(near, b, atol=1e-4 * max(1.0, np.abs(b).max()))


@pytest.mark.parametrize("kind", PLANAR_KINDS)
def test_many_vertices_do_not_underflow(kind):
    """prod_{j != i-1, i} A_j of a 400-gon is below 1e-300: the centre of a regular polygon still
    gets 1/n from each vertex (symmetry), and points near it sum to 1 with linear precision."""
    n = 400
    a = 2 * np.pi * np.arange(n) / n
    poly = np.stack([np.cos(a), np.sin(a)], 1)
    b = planar_coordinates(poly[None], kind)[0]
    np.testing.assert_allclose(b, 1.0 / n, rtol=1e-6)
    x = np.array([[0.1, -0.2], [0.3, 0.05]])
    b = planar_coordinates(poly[None] - x[:, None], kind)
    np.testing.assert_allclose(b.sum(1), 1, atol=1e-12)
    np.testing.assert_allclose(b @ poly, x, atol=1e-8)


@pytest.mark.parametrize("kind", ["wachspress", "discrete_harmonic"])
def test_undefined_rows_raise_instead_of_returning_zeros(kind):
    """Two separate runs on two lines through the origin: the limit depends on the direction of
    approach, so there is none. The row is refused, and the error says which row."""
    two_runs = np.array([(1, 0), (2, 0), (3, 0), (0, 1), (0, 2), (0, 3)], dtype=float)
    good = HEXAGON * 2.0
    with pytest.raises(core.PolygonError, match="undefined") as e:
        planar_coordinates(np.stack([good, good, two_runs]), kind)
    assert list(e.value.rows) == [2]
