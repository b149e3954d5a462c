"""Errors raised by :mod:`core`. Every message says what is wrong, where, and what to change."""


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
