"""Worker processes for the corners' propagations (core/distances/pool.py): spawned interpreters that
give the same numbers as this process, stay alive between calls, and fail safely."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import core
from core.distances import geodesic as G
from core.distances import pool as P
from core.errors import WorkerError
from core.mesh import shapes

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs POSIX signals to kill a worker")


def _sheet_tasks(n=60, sources=4):
    """Full propagations on a wavy sheet (regular meshes are MMP's slow case): a few tenths of a
    second each, long enough to kill a worker in the middle of one."""
    V, F = shapes.grid(n, 2.0)
    V[:, 2] = 0.12 * np.sin(5 * V[:, 0]) * np.cos(4 * V[:, 1])
    src = np.linspace(0, len(V) - 1, sources).astype(np.int64)
    return V, F, src


def _reference(V, F, src):
    solver = G.GeodesicSolver(V, F)
    return np.stack([solver.distances(int(s)) for s in src], axis=1)


def test_workers_compute_in_other_processes_and_match_this_one():
    """workers=2 really runs in two worker processes (not a silent serial fallback), with
    bit-identical coordinates."""
    V, F = shapes.icosphere(4)
    corners = core.geodesic_polygon(V, F, int(np.argmax(V[:, 2])), 0.5, 6, snap=True)
    one = core.surface_coordinates(V, F, corners, workers=1)
    assert G.LAST_RUN["mode"] == "serial"
    two = core.surface_coordinates(V, F, corners, workers=2)
    assert G.LAST_RUN["mode"] == "pool" and G.LAST_RUN["workers"] == 2
    assert os.getpid() not in G.LAST_RUN["pids"] and len(set(G.LAST_RUN["pids"])) == 2
    np.testing.assert_array_equal(one.vertices, two.vertices)
    np.testing.assert_array_equal(one.weights, two.weights)


def test_pool_stays_alive_between_calls():
    V, F, src = _sheet_tasks(30, 3)
    G.distance_jobs([(V, F, src, np.inf)], workers=2)
    pids = list(G.LAST_RUN["pids"])
    G.distance_jobs([(V, F, src, np.inf)], workers=2)
    assert G.LAST_RUN["mode"] == "pool" and G.LAST_RUN["pids"] == pids and G.LAST_RUN["startup"] == 0.0


def _run_with_killer(V, F, src, always: bool):
    """distance_jobs on 2 workers while another thread kills a busy worker (once, or every time
    one gets busy); (result or exception, whether the call hung, the killed pids)."""
    P.shutdown_workers()
    out: dict = {}
    finished = threading.Event()
    killed: set = set()

    def killer():
        while not finished.is_set():
            pool = P.running_pool()
            busy = pool.busy_pids() if pool is not None else []
            for pid in busy:
                if pid not in killed:
                    time.sleep(0.05)  # mid-job
                    os.kill(pid, signal.SIGKILL)
                    killed.add(pid)
                    if not always:
                        return
            time.sleep(0.01)

    def call():
        try:
            out["value"] = G.distance_jobs([(V, F, src, np.inf)], workers=2)
        except Exception as exc:  # noqa: BLE001 - the test inspects it
            out["value"] = exc
        finally:
            finished.set()

    k = threading.Thread(target=killer, daemon=True)
    c = threading.Thread(target=call, daemon=True)
    k.start()
    c.start()
    c.join(300)
    hung = c.is_alive()
    finished.set()
    return out.get("value"), hung, killed


def test_a_worker_killed_mid_job_reruns_on_a_fresh_pool():
    V, F, src = _sheet_tasks()
    ref = _reference(V, F, src)
    got, hung, killed = _run_with_killer(V, F, src, always=False)
    assert len(killed) == 1
    assert not hung, "the call hung after a worker was killed"
    assert not isinstance(got, Exception), got
    np.testing.assert_array_equal(got[0], ref)  # complete and right, nothing half-written
    assert G.LAST_RUN["reruns"] == 1 and G.LAST_RUN["mode"] == "pool"


def test_workers_dying_again_give_a_clear_error_and_the_next_call_a_fresh_pool():
    V, F, src = _sheet_tasks()
    got, hung, killed = _run_with_killer(V, F, src, always=True)
    assert len(killed) >= 2  # the first pool's worker and the rerun's
    assert not hung, "the call hung after its workers were killed"
    assert isinstance(got, WorkerError), got
    assert "Worker Processes" in str(got) and "nothing was computed" in str(got)
    # the next call gets a fresh pool and the right numbers
    small = _sheet_tasks(30, 3)
    res = G.distance_jobs([(small[0], small[1], small[2], np.inf)], workers=2)
    assert G.LAST_RUN["mode"] == "pool" and G.LAST_RUN["startup"] > 0
    assert not killed & set(G.LAST_RUN["pids"])
    np.testing.assert_array_equal(res[0], _reference(*small))


def test_spawned_workers_import_core_and_pygeodesic_from_the_paths_they_are_given(tmp_path):
    """A process that found core by an explicit path (as Blender finds an extension), run in an
    isolated interpreter (-I: no PYTHONPATH, no user site) from another folder: its workers are
    fresh interpreters too and still import core and the same pygeodesic."""
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]);"
        "import numpy as np, pygeodesic, core.distances.geodesic as G, core.distances.pool as P;"
        "from core.mesh import shapes;"
        "V, F = shapes.grid(20, 1.0);"
        "r = G.distance_jobs([(V, F, [0, 5], np.inf)], workers=2);"
        "assert G.LAST_RUN['mode'] == 'pool', G.LAST_RUN;"
        "s = G.GeodesicSolver(V, F);"
        "assert np.array_equal(r[0][:, 0], s.distances(0)) and np.array_equal(r[0][:, 1], s.distances(5));"
        "print('ok', P.python_executable() == sys.executable)"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    out = subprocess.run(
        [sys.executable, "-I", "-c", code, str(ROOT)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["ok", "True"]


def test_automatic_workers_stay_in_this_process_for_small_work():
    """ "Automatic" (workers=None) never starts a pool for work shorter than its start-up."""
    P.shutdown_workers()
    V, F = shapes.icosphere(3)
    core.surface_coordinates(V, F, core.geodesic_polygon(V, F, 0, 0.5, 5, snap=True))
    assert G.LAST_RUN["mode"] == "serial" and P.running_pool() is None
    assert P.resolve_workers(None) >= 1 and P.resolve_workers(3) == 3


def test_an_interrupted_call_never_leaks_answers_into_the_next_one():
    """A call interrupted while workers still compute (here its progress callback raises, as a
    cancelled job would) leaves the pool unusable: the next call gets a fresh pool and the right
    numbers, never a previous call's answers."""
    V, F, src = _sheet_tasks(40, 4)

    def interrupt(f):
        raise KeyboardInterrupt

    G.distance_jobs([(V, F, src[:2], np.inf)], workers=2)  # a running pool
    pids = set(G.LAST_RUN["pids"])
    with pytest.raises(KeyboardInterrupt):
        G.distance_jobs([(V, F, src, np.inf)], workers=2, progress=interrupt)
    other = np.array([src[1], src[0], src[3], src[2]])
    res = G.distance_jobs([(V, F, other, np.inf)], workers=2)
    assert G.LAST_RUN["mode"] == "pool" and not pids & set(G.LAST_RUN["pids"])
    np.testing.assert_array_equal(res[0], _reference(V, F, other))


@pytest.mark.skipif(not hasattr(os, "fork"), reason="fork is POSIX only")
def test_a_forked_child_never_uses_its_parents_workers():
    """A child forked while this process's pool runs (multiprocessing's fork start, the fuzz
    harness) gets its own pool or none, never the parent's workers: their pipes are shared, and a
    child talking to them hung (or could read the parent's answers). Both processes still compute."""
    V, F, src = _sheet_tasks(30, 3)
    want = _reference(V, F, src)
    G.distance_jobs([(V, F, src, np.inf)], workers=2)  # the parent's pool is running
    parent_pids = list(G.LAST_RUN["pids"])
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: report and leave
        try:
            ok = P.worker_pool(2, start=False) is None
            got = G.distance_jobs([(V, F, src, np.inf)], workers=2)[0]
            ok = ok and np.array_equal(got, want) and not set(G.LAST_RUN["pids"]) & set(parent_pids)
            P.shutdown_workers()
            os.write(w, b"ok" if ok else b"no")
        finally:
            os._exit(0)
    os.close(w)
    deadline = time.time() + 120
    while time.time() < deadline:
        done, _ = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        time.sleep(0.1)
    else:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        pytest.fail("the forked child hung")
    assert os.read(r, 2) == b"ok"
    os.close(r)
    got = G.distance_jobs([(V, F, src, np.inf)], workers=2)[0]  # the parent's pool still works
    assert G.LAST_RUN["pids"] == parent_pids
    np.testing.assert_array_equal(got, want)


def test_workers_keep_each_mesh_once_per_call_and_switch_between_meshes():
    """A worker gets a mesh once per call and then only sources (its solver is kept): jobs on
    different meshes, interleaved over the workers, still give every job its own mesh's distances,
    bit for bit, call after call (a stale solver would answer with the wrong mesh)."""
    a = _sheet_tasks(30, 3)
    V2, F2 = shapes.icosphere(3)
    b = (V2, F2, np.array([0, 7, 40, 99, 150]))
    want = [_reference(*a), _reference(*b)]
    jobs = [(a[0], a[1], a[2], np.inf), (b[0], b[1], b[2], np.inf)]
    for order in (jobs, jobs[::-1], jobs):
        got = G.distance_jobs(order, workers=2)
        assert G.LAST_RUN["mode"] == "pool"
        ref = want if order[0][0] is a[0] else want[::-1]
        for g, r in zip(got, ref):
            np.testing.assert_array_equal(g, r)


def test_a_pool_started_in_the_background_is_the_one_the_next_calls_run_on():
    """start_pool_soon (what Place Decal calls before its redo steps) starts the pool on a thread;
    the next call runs on that pool with no start-up of its own and the same distances; a second
    start, or one for a single core, starts nothing."""
    P.shutdown_workers()
    thread = P.start_pool_soon(2)
    assert thread is not None
    thread.join(60)
    pool = P.running_pool()
    assert pool is not None and pool.size == 2
    V, F, src = _sheet_tasks(30, 3)
    got = G.distance_jobs([(V, F, src, np.inf)], workers=2)[0]
    assert G.LAST_RUN["mode"] == "pool" and G.LAST_RUN["startup"] == 0.0
    assert sorted(G.LAST_RUN["pids"]) == sorted(pool.pids())
    np.testing.assert_array_equal(got, _reference(V, F, src))
    assert P.start_pool_soon(2) is None and P.start_pool_soon(1) is None
    P.shutdown_workers()
