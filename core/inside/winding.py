"""Which points lie inside a surface polygon, and its geodesic sides.

A vertex p is inside (or on) the polygon whose sides are the geodesics between consecutive
corners when its gradient polygon g_i = exp_p^{-1}(v_i) winds once around the origin (or passes
through it: p on a corner or a side), and p is connected to the polygon's corners through such
vertices (this discards points behind a thin feature whose gradient polygon also winds).
"""

from __future__ import annotations

import numpy as np

# |pi - |angle at the origin||: below this the origin is on that side of the gradient polygon
ON_SIDE_EPS = 1e-6


def winding_number(g: np.ndarray) -> np.ndarray:
    """(q, n, 2) polygons -> (q,) winding numbers of the polygons around the origin (float; the
    rounding of a polygon through the origin is arbitrary, see :func:`on_boundary`)."""
    g1 = np.roll(g, -1, axis=1)
    cr = g[..., 0] * g1[..., 1] - g[..., 1] * g1[..., 0]
    dt = (g * g1).sum(-1)
    return np.arctan2(cr, dt).sum(1) / (2 * np.pi)


def on_boundary(g: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """(q,) True where the origin is on a vertex (zero distance) or a side of the polygon."""
    g1 = np.roll(g, -1, axis=1)
    cr = g[..., 0] * g1[..., 1] - g[..., 1] * g1[..., 0]
    dt = (g * g1).sum(-1)
    ang = np.abs(np.arctan2(cr, dt))
    return (dist <= 0).any(1) | (np.pi - ang < ON_SIDE_EPS).any(1)
