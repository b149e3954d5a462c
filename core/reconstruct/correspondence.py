"""Applications of surface coordinates (Rustamov 2010, section 8): interpolation, decal UVs and
correspondence refinement between two surfaces."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..errors import PolygonError
from ..inputs import Progress, as_angle, as_count, as_length
from ..pipeline import SurfacePolygon


def interpolate(weights: np.ndarray, values) -> np.ndarray:
    """f(p) = sum_i b_i(p) f_i. weights (r, n); values (n,) or (n, k) (scalars, vectors, colours)
    -> (r,) or (r, k)."""
    w = np.asarray(weights, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    if v.shape[0] != w.shape[-1]:
        raise ValueError(f"need one value per corner: {w.shape[-1]} corners, got {v.shape[0]} values")
    return w @ v if v.ndim > 1 else w @ v


def regular_polygon(n: int) -> np.ndarray:
    """(n, 2) decal target: the unit square (0,0),(1,0),(1,1),(0,1) for n == 4, else a regular
    n-gon inscribed in the unit square (centre (0.5, 0.5), radius 0.5), counter-clockwise, its
    first side horizontal at the bottom."""
    n = as_count(n, "n (the number of corners)", 3)
    if n == 4:
        return np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    a = -np.pi / 2 - np.pi / n + 2 * np.pi * np.arange(n) / n
    return 0.5 + 0.5 * np.stack([np.cos(a), np.sin(a)], 1)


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


@dataclass
class Correspondence:
    """For every source vertex inside the source polygon: ``source_vertices`` (r,), the target
    vertex with the smallest U (``target_vertices`` (r,), the paper's answer), and the refined
    surface point (``target_points`` (r, 3), ``target_faces`` (r,) triangle index into the
    triangulated target, ``target_barycentric`` (r, 3)); ``target_inside`` (r,) False where that
    point lies outside the target polygon (the surfaces are not isometric there: the point is then
    the centre of mass found in the margin around the polygon, or the best point searched when it
    lies farther); ``target_minimum`` (r,) True where the point is verified a local minimiser of
    U (False only where its one-ring reaches past the vertices searched, in the margin's outer
    rings: the minimiser may lie beyond); ``weights`` (r, n) the source coordinates used."""

    source_vertices: np.ndarray
    target_vertices: np.ndarray
    target_points: np.ndarray
    target_faces: np.ndarray
    target_barycentric: np.ndarray
    weights: np.ndarray
    target_inside: np.ndarray
    target_minimum: np.ndarray


def correspond(
    src_vertices,
    src_faces,
    src_corners: Sequence[int],
    dst_vertices,
    dst_faces,
    dst_corners: Sequence[int],
    planar: str = "mean_value",
    tangent: str = "project",
    progress: Progress = None,
    exact: bool = False,
    workers: int | None = None,
) -> Correspondence:
    """Correspondence refinement (section 8): each source point p maps to the Riemannian centre of
    mass of the target corners u_i with masses b_i(p), the minimiser of U(x) = sum b_i d^2(x, u_i):
    searched from the target vertex with the smallest U, refined to the zero of grad U bracketed
    in a triangle of the target polygon or of a margin of :attr:`~core.SurfacePolygon.MARGIN_RINGS`
    vertex rings around it (points mapped there are reported with ``target_inside`` False), and
    verified a local minimiser of U (:mod:`core.center_of_mass`).
    ``exact`` and ``workers`` are those of :class:`~core.SurfacePolygon`, on both surfaces."""
    if len(src_corners) != len(dst_corners):
        raise PolygonError(
            f"source and target polygons need the same number of corners "
            f"({len(src_corners)} vs {len(dst_corners)})"
        )
    step = (lambda a, b: lambda f: progress(a + (b - a) * f)) if progress else (lambda a, b: None)
    src = SurfacePolygon(
        src_vertices,
        src_faces,
        src_corners,
        tangent=tangent,
        progress=step(0.0, 0.45),
        exact=exact,
        workers=workers,
    )
    dst = SurfacePolygon(
        dst_vertices,
        dst_faces,
        dst_corners,
        tangent=tangent,
        progress=step(0.45, 0.9),
        exact=exact,
        workers=workers,
    )
    sc = src.coordinates(planar)
    pts = dst.center_of_mass(sc.weights)
    if progress:
        progress(1.0)
    return Correspondence(
        source_vertices=sc.vertices,
        target_vertices=pts.vertex,
        target_points=pts.xyz,
        target_faces=pts.face,
        target_barycentric=pts.barycentric,
        weights=sc.weights,
        target_inside=pts.inside,
        target_minimum=pts.minimum,
    )
