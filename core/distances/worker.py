"""A worker process of :class:`core.distances.pool.WorkerPool` (a fresh interpreter, never forked).

Started as ``python -c <boot> <paths>``: the boot code puts the given paths (the folder holding
this ``core`` package, the folder holding pygeodesic, then the parent's ``sys.path``) first and
calls :func:`main`. Protocol on the binary stdin/stdout pipes, one pickle per message:
parent -> worker ``(job_id, vertices, faces, source, max_distance)`` or ``None`` (quit); worker ->
parent ``("ready", pid)`` once, then ``(job_id, "ok", distances)`` or ``(job_id, "error", text)``.
A ``source`` that is a pair ``(source, target)`` asks for the geodesic path between them instead
(``"ok"`` with ``(length, points)``, :meth:`~core.distances.geodesic.GeodesicSolver.path`).
``vertices`` and ``faces`` are None for "the mesh of your previous task" (sent once per worker and
call, not per corner: the worker keeps its solver).
"""

from __future__ import annotations

import os
import pickle
import sys


def main() -> None:
    inp, out = sys.stdin.buffer, sys.stdout.buffer
    sys.stdout = sys.stderr  # a stray print must not corrupt the protocol
    from core.distances.geodesic import (
        GeodesicSolver,  # imports numpy and pygeodesic once, up front
        load_pygeodesic,
    )

    load_pygeodesic()
    pickle.dump(("ready", os.getpid()), out, protocol=pickle.HIGHEST_PROTOCOL)
    out.flush()
    solver = None
    while True:
        try:
            msg = pickle.load(inp)
        except EOFError:
            return
        if msg is None:
            return
        job, vertices, faces, source, max_distance = msg
        try:
            if vertices is not None:
                solver = None  # a failed build must not leave the last mesh's
                solver = GeodesicSolver(vertices, faces)
            elif solver is None:
                raise RuntimeError("a task without a mesh came first")
            if isinstance(source, tuple):  # (source, target): the geodesic path between them
                reply = (job, "ok", solver.path(*source))
            else:
                reply = (job, "ok", solver.distances(source, max_distance))
        except Exception as exc:  # reported to the parent, which raises it
            reply = (job, "error", f"{type(exc).__name__}: {exc}")
        pickle.dump(reply, out, protocol=pickle.HIGHEST_PROTOCOL)
        out.flush()
