"""Planar coordinates against their closed forms from the literature (``references``), at 1e-12.

Each kind is computed by ``core.weights.planar`` in a form chosen for robustness (scaled polygons, product
forms, a damped Newton solve); the references are the textbook formulas, evaluated directly. 1e-12
is what double precision leaves after normalising O(10) terms of size O(1) whose ratio is
well-conditioned (the points are kept at least 2% of the polygon's size from its sides).
"""

import numpy as np
import pytest
from references import (
    discrete_harmonic_cotangents,
    inside_polygon,
    maxent_edge_prior,
    mean_value_tan_half,
    triangle_area_ratios,
    wachspress_area_ratios,
)

import core

TOL = 1e-12


def _convex(n, seed):
    """A random convex polygon: the hull of an ellipse sample, counter-clockwise."""
    rng = np.random.default_rng(seed)
    a = np.sort(rng.uniform(0, 2 * np.pi, n))
    while np.max(np.diff(np.r_[a, a[0] + 2 * np.pi])) > 0.9 * np.pi:
        a = np.sort(rng.uniform(0, 2 * np.pi, n))
    return np.stack([1.5 * np.cos(a), 0.8 * np.sin(a)], 1) @ np.array(
        [[np.cos(0.4), np.sin(0.4)], [-np.sin(0.4), np.cos(0.4)]]
    )


L_SHAPE = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)
U_SHAPE = np.array([[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]], dtype=float)
STAR = np.array(
    [
        [np.cos(t) * (1.0 if k % 2 == 0 else 0.45), np.sin(t) * (1.0 if k % 2 == 0 else 0.45)]
        for k, t in enumerate(np.arange(10) * np.pi / 5)
    ]
)


def _points_in(P, k, seed, margin=0.02):
    """k random points inside P, at least ``margin`` x its size from every side."""
    rng = np.random.default_rng(seed)
    lo, hi = P.min(0), P.max(0)
    x = lo + (hi - lo) * rng.uniform(0, 1, (40 * k, 2))
    x = x[inside_polygon(P, x)]
    d = np.full(len(x), np.inf)
    for i in range(len(P)):
        a, b = P[i], P[(i + 1) % len(P)]
        t = np.clip(((x - a) @ (b - a)) / ((b - a) @ (b - a)), 0, 1)
        d = np.minimum(d, np.linalg.norm(a + t[:, None] * (b - a) - x, axis=1))
    x = x[d > margin * np.ptp(P, axis=0).max()]
    assert len(x) >= k
    return x[:k]


def _gradient_polygons(P, x):
    return P[None] - x[:, None]


def _computed(kind, g):
    """The kind's function and the dispatcher the surface code calls, which must agree."""
    direct = getattr(core, kind)(g)
    np.testing.assert_array_equal(core.planar_coordinates(g, kind), direct)
    return direct


@pytest.mark.parametrize("poly", ["convex7", "convex4", "L", "U", "star"])
def test_mean_value_equals_tan_half_angle_formula(poly):
    P = {"convex7": _convex(7, 1), "convex4": _convex(4, 2), "L": L_SHAPE, "U": U_SHAPE, "star": STAR}[poly]
    g = _gradient_polygons(P, _points_in(P, 400, 3))
    np.testing.assert_allclose(_computed("mean_value", g), mean_value_tan_half(g), rtol=0, atol=TOL)


def test_mean_value_is_not_positive_everywhere_on_non_convex_polygons():
    """Hormann–Floater: mean value weights stay well defined but some turn negative inside a
    non-convex polygon (here in one arm of a U, for corners of the other); the code must not clamp
    them."""
    g = _gradient_polygons(U_SHAPE, _points_in(U_SHAPE, 400, 4))
    b = core.mean_value(g)
    assert (b < -0.05).any()
    np.testing.assert_allclose(b, mean_value_tan_half(g), rtol=0, atol=TOL)


@pytest.mark.parametrize("n,seed", [(3, 5), (4, 6), (5, 7), (8, 8)])
def test_wachspress_equals_area_ratios(n, seed):
    P = _convex(n, seed)
    g = _gradient_polygons(P, _points_in(P, 400, seed))
    np.testing.assert_allclose(_computed("wachspress", g), wachspress_area_ratios(g), rtol=0, atol=TOL)


def test_wachspress_is_bilinear_on_a_rectangle():
    """On a rectangle Wachspress coordinates are the bilinear ones (the classical special case)."""
    P = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    x = _points_in(P, 300, 9)
    s, t = x[:, 0] / 2, x[:, 1]
    bil = np.stack([(1 - s) * (1 - t), s * (1 - t), s * t, (1 - s) * t], 1)
    np.testing.assert_allclose(core.wachspress(_gradient_polygons(P, x)), bil, rtol=0, atol=TOL)


