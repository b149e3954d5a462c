"""Exact geodesic distances (Kirsanov's MMP implementation, through pygeodesic), made safe.

pygeodesic segfaults on non-manifold edges and duplicate faces, prints and returns None when a
vertex is unused, and has undefined behaviour on degenerate triangles: :class:`GeodesicSolver`
only accepts a :class:`~core.mesh.tables.Region` that :func:`~core.mesh.tables.validate_region` passed.
"""

from __future__ import annotations

import atexit
import json
import os
import pickle
import queue
import subprocess
import sys
import threading
import time
import types
import warnings
from pathlib import Path

import numpy as np

from ..errors import MeshError, WorkerError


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


# ---------------------------------------------------------------------- worker processes
#: seconds a pool start (all workers ready) may take before it counts as failed
START_TIMEOUT = 120.0
#: in "automatic" mode, start a pool only when the rest of the work, run here, would take longer
#: than this many pool start-ups
START_WORTH = 1.0
_BOOT = (
    "import sys, json; sys.path[:0] = json.loads(sys.argv[1]); "
    "from core.distances import worker; worker.main()"
)


def resolve_workers(workers: int | None) -> int:
    """``None`` or 0: every core this process may use ("Automatic"); else ``workers`` (>= 1)."""
    if workers is None or int(workers) <= 0:
        try:
            return max(1, len(os.sched_getaffinity(0)))
        except AttributeError:  # macOS, Windows
            return max(1, os.cpu_count() or 1)
    return int(workers)


def python_executable() -> str | None:
    """The Python interpreter to start workers with: ``sys.executable`` (in Blender, its bundled
    Python), or the interpreter beside ``sys.prefix`` when that is not a Python; None if none."""
    exe = Path(sys.executable) if sys.executable else None
    if exe is not None and exe.name.lower().startswith("python") and exe.exists():
        return str(exe)
    for cand in (
        Path(sys.prefix) / "bin" / f"python{sys.version_info[0]}.{sys.version_info[1]}",
        Path(sys.prefix) / "bin" / "python3",
        Path(sys.prefix) / "python.exe",
    ):
        if cand.exists():
            return str(cand)
    return None


def worker_paths() -> list[str]:
    """What a worker puts first on its ``sys.path``: the folder holding this ``core`` package, the
    folder holding the pygeodesic in use (in Blender: the extension's bundled wheel), then this
    process's own path."""
    import importlib.util

    out = [str(Path(__file__).resolve().parents[2])]
    spec = importlib.util.find_spec("pygeodesic")
    if spec is not None and spec.submodule_search_locations:
        out.append(str(Path(list(spec.submodule_search_locations)[0]).resolve().parent))
    out += [p for p in sys.path if isinstance(p, str) and p]
    return list(dict.fromkeys(out))


