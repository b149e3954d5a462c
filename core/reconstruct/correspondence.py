"""Correspondence refinement between two surfaces (Rustamov 2010, section 8): the coordinates of
a source vertex in the source polygon, reconstructed on the target polygon by its centre of mass."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..errors import PolygonError
from ..inputs import Progress
from ..pipeline import SurfacePolygon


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
    src, dst = (
        SurfacePolygon(V, F, c, tangent=tangent, progress=step(*part), exact=exact, workers=workers)
        for V, F, c, part in (
            (src_vertices, src_faces, src_corners, (0.0, 0.45)),
            (dst_vertices, dst_faces, dst_corners, (0.45, 0.9)),
        )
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