@pytest.mark.parametrize("n,seed", [(4, 10), (5, 11), (7, 12)])
def test_discrete_harmonic_equals_cotangent_formula(n, seed):
    P = _convex(n, seed)
    g = _gradient_polygons(P, _points_in(P, 400, seed))
    ref = discrete_harmonic_cotangents(g)
    # discrete harmonic weights can exceed 1 (and go negative) inside: compare relative to the row
    scale = np.maximum(1.0, np.abs(ref).max(1, keepdims=True))
    assert (np.abs(_computed("discrete_harmonic", g) - ref) <= TOL * scale).all()


@pytest.mark.parametrize("poly", ["convex5", "convex8", "hexagon"])
def test_maximum_entropy_satisfies_its_optimality_conditions(poly):
    """Hormann–Sukumar 2008: b maximises -sum b_i log(b_i / m_i) subject to sum b_i = 1 and
    sum b_i g_i = 0. Its KKT conditions characterise it uniquely: b_i >= 0, the two constraints,
    and log(b_i / m_i) affine in g_i (b_i = m_i exp(-l . g_i) / Z). The prior m is the reference's."""
    P = {
        "convex5": _convex(5, 13),
        "convex8": _convex(8, 14),
        "hexagon": np.stack([np.cos(np.arange(6) * np.pi / 3), np.sin(np.arange(6) * np.pi / 3)], 1),
    }[poly]
    g = _gradient_polygons(P, _points_in(P, 200, 15, margin=0.05))
    b = _computed("maximum_entropy", g)
    assert (b > 0).all()
    np.testing.assert_allclose(b.sum(1), 1.0, rtol=0, atol=TOL)
    scale = np.linalg.norm(g, axis=-1).max(1)
    assert (np.linalg.norm(np.einsum("rn,rnk->rk", b, g), axis=1) <= TOL * scale).all()
    m = maxent_edge_prior(g)
    y = np.log(b / m)  # must be c - l . g_i
    X = np.concatenate([np.ones(g.shape[:2] + (1,)), g / scale[:, None, None]], -1)
    fit = np.stack([np.linalg.lstsq(X[r], y[r], rcond=None)[0] for r in range(len(y))])
    res = y - np.einsum("rnk,rk->rn", X, fit)
    # an absolute error e in b_i is e / b_i in its log; the smallest b are ~1e-3 (measured 3e-14)
    assert np.abs(res).max() < 1e-12, np.abs(res).max()


@pytest.mark.parametrize("kind", core.PLANAR_KINDS)
def test_every_kind_on_a_triangle_is_the_area_ratios(kind):
    """Uniqueness on triangles: one system of barycentric coordinates exists; it is the ratio of
    sub-triangle areas (Möbius), whatever the construction."""
    T = np.array([[0.0, 0.0], [3.0, 0.2], [1.0, 2.0]])
    g = _gradient_polygons(T, _points_in(T, 400, 16))
    np.testing.assert_allclose(core.planar_coordinates(g, kind), triangle_area_ratios(g), rtol=0, atol=TOL)


@pytest.mark.parametrize("kind", core.PLANAR_KINDS)
def test_linear_precision_against_the_points_themselves(kind):
    """sum_i b_i v_i = x and sum_i b_i = 1 (the defining properties), with x the sampled point
    (not a result of the code)."""
    P = _convex(6, 17)
    x = _points_in(P, 300, 18)
    b = core.planar_coordinates(_gradient_polygons(P, x), kind)
    np.testing.assert_allclose(b.sum(1), 1.0, rtol=0, atol=TOL)
    # discrete harmonic weights can be large: the error scales with them
    scale = np.maximum(1.0, np.abs(b).sum(1))[:, None]
    assert (np.abs(b @ P - x) <= 10 * TOL * scale).all()


@pytest.mark.parametrize("kind", core.PLANAR_KINDS)
def test_smooth_along_a_fine_line(kind):
    """Polygon smoothness (the paper's assumption for surface smoothness): along a line of 2001
    points through a convex polygon, second differences of every coordinate are O(h^2). A kink
    (a branch switching near a side, a sign flip) would give O(h) second differences, a jump O(1)."""
    P = _convex(6, 19)
    t = np.linspace(0, 1, 2001)
    a, b = np.array([-0.9, -0.25]), np.array([0.95, 0.3])
    x = a + t[:, None] * (b - a)
    keep = inside_polygon(P, x)
    x = x[keep]
    h = np.linalg.norm(b - a) / 2000
    w = core.planar_coordinates(_gradient_polygons(P, x), kind)
    d2 = np.abs(w[2:] - 2 * w[1:-1] + w[:-2])
    # |b''| this far from the sides, polygon size ~2: measured 0.7 (Wachspress) to 2.4 (discrete
    # harmonic) h^2; a kink of slope jump s would give s * h = 1000 s h^2
    assert d2.max() < 10 * h**2, d2.max() / h**2
