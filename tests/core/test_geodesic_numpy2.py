"""Bounded exact propagations under NumPy 2: pygeodesic's int32 ``best_source`` overflow.

``geodesicDistances(sources, None, max_distance)`` writes ``best_source()`` of every vertex into an
int32 array; for vertices beyond ``max_distance`` that value is uninitialised memory, fixed for the
life of a process. NumPy 1.x wrapped it silently, NumPy 2.x raises ``OverflowError`` when it is
>= 2**31, so a whole process fails on every bounded propagation or on none. The property is therefore
checked in several fresh processes, each against unbounded propagations of the same sources.
"""

from __future__ import annotations

import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from conftest import ROOT

N_PROCESSES = 8

# One fresh interpreter: bounded and unbounded fields from the same sources on two meshes.
CHILD = r"""
import json, sys
sys.path.insert(0, sys.argv[1])
import numpy as np
from core.mesh import shapes
from core.distances.geodesic import GeodesicSolver, WideIndexNumpy, load_pygeodesic

out = {"numpy": np.__version__, "cases": []}
geo = load_pygeodesic()
out["shim"] = isinstance(geo.numpy, WideIndexNumpy)
for name, (V, F) in (("icosphere(4)", shapes.icosphere(4)), ("jittered grid", shapes.grid(41, jitter=0.3))):
    solver = GeodesicSolver(V, F)
    for source, radius in ((0, 0.15), (len(V) // 3, 0.4), (len(V) // 2, 0.25)):
        full = solver.distances(source)                  # reaches every vertex: nothing uninitialised
        try:
            bounded = solver.distances(source, radius)
            err = None
        except Exception as ex:                          # the defect: OverflowError
            bounded, err = None, f"{type(ex).__name__}: {ex}"
        case = {"mesh": name, "source": source, "radius": radius, "error": err}
        if bounded is not None:
            fin = np.isfinite(bounded)
            case.update(
                n_within=int((full <= radius).sum()), n_within_reached=int((fin & (full <= radius)).sum()),
                n_reached=int(fin.sum()), n_total=len(V),
                max_diff=float(np.max(np.abs(bounded[fin] - full[fin]), initial=0.0)))
        out["cases"].append(case)
raw = geo.PyGeodesicAlgorithmExact(np.ascontiguousarray(V, float), np.ascontiguousarray(F, np.int32))
_, best = raw.geodesicDistances(np.array([0], dtype=np.int32), None, 0.05)
out["best_source_dtype"] = str(np.asarray(best).dtype)
print(json.dumps(out))
"""


def _run_child(_):
    r = subprocess.run([sys.executable, "-c", CHILD, str(ROOT)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_bounded_propagations_equal_unbounded_in_fresh_processes():
    with ThreadPoolExecutor(2) as pool:
        runs = list(pool.map(_run_child, range(N_PROCESSES)))
    assert all(r["numpy"] == np.__version__ for r in runs)
    for i, r in enumerate(runs):
        assert r["shim"], f"process {i}: pygeodesic's numpy is not the wide-index shim"
        # the array that held the garbage is wide enough for any unsigned value
        assert r["best_source_dtype"] == "int64", r
        for c in r["cases"]:
            where = f"process {i}, {c['mesh']}, source {c['source']}, max_distance {c['radius']}"
            assert c["error"] is None, f"{where}: {c['error']}"
            # every vertex within the bound is reached, with the unbounded distance; the bound does cut
            assert c["n_within"] > 10 and c["n_within_reached"] == c["n_within"], (where, c)
            assert c["n_reached"] < c["n_total"], (where, c)
            assert c["max_diff"] <= 1e-12, (where, c)
