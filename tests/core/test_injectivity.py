"""Injectivity on a tapered tube (a truncated cone: intrinsically flat, with a closed-form development).

A polygon whose geodesic sides wind once around the tube bounds no disc: no point has a unique
gradient polygon "inside" it, and the construction must refuse it, at every resolution of the same
body (issue 7, item 9: nearly identical inputs get the same verdict). A polygon spanning less than
half a turn is an ordinary flat polygon in the development and must be accepted, with the planar
mean value coordinates of the developed corners.
"""
from __future__ import annotations

import numpy as np
import pytest

import core

L, R0, K = 1.5, 0.12, 0.35          # z in [0, L], radius R0 + K z


def tapered_tube(nu: int, nv: int):
    u = np.arange(nu) / nu
    z = np.linspace(0.0, L, nv)
    U, Z = np.meshgrid(u, z)
    r = R0 + K * Z
    V = np.c_[(r * np.cos(2 * np.pi * U)).ravel(), (r * np.sin(2 * np.pi * U)).ravel(), Z.ravel()]
    idx = np.arange(nu * nv).reshape(nv, nu)
    nx = np.roll(idx, -1, 1)
    a, b, c, d = idx[:-1].ravel(), nx[:-1].ravel(), nx[1:].ravel(), idx[1:].ravel()
    return V, np.r_[np.c_[a, b, c], np.c_[a, c, d]], idx


def corner_ids(idx, nu, nv, turns_z):
    return [int(idx[round(z / L * (nv - 1)), round(t * nu) % nu]) for t, z in turns_z]


def develop(V):
    """Closed-form development of the cone: apex at z = -R0/K, slant distance s, angle theta sin(a)."""
    sin_a = K / np.sqrt(1 + K * K)
    r = np.hypot(V[:, 0], V[:, 1])
    s = r / sin_a
    phi = np.arctan2(V[:, 1], V[:, 0]) * sin_a
    return np.c_[s * np.cos(phi), s * np.sin(phi)]


def mean_value_closed_form(p, P):
    """tan(alpha/2) mean value coordinates of points p (m, 2) in the planar polygon P (n, 2)."""
    d = P[None] - p[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        return _mean_value(d)


def _mean_value(d):
    r = np.linalg.norm(d, axis=-1)
    dn = np.roll(d, -1, axis=1)
    ang = np.arctan2(d[..., 0] * dn[..., 1] - d[..., 1] * dn[..., 0], (d * dn).sum(-1))
    t = np.tan(ang / 2)
    w = (np.roll(t, 1, axis=1) + t) / r
    return w / w.sum(1, keepdims=True)


# sides 0 -> .3 -> .5 -> .58 -> 0 turn: each shortest side goes the same way round (every angular gap
# is under half a turn), so together they wind once around the tube
WINDING = [(0.0, 0.25), (0.3, 0.5), (0.5, 1.3), (0.58, 0.5)]


@pytest.mark.parametrize("nu, nv", [(64, 60), (96, 90), (128, 120)])
def test_sides_winding_around_a_tube_are_refused_at_every_resolution(nu, nv):
    V, F, idx = tapered_tube(nu, nv)
    with pytest.raises(core.PolygonError, match="too large to be injective"):
        core.surface_coordinates(V, F, corner_ids(idx, nu, nv, WINDING), workers=1)


@pytest.mark.parametrize("nu, nv", [(64, 60), (128, 120)])
def test_polygon_under_half_a_turn_is_accepted_with_its_developed_coordinates(nu, nv):
    V, F, idx = tapered_tube(nu, nv)
    corners = corner_ids(idx, nu, nv, [(0.0, 0.5), (0.2, 0.6), (0.25, 1.1), (0.05, 1.2)])
    res = core.surface_coordinates(V, F, corners, workers=1)
    D = develop(V)
    want = mean_value_closed_form(D[res.vertices], D[corners])
    # the faces are chords of the cone: the mesh's own development differs by ~ (h / r)^2
    h = 2 * np.pi * R0 / nu
    assert len(res.vertices) > 100
    # the closed form is 0/0 at the corners and on the sides (tan(pi/2)): Lagrange there instead
    at_corner = np.isin(res.vertices, corners)
    np.testing.assert_allclose(res.weights[at_corner], np.eye(4)[[corners.index(v) for v in res.vertices[at_corner]]],
                               atol=1e-12)
    ok = np.isfinite(want).all(1)
    assert ok.mean() > 0.9
    assert np.abs(res.weights[ok] - want[ok]).max() < 30 * (h / R0) ** 2 + 1e-3
