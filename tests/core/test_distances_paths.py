"""Exact geodesic paths on the worker pool (core.distances.geodesic.path_jobs): the same paths as
this process traces, run in the pool's processes when it runs, and traced here when a worker dies;
the polygon's traced sides the same either way."""

from __future__ import annotations

import os
import signal

import numpy as np
import pytest

import core
from core.distances import geodesic as G
from core.distances import pool as P
from core.mesh import shapes

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs POSIX signals to kill a worker")


def _strips():
    """Path jobs on two wavy sheets (two meshes, four (source, target) pairs)."""
    jobs = []
    for n, amp in ((25, 0.1), (31, 0.2)):
        V, F = shapes.grid(n, 2.0)
        V[:, 2] = amp * np.sin(5 * V[:, 0]) * np.cos(4 * V[:, 1])
        jobs += [(V, F, 0, len(V) - 1), (V, F, n - 1, len(V) - n)]
    return jobs


def _reference(jobs):
    return [G.GeodesicSolver(V, F).path(s, t) for V, F, s, t in jobs]


def test_paths_on_the_running_pool_are_this_process_paths():
    jobs = _strips()
    ref = _reference(jobs)
    assert G.path_jobs(jobs, workers=1) is not None and G.LAST_PATHS["mode"] == "serial"
    P.worker_pool(2)  # running: the paths go there
    got = G.path_jobs(jobs, workers=2)
    assert G.LAST_PATHS["mode"] == "pool" and os.getpid() not in G.LAST_PATHS["pids"]
    for (length, pts), (rl, rp) in zip(got, ref):
        assert length == rl
        np.testing.assert_array_equal(pts, rp)


def test_paths_start_no_pool():
    """No pool runs: the paths are traced here and none is started for them."""
    P.shutdown_workers()
    got = G.path_jobs(_strips(), workers=2)
    assert G.LAST_PATHS["mode"] == "serial" and P.running_pool() is None
    assert len(got) == 4


def test_a_dead_worker_makes_the_paths_run_here_with_the_same_result():
    jobs = _strips()
    ref = _reference(jobs)
    dead = P.worker_pool(2).pids()[0]
    os.kill(dead, signal.SIGKILL)
    got = G.path_jobs(jobs, workers=2)
    assert G.LAST_PATHS["mode"] == "serial"
    for (length, pts), (rl, rp) in zip(got, ref):
        assert length == rl
        np.testing.assert_array_equal(pts, rp)
    # the next propagation gets a fresh pool
    V, F = jobs[0][:2]
    G.distance_jobs([(V, F, [0, 5], np.inf)], workers=2)
    assert G.LAST_RUN["mode"] == "pool" and dead not in G.LAST_RUN["pids"]


def test_a_polygon_s_sides_traced_on_the_pool_are_the_ones_traced_here():
    V, F = shapes.icosphere(4)
    corners = core.geodesic_polygon(V, F, int(np.argmax(V[:, 2])), 0.5, 5, snap=True)
    one = core.SurfacePolygon(V, F, corners, workers=1)
    P.worker_pool(2)
    two = core.SurfacePolygon(V, F, corners, workers=2)
    assert G.LAST_PATHS["mode"] == "pool"
    for a, b in zip(one.sides, two.sides):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(one.inside, two.inside)
    np.testing.assert_array_equal(one.coordinates().weights, two.coordinates().weights)
