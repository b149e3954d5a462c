"""What the bench's retry count reads: ``SurfacePolygon.propagated`` records every corner
propagation the region growth ran, retries included.

The reference is a count of the propagations handed to the distance solver, taken here by wrapping
it (the growth does not count them for us).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import meshes_dir

import core
import core.region.growth as growth
import core.region.lens as lens
from bench import polygons


def _counted(monkeypatch):
    """(list of the faces of every propagation handed to the solver, from now on)."""
    seen: list[int] = []
    jobs, fields = growth.distance_jobs, lens.distance_fields

    def count_jobs(batch, *args, **kwargs):
        for _, faces, sources, _ in batch:
            seen.extend([len(faces)] * len(np.atleast_1d(sources)))
        return jobs(batch, *args, **kwargs)

    def count_fields(vertices, faces, sources, *args, **kwargs):
        seen.extend([len(faces)] * len(np.atleast_1d(sources)))
        return fields(vertices, faces, sources, *args, **kwargs)

    monkeypatch.setattr(growth, "distance_jobs", count_jobs)
    monkeypatch.setattr(lens, "distance_fields", count_fields)
    return seen


@pytest.mark.parametrize(
    "how",
    [("sqrt_area", 0.08, "octagon"), ("sqrt_area", 0.10, "octagon")],
    ids=["one round", "with retries"],
)
def test_every_corner_propagation_is_recorded_retries_included(monkeypatch, how):
    meshes_dir()  # skips (or fails under CI) without the shared meshes
    V, F = polygons.load("stanford-bunny.obj")
    corners = polygons.make_corners(V, F, how)
    seen = _counted(monkeypatch)
    pol = core.SurfacePolygon(V, F, corners, workers=1)
    assert pol.propagated == seen
    assert len(pol.propagated) >= len(corners)


def test_the_fallback_regions_propagations_are_recorded_too(monkeypatch):
    V, F = polygons.load("icosphere3")
    corners = core.geodesic_polygon(V, F, 0, 0.5, 5, snap=True)
    seen = _counted(monkeypatch)
    pol = core.SurfacePolygon(V, F, corners, workers=1, _certified=False)
    assert pol.region_kind in ("core", "lens")
    assert pol.propagated == seen and len(seen) >= len(corners)
