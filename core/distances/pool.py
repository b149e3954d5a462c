"""The worker processes for exact propagations: a pool of fresh interpreters (spawned, never
forked) each running :mod:`core.distances.worker`, kept alive between calls, and the process's one
pool. :func:`~core.distances.geodesic.distance_jobs` decides when to use it.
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
from pathlib import Path

import numpy as np

from ..errors import MeshError

#: seconds a pool start (all workers ready) may take before it counts as failed
START_TIMEOUT = 120.0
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


class WorkerDied(Exception):
    """A worker process died (or answered another job) during :meth:`WorkerPool.run`."""


class _Worker:
    """The parent's handle on one worker process: its pipes and the mesh its solver holds."""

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

    def serve(
        self, tasks: list, key: list, todo: queue.Queue, done: queue.Queue, stop: threading.Event
    ) -> None:
        """Compute jobs taken from ``todo`` (indices into ``tasks``) until it is empty or ``stop`` is
        set, putting each reply on ``done``, or ``("died", job, pid)`` when this worker died. The
        mesh is sent only when it is not the one this worker holds (``key`` per job)."""
        while not stop.is_set():
            try:
                j = todo.get_nowait()
            except queue.Empty:
                return
            try:
                self.busy = True
                v, f, src, r = tasks[j]
                if self.mesh == key[j]:
                    self.send((j, None, None, src, r))
                else:
                    self.mesh = None  # until the worker has it
                    self.send((j, v, f, src, r))
                    self.mesh = key[j]
                reply = self.recv()
                if not (isinstance(reply, tuple) and len(reply) == 3 and reply[0] == j):
                    raise WorkerDied("a worker answered another job")  # never mix up results
            except Exception:  # EOF / broken pipe: the worker died
                done.put(("died", j, self.pid))
                return
            finally:
                self.busy = False
            done.put(reply)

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
        """Run (vertices, faces, source, max_distance) tasks; their distance arrays, in order (a
        ``source`` pair (source, target): its path, as :mod:`core.distances.worker` says).
        Raises :class:`WorkerDied` (and marks the pool broken) when a worker dies; then nothing is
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

        threads = [
            threading.Thread(target=w.serve, args=(tasks, key, todo, done, stop), daemon=True)
            for w in self.workers
        ]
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
            raise WorkerDied(f"worker {died[2] if died else '?'} died during a propagation")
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
