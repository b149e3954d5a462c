"""Exact geodesic distances (Kirsanov's MMP implementation, through pygeodesic), made safe.

pygeodesic segfaults on non-manifold edges and duplicate faces, prints and returns None when a
vertex is unused, and has undefined behaviour on degenerate triangles: :class:`GeodesicSolver`
only accepts a :class:`~core.mesh.Region` that :func:`~core.mesh.validate_region` passed.
"""
from __future__ import annotations

import warnings

import numpy as np

from .errors import MeshError


class GeodesicSolver:
    """Exact single-source distance fields on a validated submesh.

    vertices (m, 3) float, faces (t, 3) int (every vertex used, validated). Distances are in the
    mesh's length unit; vertices beyond ``max_distance`` get ``inf``.
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray):
        import pygeodesic.geodesic as _geo   # imported lazily: core must import without it

        if len(faces) == 0:
            raise MeshError("the region around the polygon has no faces")
        v = np.ascontiguousarray(vertices, dtype=np.float64)
        f = np.ascontiguousarray(faces, dtype=np.int32)
        if f.min() != 0 or f.max() != len(v) - 1 or len(np.unique(f)) != len(v):
            raise MeshError("internal: geodesic solver needs every vertex used")   # pragma: no cover
        self._alg = _geo.PyGeodesicAlgorithmExact(v, f)
        self.n_vertices = len(v)

    def distances(self, source: int, max_distance: float = np.inf) -> np.ndarray:
        """(m,) distances from local vertex ``source``; ``inf`` past ``max_distance``."""
        md = float(max_distance) if np.isfinite(max_distance) else 1e100
        with warnings.catch_warnings():
            # pygeodesic casts the "no source" marker of unreached vertices into int32
            warnings.simplefilter("ignore", DeprecationWarning)
            d, _ = self._alg.geodesicDistances(np.array([int(source)], dtype=np.int32), None, md)
        if d is None:
            raise MeshError("the geodesic solver refused the region")   # pragma: no cover
        d = np.asarray(d, dtype=np.float64)
        d[~(d < 1e99)] = np.inf
        return d

    def path(self, source: int, target: int) -> tuple[float, np.ndarray]:
        """Exact geodesic from ``source`` to ``target`` (local indices): (length, (k, 3) points
        ordered from source to target). Re-propagates over the whole submesh: keep it small."""
        length, pts = self._alg.geodesicDistance(int(source), int(target))
        if pts is None:
            raise MeshError("the geodesic solver could not trace a path")   # pragma: no cover
        return float(length), np.asarray(pts, dtype=np.float64)[::-1].copy()
