"""The inside test's passes on one region share their log map (classify_inside's ``log_maps``): the
untraced then the traced pass give what each gives alone, with the gradient polygons computed once
per tangent mode."""

from __future__ import annotations

import numpy as np

import core
from core.inside import classify as C
from core.mesh.shapes import icosphere


def _same(a: C.InsideSet, b: C.InsideSet) -> None:
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.gradient, b.gradient)
    np.testing.assert_array_equal(a.winding, b.winding)
    np.testing.assert_array_equal(a.disagree, b.disagree)
    assert a.orientation == b.orientation and (a.sides is None) == (b.sides is None)


def test_the_traced_pass_after_the_untraced_one_is_the_traced_pass_alone(monkeypatch):
    V, F = icosphere(4)
    corners = core.geodesic_polygon(V, F, int(np.argmax(V[:, 2])), 0.6, 5, snap=True)
    local = core.SurfacePolygon(V, F, corners, workers=1).local
    alone = {
        (t, trace): C.classify_inside(local, t, trace=trace)
        for t in ("project", "flatten")
        for trace in (0, 1)
    }
    calls = []
    real = C.first_segments
    monkeypatch.setattr(C, "first_segments", lambda *a: calls.append(1) or real(*a))
    maps: dict = {}
    for t in ("project", "flatten"):
        _same(C.classify_inside(local, t, trace=False, log_maps=maps), alone[t, 0])
        _same(C.classify_inside(local, t, trace=True, log_maps=maps), alone[t, 1])
    assert len(calls) == 2  # one log map per tangent mode
    assert not np.array_equal(alone["project", 1].gradient, alone["flatten", 1].gradient)
