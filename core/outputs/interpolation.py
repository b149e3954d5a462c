"""Applications of surface coordinates (Rustamov 2010, section 8): interpolating values given at
the corners, and decal texture coordinates."""

from __future__ import annotations

import numpy as np

from ..inputs import as_angle, as_count, as_length


def interpolate(weights: np.ndarray, values) -> np.ndarray:
    """f(p) = sum_i b_i(p) f_i. weights (r, n); values (n,) or (n, k) (scalars, vectors, colours)
    -> (r,) or (r, k)."""
    w = np.asarray(weights, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    if v.shape[0] != w.shape[-1]:
        raise ValueError(f"need one value per corner: {w.shape[-1]} corners, got {v.shape[0]} values")
    return w @ v if v.ndim > 1 else w @ v


def decal_uv(
    weights: np.ndarray,
    target: np.ndarray | None = None,
    rotation: float = 0.0,
    flip: bool = False,
    scale: float = 1.0,
) -> np.ndarray:
    """Decal texture coordinates (section 8): uv(p) = sum_i b_i(p) t_i for a planar target
    polygon t (n, 2) (default :func:`regular_polygon`). ``rotation`` (radians, counter-clockwise),
    ``flip`` (mirror u) and ``scale`` act about the centre (0.5, 0.5). weights (r, n) -> (r, 2).

    Rows of the outer ring (``surface_coordinates(..., outer_ring=True).with_ring()``) map outside the
    target: interpolated in a face that straddles a side, the UV crosses the target's boundary where
    the geodesic side does, so a renderer can clip there per pixel."""
    rotation = as_angle(rotation, "rotation")
    scale = as_length(scale, "scale")
    w = np.asarray(weights, dtype=np.float64)
    n = w.shape[-1]
    t = regular_polygon(n) if target is None else np.asarray(target, dtype=np.float64)
    if t.shape != (n, 2):
        raise ValueError(f"target polygon must have shape ({n}, 2), got {t.shape}")
    uv = w @ t - 0.5
    if flip:
        uv[:, 0] = -uv[:, 0]
    c, s = np.cos(rotation), np.sin(rotation)
    uv = uv @ np.array([[c, s], [-s, c]])
    return uv / float(scale) + 0.5


def regular_polygon(n: int) -> np.ndarray:
    """(n, 2) decal target: the unit square (0,0),(1,0),(1,1),(0,1) for n == 4, else a regular
    n-gon inscribed in the unit square (centre (0.5, 0.5), radius 0.5), counter-clockwise, its
    first side horizontal at the bottom."""
    n = as_count(n, "n (the number of corners)", 3)
    if n == 4:
        return np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    a = -np.pi / 2 - np.pi / n + 2 * np.pi * np.arange(n) / n
    return 0.5 + 0.5 * np.stack([np.cos(a), np.sin(a)], 1)
