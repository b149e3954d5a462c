"""Errors raised by :mod:`core`. Every message says what is wrong, where, and what to change."""

from __future__ import annotations

import numpy as np


class SurfaceCoordsError(ValueError):
    """Base class of every error this package raises on bad input."""


class MeshError(SurfaceCoordsError):
    """The mesh (in the region the polygon needs) cannot be used as it is."""


class PolygonError(SurfaceCoordsError):
    """The corner list does not describe a usable (injective) surface polygon."""


class CoincidentCornersError(PolygonError):
    """Two corners fall on one point of the surface (given so, or closer together than a point can be
    inserted apart from a vertex or another corner: a polygon too small for the mesh there)."""


class BeyondSurfaceError(PolygonError):
    """A requested size (a side, a radius, a shot length) is longer than any two points of the
    surface can be apart: no placement of it exists there. ``limit``: that bound (mesh units)."""

    def __init__(self, message: str, limit: float = float("inf")):
        super().__init__(message)
        self.limit = limit


class UndefinedCoordinatesError(PolygonError):
    """Planar coordinates of a kind are undefined for some polygons (their weights sum to zero).

    ``rows`` (k,): the indices of those polygons in the (r, n, 2) input."""

    def __init__(self, message: str, rows=()):
        super().__init__(message)
        self.rows = rows


class WorkerError(SurfaceCoordsError):
    """The worker processes that propagate the geodesics failed (a worker died twice: killed, out
    of memory, or a crash in the geodesic library). Nothing was computed; use fewer or no workers."""


def format_vertices(
    idx: np.ndarray, vertices: np.ndarray | None = None, limit: int = 5, n_input: int | None = None
) -> str:
    """Vertex numbers for a message; those >= ``n_input`` are points inserted into a copy of the
    mesh (a centre or corner on a face), which the user's mesh does not have: said as such."""
    idx = np.asarray(idx).ravel()
    extra = idx >= n_input if n_input is not None else np.zeros(len(idx), dtype=bool)
    own = idx[~extra]
    s = ", ".join(str(int(i)) for i in own[:limit])
    if len(own) > limit:
        s += f", … ({len(own)} in all)"
    if extra.any():
        k = int(extra.sum())
        s += (
            (" and " if s else "")
            + (f"{k} points" if k > 1 else "a point")
            + " inserted on its faces (a centre or corner placed on a face, not a vertex of the mesh)"
        )
    if vertices is not None and len(idx):
        x = vertices[int(idx[0])]
        s += f" (first at {x[0]:.4g}, {x[1]:.4g}, {x[2]:.4g})"
    return s
