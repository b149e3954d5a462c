"""Exact geodesic distances (Kirsanov's MMP implementation, through pygeodesic), made safe, and
the jobs that compute many of them here or on the worker processes of :mod:`core.distances.pool`.

pygeodesic segfaults on non-manifold edges and duplicate faces, prints and returns None when a
vertex is unused, and has undefined behaviour on degenerate triangles: :class:`GeodesicSolver`
only accepts a :class:`~core.mesh.tables.Region` that :func:`~core.mesh.tables.validate_region` passed.
"""

from __future__ import annotations

import os
import time
import types
import warnings

import numpy as np

from ..errors import MeshError, WorkerError
from .pool import WorkerDied, resolve_workers, shutdown_workers, worker_pool


class WideIndexNumpy(types.ModuleType):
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


def load_pygeodesic():
    """pygeodesic's extension module, with the int32 overflow of bounded propagations defused."""
    import pygeodesic.geodesic as geo  # imported lazily: core must import without it

    if not isinstance(geo.__dict__.get("numpy"), WideIndexNumpy):
        geo.numpy = WideIndexNumpy("numpy")
    return geo


class GeodesicSolver:
    """Exact single-source distance fields on a validated submesh.

    vertices (m, 3) float, faces (t, 3) int (every vertex used, validated). Distances are in the
    mesh's length unit; vertices beyond ``max_distance`` get ``inf``.
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray):
        _geo = load_pygeodesic()
        if len(faces) == 0:
            raise MeshError("the region around the polygon has no faces")
        v = np.ascontiguousarray(vertices, dtype=np.float64)
        f = np.ascontiguousarray(faces, dtype=np.int32)
        if f.min() != 0 or f.max() != len(v) - 1 or len(np.unique(f)) != len(v):
            raise MeshError("internal: geodesic solver needs every vertex used")  # pragma: no cover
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
            raise MeshError("the geodesic solver refused the region")  # pragma: no cover
        d = np.asarray(d, dtype=np.float64)
        d[~(d < 1e99)] = np.inf
        return d

    def path(self, source: int, target: int) -> tuple[float, np.ndarray]:
        """Exact geodesic from ``source`` to ``target`` (local indices): (length, (k, 3) points
        ordered from source to target). Re-propagates over the whole submesh: keep it small."""
        length, pts = self._alg.geodesicDistance(int(source), int(target))
        if pts is None:
            raise MeshError("the geodesic solver could not trace a path")  # pragma: no cover
        return float(length), np.asarray(pts, dtype=np.float64)[::-1].copy()


#: in "automatic" mode, start a pool only when the rest of the work, run here, would take longer
#: than this many pool start-ups
START_WORTH = 1.0
#: what the last :func:`distance_jobs` call did: ``mode`` ("serial" or "pool"), ``workers``,
#: ``pids`` (the processes that computed), ``startup`` (s, when it started the pool), ``reruns``
LAST_RUN: dict = {}


def distance_fields(
    vertices: np.ndarray, faces: np.ndarray, sources, max_distances, workers: int | None = 1, progress=None
) -> np.ndarray:
    """(m, k) exact distance fields of the k ``sources`` on a validated submesh, column j bounded
    by ``max_distances[j]``. ``workers`` as in :func:`distance_jobs`."""
    sources = np.atleast_1d(np.asarray(sources, dtype=np.int64))
    radii = np.broadcast_to(np.asarray(max_distances, dtype=np.float64), (len(sources),))
    return distance_jobs([(vertices, faces, sources, radii)], workers=workers, progress=progress)[0]


def _serial(task) -> np.ndarray:
    v, f, s, r = task
    return GeodesicSolver(v, f).distances(s, r)


def distance_jobs(jobs, workers: int | None = 1, progress=None) -> list[np.ndarray]:
    """Exact distance fields of independent propagations, each group on its own validated submesh.

    ``jobs``: a sequence of (vertices (m, 3), faces (t, 3), sources (k,), max_distance scalar or
    (k,)); returns one (m, k) array per job, in order.

    ``workers``: 1 runs here; n > 1 runs every source as a task on the process's pool of n worker
    processes (:func:`~core.distances.pool.worker_pool`); ``None`` ("Automatic") uses all cores,
    starting the pool only when the work is worth it (the first task runs here and is timed) or
    reusing it when it is already running. A worker that dies mid-job makes the whole call run
    again on a fresh pool; a second death raises :class:`~core.errors.WorkerError`; either way
    nothing half-computed is returned. When no pool can start at all (no interpreter), everything runs here.
    """
    norm = []
    for v, f, s, r in jobs:
        s = np.atleast_1d(np.asarray(s, dtype=np.int64))
        norm.append((v, f, s, np.broadcast_to(np.asarray(r, dtype=np.float64), (len(s),))))
    tasks = [(v, f, int(si), float(ri)) for v, f, s, r in norm for si, ri in zip(s, r)]
    owner = [j for j, (_, _, s, _) in enumerate(norm) for _ in s]
    auto = workers is None or int(workers) <= 0
    n = min(resolve_workers(workers), len(tasks))
    results: list = [None] * len(tasks)
    LAST_RUN.clear()
    LAST_RUN.update(mode="serial", workers=1, pids=[os.getpid()], startup=0.0, reruns=0)
    first = 0
    if n > 1 and auto and worker_pool(resolve_workers(workers), start=False) is None:
        # worth starting the pool? time one task here first
        t0 = time.perf_counter()
        results[0] = _serial(tasks[0])
        first = 1
        if progress:
            progress(1 / len(tasks))
        rest = (time.perf_counter() - t0) * (len(tasks) - 1)
        if rest * (1 - 1 / n) < START_WORTH * _START_ESTIMATE[0]:
            n = 1
    if n > 1 and first < len(tasks):
        _run_on_pool(tasks, first, resolve_workers(workers), progress, results)
    solvers: dict = {}
    for k in range(len(tasks)):
        if results[k] is None:
            v, f, src, r = tasks[k]
            solver = solvers.get(owner[k])
            if solver is None:
                solver = solvers[owner[k]] = GeodesicSolver(v, f)
            results[k] = solver.distances(src, r)
            if progress:
                progress((k + 1) / len(tasks))
    cols: list[list[np.ndarray]] = [[] for _ in norm]
    for j, d in zip(owner, results):
        cols[j].append(d)
    return [np.stack(c, axis=1) for c in cols]


def path_jobs(jobs, workers: int | None = 1) -> list[tuple[float, np.ndarray]]:
    """Exact geodesics of independent (vertices (m, 3), faces (t, 3), source, target) jobs, each on
    its own validated submesh: :meth:`GeodesicSolver.path` of each, in order. ``workers`` as in
    :func:`distance_jobs`, except that no pool is started for paths: they run on the process's
    pool when it already runs (n > 1 workers), else here; a worker that dies makes them all run
    here (the pool is replaced on the next propagation)."""
    tasks = [(v, f, (int(s), int(t)), 0.0) for v, f, s, t in jobs]
    size = resolve_workers(workers)
    pool = worker_pool(size, start=False) if size > 1 and len(tasks) > 1 else None
    LAST_PATHS.clear()
    LAST_PATHS.update(mode="serial", pids=[os.getpid()])
    if pool is not None:
        try:
            out = [(float(length), pts) for length, pts in pool.run(tasks)]
            LAST_PATHS.update(mode="pool", pids=pool.pids())
            return out
        except WorkerDied:
            shutdown_workers()
    return [GeodesicSolver(v, f).path(s, t) for v, f, (s, t), _ in tasks]


#: what the last :func:`path_jobs` call did: ``mode`` ("serial" or "pool"), ``pids``
LAST_PATHS: dict = {}


def _run_on_pool(tasks: list, first: int, size: int, progress, results: list) -> None:
    """Run ``tasks[first:]`` on the process's pool of ``size`` workers into ``results``; a worker
    that dies makes the whole part run again on a fresh pool, a second death raises
    :class:`~core.errors.WorkerError`. When no pool can start, ``results`` is left as it was."""
    for attempt in range(2):
        fresh = worker_pool(size, start=False) is None
        try:
            pool = worker_pool(size)
        except OSError:
            break  # no pool at all: run here
        if fresh:
            _START_ESTIMATE[0] = pool.startup
        sub = None
        if progress:

            def sub(f, _first=first):
                progress((_first + f * (len(tasks) - _first)) / len(tasks))

        try:
            part = pool.run(tasks[first:], progress=sub)
        except WorkerDied as exc:
            shutdown_workers()
            if attempt == 1:
                raise WorkerError(
                    f"the geodesic worker processes failed twice ({exc}: killed, out of memory "
                    "or crashed); nothing was computed. Set Worker Processes to 1 to run the "
                    "propagations in this process"
                ) from None
            LAST_RUN["reruns"] = 1
            continue
        results[first:] = part
        LAST_RUN.update(
            mode="pool", workers=pool.size, pids=pool.pids(), startup=pool.startup if fresh else 0.0
        )
        break


#: the last measured pool start-up (s); a guess until one was measured
_START_ESTIMATE = [0.5]