class _Worker:
    def __init__(self, exe: str, paths: list[str]):
        flags = getattr(subprocess, "CREATE_NO_WINDOW", 0)
        self.proc = subprocess.Popen(
            [exe, "-c", _BOOT, json.dumps(paths)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            creationflags=flags,
        )
        self.pid = self.proc.pid
        self.busy = False
        #: the mesh (key within the current call) this worker's solver holds, None at a call's start
        self.mesh = None

    def send(self, msg) -> None:
        pickle.dump(msg, self.proc.stdin, protocol=pickle.HIGHEST_PROTOCOL)
        self.proc.stdin.flush()

    def recv(self):
        return pickle.load(self.proc.stdout)

    def kill(self) -> None:
        try:
            self.proc.kill()
        except OSError:  # pragma: no cover
            pass
        for f in (self.proc.stdin, self.proc.stdout):
            try:
                f.close()
            except OSError:  # pragma: no cover
                pass
        try:
            self.proc.wait(timeout=5)
        except (OSError, subprocess.TimeoutExpired):  # pragma: no cover
            pass


class _Died(Exception):
    pass


class WorkerPool:
    """Worker processes for exact propagations, each a fresh interpreter (spawned, never forked:
    the same on Linux, macOS and Windows, and safe inside Blender's threaded process).

    ``size`` workers are started with :func:`python_executable` and :func:`worker_paths`;
    ``startup`` is the seconds until all were ready. Use :func:`worker_pool` to get the process's
    pool, which stays alive between calls.
    """

    def __init__(self, size: int):
        exe = python_executable()
        if exe is None:
            raise OSError("no Python interpreter to start worker processes with")
        t0 = time.perf_counter()
        paths = worker_paths()
        self.workers = [_Worker(exe, paths) for _ in range(size)]
        self.broken = False
        ready: list = [None] * size

        def wait(k):
            try:
                ready[k] = self.workers[k].recv()
            except Exception as exc:  # EOF: it could not start
                ready[k] = exc

        threads = [threading.Thread(target=wait, args=(k,), daemon=True) for k in range(size)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(max(0.0, START_TIMEOUT - (time.perf_counter() - t0)))
        if not all(isinstance(r, tuple) and r[0] == "ready" for r in ready):
            self.close()
            raise OSError("worker processes did not start")
        self.startup = time.perf_counter() - t0

    @property
    def size(self) -> int:
        return len(self.workers)

    def pids(self) -> list[int]:
        return [w.pid for w in self.workers]

    def busy_pids(self) -> list[int]:
        """The pids of the workers computing a job now."""
        return [w.pid for w in self.workers if w.busy]

    def run(self, tasks: list, progress=None) -> list[np.ndarray]:
        """Run (vertices, faces, source, max_distance) tasks; their distance arrays, in order.
        Raises :class:`_Died` (and marks the pool broken) when a worker dies; then nothing is
        returned."""
        todo: queue.Queue = queue.Queue()
        for j in range(len(tasks)):
            todo.put(j)
        # a worker gets each mesh once per call (its solver is kept), then only sources; the keys
        # are the arrays' ids, valid while ``tasks`` holds them (never reused across calls)
        key = [(id(t[0]), id(t[1])) for t in tasks]
        for w in self.workers:
            w.mesh = None
        out: list = [None] * len(tasks)
        done: queue.Queue = queue.Queue()
        stop = threading.Event()

        def serve(w: _Worker):
            while not stop.is_set():
                try:
                    j = todo.get_nowait()
                except queue.Empty:
                    return
                try:
                    w.busy = True
                    v, f, src, r = tasks[j]
                    if w.mesh == key[j]:
                        w.send((j, None, None, src, r))
                    else:
                        w.mesh = None  # until the worker has it
                        w.send((j, v, f, src, r))
                        w.mesh = key[j]
                    reply = w.recv()
                    if not (isinstance(reply, tuple) and len(reply) == 3 and reply[0] == j):
                        raise _Died("a worker answered another job")  # never mix up results
                except Exception:  # EOF / broken pipe: the worker died
                    done.put(("died", j, w.pid))
                    return
                finally:
                    w.busy = False
                done.put(reply)

        threads = [threading.Thread(target=serve, args=(w,), daemon=True) for w in self.workers]
        for t in threads:
            t.start()
        # until this call ends normally the pool counts as broken: an interrupted call (Ctrl-C,
        # a cancelled job) leaves answers in the pipes that the next call must never read
        self.broken = True
        got, error, died = 0, None, None
        while got < len(tasks):
            try:
                msg = done.get(timeout=0.5)
            except queue.Empty:
                if not any(t.is_alive() for t in threads) and done.empty():
                    break  # every worker gone before finishing
                continue
            if msg[0] == "died":
                died = msg
                stop.set()
                break
            j, status, payload = msg
            if status == "error":
                error = payload
                stop.set()
                break
            out[j] = payload
            got += 1
            if progress:
                progress(got / len(tasks))
        stop.set()
        for t in threads:
            t.join()
        if died is not None or got < len(tasks) and error is None:
            self.broken = True
            raise _Died(f"worker {died[2] if died else '?'} died during a propagation")
        if error is not None:
            raise MeshError(f"the geodesic solver failed in a worker process: {error}")
        self.broken = False
        return out

    def close(self) -> None:
        for w in self.workers:
            try:
                if w.proc.poll() is None:
                    w.send(None)
            except Exception:
                pass
            w.kill()
        self.workers = []
        self.broken = True


_POOL: WorkerPool | None = None
_POOL_LOCK = threading.Lock()
#: what the last :func:`distance_jobs` call did: ``mode`` ("serial" or "pool"), ``workers``,
#: ``pids`` (the processes that computed), ``startup`` (s, when it started the pool), ``reruns``
LAST_RUN: dict = {}


def worker_pool(size: int, start: bool = True) -> WorkerPool | None:
    """The process's pool of ``size`` workers, kept alive between calls (a broken or differently
    sized one is replaced); None if it is not running and ``start`` is False."""
    global _POOL
    with _POOL_LOCK:
        if _POOL is not None and (_POOL.broken or _POOL.size != size):
            _POOL.close()
            _POOL = None
        if _POOL is None and start:
            _POOL = WorkerPool(size)
        return _POOL


def start_pool_soon(workers: int | None = None) -> threading.Thread | None:
    """Start the process's pool of :func:`resolve_workers` (``workers``) processes on a background
    thread, for a caller about to make many calls (a redo panel's steps): the calls after it find
    it running (one that comes while it starts waits for it). Returns the thread (join it to wait),
    or None when it runs already or there is one core. A pool that cannot start changes nothing:
    the calls run here, as without it."""
    size = resolve_workers(workers)
    if size < 2 or (_POOL is not None and _POOL.size == size and not _POOL.broken):
        return None

    def start():
        try:
            worker_pool(size)
        except OSError:
            pass

    thread = threading.Thread(target=start, name="surface-coords-pool-start", daemon=True)
    thread.start()
    return thread


def running_pool() -> WorkerPool | None:
    """The process's pool if it runs, else None (nothing is started, replaced or closed)."""
    return _POOL


def shutdown_workers() -> None:
    """Stop the worker processes (started again on demand)."""
    global _POOL
    with _POOL_LOCK:
        if _POOL is not None:
            _POOL.close()
            _POOL = None


atexit.register(shutdown_workers)


def _forget_pool_in_child() -> None:
    """A forked child (multiprocessing's default on Linux, a test harness, a user's script) must
    not use its parent's workers: their pipes are shared with the parent, so both would read each
    other's answers or wait forever. The child forgets them (the parent still owns and closes
    them) and starts its own pool on demand."""
    global _POOL, _POOL_LOCK
    _POOL = None
    _POOL_LOCK = threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_pool_in_child)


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
    processes (:func:`worker_pool`); ``None`` ("Automatic") uses all cores, starting the pool only
    when the work is worth it (the first task runs here and is timed) or reusing it when it is
    already running. A worker that dies mid-job makes the whole call run again on a fresh pool;
    a second death raises :class:`~core.errors.WorkerError`; either way nothing half-computed is
    returned. When no pool can start at all (no interpreter), everything runs here.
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
        except _Died as exc:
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
