"""Exact geodesic distances (Kirsanov's MMP implementation, through pygeodesic), made safe.

pygeodesic segfaults on non-manifold edges and duplicate faces, prints and returns None when a
vertex is unused, and has undefined behaviour on degenerate triangles: :class:`GeodesicSolver`
only accepts a :class:`~core.mesh.Region` that :func:`~core.mesh.validate_region` passed.
"""
from __future__ import annotations

import types
import warnings

import numpy as np

from .errors import MeshError


class _WideIndexNumpy(types.ModuleType):
    """NumPy as pygeodesic's module sees it, except that its int32 ``zeros`` are int64.

    ``geodesicDistances`` writes ``best_source()`` of every vertex into an int32 array; for a
    vertex beyond ``max_distance`` that value is uninitialised (C++ stack garbage, an unsigned).
    NumPy 1.x wrapped it silently, NumPy 2.x raises ``OverflowError`` when it is >= 2**31, so a
    whole process fails on every bounded propagation or on none. Widening that one array keeps any
    unsigned value; we never read it. Distances are untouched (bit-identical, tested).
    """

    def __getattr__(self, name):
        return getattr(np, name)

    @staticmethod
    def zeros(shape, dtype=float, *args, **kwargs):
        if np.dtype(dtype) == np.int32:
            dtype = np.int64
        return np.zeros(shape, dtype, *args, **kwargs)


def _load_pygeodesic():
    """pygeodesic's extension module, with the int32 overflow of bounded propagations defused."""
    import pygeodesic.geodesic as geo   # imported lazily: core must import without it

    if not isinstance(geo.__dict__.get("numpy"), _WideIndexNumpy):
        geo.numpy = _WideIndexNumpy("numpy")
    return geo


class GeodesicSolver:
    """Exact single-source distance fields on a validated submesh.

    vertices (m, 3) float, faces (t, 3) int (every vertex used, validated). Distances are in the
    mesh's length unit; vertices beyond ``max_distance`` get ``inf``.
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray):
        _geo = _load_pygeodesic()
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
            # belt and braces for a pygeodesic that builds its index array some other way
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


# the region shared with forked workers (copy-on-write, never pickled)
_WORKER: dict = {}


def _worker_init(vertices: np.ndarray, faces: np.ndarray) -> None:
    _WORKER["solver"] = GeodesicSolver(vertices, faces)


def _worker_distances(source: int, max_distance: float) -> np.ndarray:
    return _WORKER["solver"].distances(source, max_distance)


def distance_fields(vertices: np.ndarray, faces: np.ndarray, sources, max_distances,
                    workers: int = 1, progress=None) -> np.ndarray:
    """(m, k) exact distance fields of the k ``sources`` on a validated submesh, column j bounded
    by ``max_distances[j]``.

    ``workers > 1`` runs the propagations in that many forked processes (Linux only: forking is not
    safe under macOS's runtime and Windows cannot fork); each builds its own solver from the
    inherited arrays. A worker that dies or a pool that cannot start falls back to running them
    here, one after the other. The results are the same either way.
    """
    import multiprocessing as mp
    import sys
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    sources = [int(s) for s in sources]
    radii = [float(r) for r in np.broadcast_to(np.asarray(max_distances, dtype=np.float64), (len(sources),))]
    out = np.empty((len(vertices), len(sources)))
    workers = max(1, min(int(workers), len(sources)))
    if workers > 1 and sys.platform.startswith("linux"):
        try:
            with ProcessPoolExecutor(workers, mp_context=mp.get_context("fork"), initializer=_worker_init,
                                     initargs=(vertices, faces)) as pool:
                for j, d in enumerate(pool.map(_worker_distances, sources, radii)):
                    out[:, j] = d
                    if progress:
                        progress((j + 1) / len(sources))
            return out
        except (OSError, BrokenProcessPool):
            pass
    solver = GeodesicSolver(vertices, faces)
    for j, (s, r) in enumerate(zip(sources, radii)):
        out[:, j] = solver.distances(s, r)
        if progress:
            progress((j + 1) / len(sources))
    return out


def _job_distances(vertices: np.ndarray, faces: np.ndarray, sources, max_distance: float) -> np.ndarray:
    solver = GeodesicSolver(vertices, faces)
    return np.stack([solver.distances(int(s), max_distance) for s in np.atleast_1d(sources)], axis=1)


def distance_jobs(jobs, workers: int = 1, progress=None) -> list[np.ndarray]:
    """Exact distance fields of independent propagations, each group on its own validated submesh.

    ``jobs``: a sequence of (vertices (m, 3), faces (t, 3), sources (k,), max_distance); returns
    one (m, k) array per job, in order. ``workers`` as in :func:`distance_fields` (then every
    source is a task of its own).
    """
    import multiprocessing as mp
    import sys
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    jobs = [(v, f, np.atleast_1d(np.asarray(s, dtype=np.int64)), float(r)) for v, f, s, r in jobs]
    tasks = [(j, v, f, int(s), r) for j, (v, f, ss, r) in enumerate(jobs) for s in ss]
    workers = max(1, min(int(workers), len(tasks)))
    if workers > 1 and sys.platform.startswith("linux"):
        try:
            cols: list[list[np.ndarray]] = [[] for _ in jobs]
            with ProcessPoolExecutor(workers, mp_context=mp.get_context("fork")) as pool:
                res = pool.map(_job_distances, *zip(*[t[1:] for t in tasks]))
                for n, (t, d) in enumerate(zip(tasks, res)):
                    cols[t[0]].append(d[:, 0])
                    if progress:
                        progress((n + 1) / len(tasks))
            return [np.stack(c, axis=1) for c in cols]
        except (OSError, BrokenProcessPool):
            pass
    out = []
    for n, job in enumerate(jobs):
        out.append(_job_distances(*job))
        if progress:
            progress((n + 1) / len(jobs))
    return out
