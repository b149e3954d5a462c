"""What :class:`~core.pipeline.SurfacePolygon` returns: the coordinates of the vertices inside a
polygon, and of the ring of vertices just outside it."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..errors import SurfaceCoordsError, UndefinedCoordinatesError
from ..weights.planar import planar_coordinates

if TYPE_CHECKING:  # the polygon a result came from; imported for the annotation only
    from ..pipeline import SurfacePolygon


@dataclass
class SurfaceCoordinates:
    """Coordinates of the mesh vertices inside or on a surface polygon.

    ``vertices`` (r,) input vertex indices; ``weights`` (r, n) coordinates (row k for vertex
    ``vertices[k]``; rows sum to 1); ``gradient`` (r, n, 2) the gradient polygons exp_p^{-1}(v_i)
    in tangent coordinates (length unit of the mesh); ``distances`` (r, n) geodesic distances to
    the corners; ``corners`` (n,); ``planar`` and ``tangent`` the kinds used. ``sides`` (lazy): n
    polylines (k_i, 3), the geodesic from corner i to corner i+1.
    """

    vertices: np.ndarray
    weights: np.ndarray
    gradient: np.ndarray
    distances: np.ndarray
    corners: np.ndarray
    planar: str
    tangent: str
    polygon: "SurfacePolygon" = field(repr=False)
    exact: bool = False
    #: the coordinates on the ring of vertices just outside (``outer_ring=True``), else None
    ring: "RingCoordinates | None" = None

    @property
    def sides(self) -> list[np.ndarray]:
        return self.polygon.sides

    def mask(self) -> np.ndarray:
        """(M,) bool over all input vertices: inside or on the polygon."""
        m = np.zeros(self.polygon.n_input_vertices, dtype=bool)
        m[self.vertices] = True
        return m

    def with_ring(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The inside rows followed by the outer ring's: (vertices (r+k,), weights (r+k, n), inside
        (r+k,) bool, False on the ring). Needs ``outer_ring=True``."""
        if self.ring is None:
            raise SurfaceCoordsError(
                "these coordinates were computed without the outer ring; pass outer_ring=True"
            )
        inside = np.r_[np.ones(len(self.vertices), bool), np.zeros(len(self.ring.vertices), bool)]
        return (
            np.r_[self.vertices, self.ring.vertices],
            np.concatenate([self.weights, self.ring.weights]),
            inside,
        )


@dataclass
class RingCoordinates:
    """Coordinates of the vertices just outside a polygon: every outside neighbour of an inside
    vertex (so every face with a vertex inside has coordinates at all its vertices, and texture
    coordinates continue across the sides inside those faces).

    They come from the same formula as inside: the planar coordinates of the origin with respect
    to the gradient polygon, which for these points lies outside it (mean value: the signed angles
    of Hormann & Floater, defined off the polygon's boundary; Wachspress and discrete harmonic:
    the same rational functions, continued). A row is returned only where it is a true set of
    barycentric coordinates: finite, summing to 1 and with sum_i b_i g_i = 0 (the centre of mass
    property, to 1e-9 of the polygon's size). The others are listed in ``undefined``: maximum
    entropy coordinates do not exist outside the gradient polygon's convex hull (no b >= 0 has
    sum b_i g_i = 0), the three-point kinds have poles, and a vertex on the region's cut rim has no
    complete one-ring to take exp^-1 from.

    ``vertices`` (k,) input indices; ``weights`` (k, n), rows sum to 1; ``gradient`` (k, n, 2);
    ``distances`` (k, n); ``undefined`` (j,) input indices of outside neighbours left out.
    """

    vertices: np.ndarray
    weights: np.ndarray
    gradient: np.ndarray
    distances: np.ndarray
    undefined: np.ndarray


def ring_weights(g: np.ndarray, planar: str, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Planar coordinates ``planar`` of the origin in gradient polygons ``g`` (k, n, 2) that need not
    hold it: (w (k, n), good (k,) bool), good where the row is a true set of barycentric
    coordinates (finite, summing to 1, and sum_i b_i g_i = 0 to ``tolerance`` of the polygon's
    size; see :class:`RingCoordinates`). NaN rows where the kind is undefined."""
    w = np.full(g.shape[:2], np.nan)
    rows = np.arange(len(g))
    while len(rows):  # the kinds work row by row: drop the rows they refuse
        try:
            w[rows] = planar_coordinates(g[rows], planar)
            break
        except UndefinedCoordinatesError as e:
            bad = rows[np.asarray(e.rows, dtype=np.int64)]
            rows = np.setdiff1d(rows, bad)
    scale = np.sqrt((g**2).sum(-1)).max(1, initial=0.0) if len(g) else np.zeros(0)
    res = np.sqrt((np.einsum("rn,rnk->rk", np.nan_to_num(w), g) ** 2).sum(1))
    good = (
        np.isfinite(w).all(1)
        & (np.abs(w.sum(1) - 1.0) <= 1e-9 * np.maximum(1.0, np.abs(w).max(1, initial=1)))
        & (res <= tolerance * np.maximum(scale, 1e-300))
    )
    return w, good
