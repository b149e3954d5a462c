"""The paper's second scenario: the coordinates of one point with respect to many polygons, from a
single propagation out of the point (the log map there), then O(n) per polygon."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .distances.geodesic import GeodesicSolver
from .errors import PolygonError, UndefinedCoordinatesError, format_vertices
from .exp_map.frames import TANGENT_MODES, TangentFrames
from .exp_map.log_map import log_map
from .inputs import as_array, as_choice, as_corner_list, as_index, as_length, as_vertices
from .inside.winding import on_boundary, winding_number
from .mesh.tables import faces_near
from .mesh.triangulation import triangulate
from .region.local import edge_scale, region_around
from .weights.planar import PLANAR_KINDS, planar_coordinates


@dataclass
class PointCoordinates:
    """Coordinates of one point with respect to s polygons: ``weights`` (s, n) (rows sum to 1 where
    ``inside``, NaN elsewhere), ``inside`` (s,) bool, ``gradient`` (s, n, 2)."""

    weights: np.ndarray
    inside: np.ndarray
    gradient: np.ndarray


def coordinates_at_point(
    vertices,
    faces,
    point: int,
    polygons,
    planar: str = "mean_value",
    tangent: str = "project",
    max_distance: float | None = None,
) -> PointCoordinates:
    """The paper's second scenario: coordinates of one vertex ``point`` with respect to many
    polygons ``polygons`` (s, n) (corner indices), from a single propagation out of the point.

    exp_p^{-1}(v) for every reachable v is obtained once (:func:`~core.exp_map.log_map.log_map`), so each
    polygon then costs O(n). ``max_distance`` bounds the propagation (default: 1.1 x the largest
    Euclidean distance from the point to a corner, grown until every corner is reached).
    """
    as_choice(planar, PLANAR_KINDS, "planar coordinates")
    as_choice(tangent, TANGENT_MODES, "tangent mode")
    V = as_vertices(vertices)
    F, _ = triangulate(faces, V)
    polys = _as_polygons(polygons, len(V))
    pt = as_index(point, len(V), "point")
    if not np.isin(pt, F).any():
        raise PolygonError(f"point {pt} belongs to no face; pick a vertex of the surface")
    if max_distance is not None:
        max_distance = as_length(max_distance, "max_distance")
    allc = np.unique(polys)
    src, ct, loc, d = _propagation_to(V, F, pt, allc, max_distance)
    frames = TangentFrames(ct, tangent)
    lm = log_map(ct, frames, d, src)  # (m, 2)
    lut = dict(zip(allc.tolist(), loc.tolist()))
    li = np.vectorize(lut.get)(polys)
    g = lm[li]  # (s, n, 2)
    g = np.where(np.isfinite(g), g, 0.0)
    wn = winding_number(g)
    inside = (np.abs(np.rint(wn)) == 1) | on_boundary(g, d[li])
    # only where the point is inside are the coordinates meaningful (and, for wachspress and
    # discrete harmonic, defined): NaN elsewhere
    w = np.full(polys.shape, np.nan)
    if inside.any():
        try:
            w[inside] = planar_coordinates(g[inside], planar)
        except UndefinedCoordinatesError as e:
            bad = np.flatnonzero(inside)[np.asarray(e.rows, dtype=np.int64)]
            raise UndefinedCoordinatesError(
                f"{planar} coordinates of vertex {pt} are undefined for polygons {format_vertices(bad)} "
                "(their gradient "
                "polygons are not convex there and the weights sum to zero); use mean_value",
                bad,
            ) from None
    return PointCoordinates(weights=w, inside=inside, gradient=g)


def _as_polygons(polygons, nv: int) -> np.ndarray:
    """``polygons`` checked as an (s, n) int array of corner lists on ``nv`` vertices (one list
    alone is one polygon)."""
    polys = as_array(polygons, "polygons", PolygonError)
    if polys.ndim == 1 and polys.dtype != object:
        polys = polys[None]
    if polys.ndim != 2 or len(polys) == 0:
        raise PolygonError(
            f"polygons must be an (s, n) array of corner lists (s polygons of n corners), got "
            f"shape {polys.shape}"
        )
    return np.stack([as_corner_list(row, nv) for row in polys])


def _propagation_to(V: np.ndarray, F: np.ndarray, pt: int, allc: np.ndarray, max_distance: float | None):
    """(the source in the region, its corner table, the corners ``allc`` (c,) region-local, the
    distances (m,) from ``pt``): one propagation out of the point on a region around it, doubled in
    radius until it reaches every corner (``max_distance`` fixes the first radius)."""
    eu = np.sqrt(((V[allc] - V[pt]) ** 2).sum(1)).max()
    h = edge_scale(V, F[faces_near(V, F, V[[pt]], np.array([0.0]))])
    R = max_distance or (1.1 * eu + 2 * h)
    for _ in range(12):
        region, src, ct = region_around(V, F, pt, 1.2 * R)
        loc = region.local(allc)
        d = GeodesicSolver(region.vertices, region.faces).distances(src, R)
        if (loc >= 0).all() and np.isfinite(d[loc]).all():
            return src, ct, loc, d
        R *= 2
    raise PolygonError("some corners cannot be reached from the point; pick polygons on its piece of surface")
