"""A rectangle placed together with its coordinates (``Placer.rectangle_polygon``, what Place Decal's
redo runs): the corner propagations of the coordinates measure the solve's last sides, instead of
one more round of side propagations.

References the code under test did not produce: the reference path (``Placer.rectangle``, whose
every measurement is a round of side propagations, then a separate ``SurfacePolygon`` on its
corners) and pygeodesic's own exact path lengths between the corners inserted by a plain
1-to-3 split of the whole mesh (``references.insert_plainly``).
"""

from __future__ import annotations

import numpy as np
import pytest
from references import plain_side_lengths

import core
import core.corners.rectangle_solve as rectangle_solve
from core.corners.surface_point import closest_points
from core.mesh import shapes


def _sheet():
    V, F = shapes.height_field("paraboloid", 81)
    c = closest_points(V, F, [[0.11, -0.07, 1.0]]).points()[0]
    return V, F, c


#: a redo panel's steps: the first placement, then size, angle and offset tweaks (slider drags)
STEPS = [
    (0.0, 0.50, 0.30, 0.40),
    (0.0, 0.51, 0.30, 0.40),
    (0.0, 0.52, 0.30, 0.40),
    (0.0, 0.52, 0.30, 0.45),
    (0.0, 0.52, 0.30, 0.50),
    (0.01, 0.52, 0.30, 0.50),
    (0.02, 0.52, 0.30, 0.50),
]


def _redo_steps(pl, V, F, c, fast: bool):
    """[(corners, coordinates, info)] of STEPS through one Placer, by the fast path or the reference."""
    out = []
    for off, w, hgt, rot in STEPS:
        center = pl.shoot(c, [rot], [off])[0] if off else c
        if fast:
            pol = pl.rectangle_polygon(center, w, hgt, rot, ring_depth=2)
            pts = pol.corner_points
        else:
            pts = pl.rectangle(center, w, hgt, rot)
            pol = core.SurfacePolygon(V, F, pts, workers=1, ring_depth=2)
        out.append((pts, pol.coordinates(outer_ring=2), dict(pl.info)))
    return out


def test_rectangle_with_its_coordinates_gives_the_reference_corners_and_coordinates():
    """Every redo step by the fast path has the reference path's corners (to 1e-9 of the decal's
    size) and coordinates (to 1e-9) on the same vertices, its sides are pygeodesic's requested
    lengths (to 1e-8), and the warm steps did take the fast path (their last measurement was the
    coordinates' own), all but one at most."""
    V, F, c = _sheet()
    fast = _redo_steps(core.Placer(V, F), V, F, c, fast=True)
    ref = _redo_steps(core.Placer(V, F), V, F, c, fast=False)
    for (_, w, hgt, _), (pf, cf, _), (pr, cr, _) in zip(STEPS, fast, ref):
        X = np.array([q.position(V, F) for q in pf])
        Y = np.array([q.position(V, F) for q in pr])
        np.testing.assert_allclose(X, Y, atol=1e-9 * w)
        np.testing.assert_array_equal(cf.vertices, cr.vertices)
        np.testing.assert_allclose(cf.weights, cr.weights, atol=1e-9)
        np.testing.assert_allclose(cf.ring.weights, cr.ring.weights, atol=1e-9)
        np.testing.assert_allclose(plain_side_lengths(V, F, pf), [w, hgt, w, hgt], rtol=1e-8)
    # a warm step's first measurement misses by ~1e-4, its second by ~1e-7: the coordinates measure
    # the third (a step whose second lands just above the threshold may measure it by sides)
    fused = [info["fused"] for _, _, info in fast[1:]]
    assert sum(fused) >= len(fused) - 1, fused


def test_a_last_measurement_by_the_coordinates_that_misses_is_solved_on(monkeypatch):
    """Where the coordinates' corner distances are tried too early (any miss lets them measure), the
    sides they measure miss, so the solve goes on by side propagations: the rectangle still has the
    requested exact sides (pygeodesic, to 1e-8) and the reference path's corners."""
    monkeypatch.setattr(rectangle_solve, "FUSE_MISS", np.inf)
    V, F, c = _sheet()
    for _, w, hgt, rot in STEPS[:3]:
        pl = core.Placer(V, F)
        pol = pl.rectangle_polygon(c, w, hgt, rot, ring_depth=2)
        assert not pl.info["fused"]  # tried after the first measurement, which misses by ~1e-3
        ref = core.Placer(V, F).rectangle(c, w, hgt, rot)
        X = np.array([q.position(V, F) for q in pol.corner_points])
        Y = np.array([q.position(V, F) for q in ref])
        np.testing.assert_allclose(X, Y, atol=1e-9 * w)
        np.testing.assert_allclose(plain_side_lengths(V, F, pol.corner_points), [w, hgt, w, hgt], rtol=1e-8)


@pytest.mark.parametrize("sides", [3, 6])
def test_a_regular_polygon_on_the_placer_has_the_coordinates_of_a_fresh_surface_polygon(sides):
    """``Placer.polygon`` (what Place Decal uses for a regular polygon) is SurfacePolygon on the
    placer's mesh: the same coordinates."""
    V, F, c = _sheet()
    pl = core.Placer(V, F)
    a = 0.3 + 2 * np.pi * np.arange(sides) / sides
    pts = pl.shoot(c, a, np.full(sides, 0.3))
    got = pl.polygon(pts, ring_depth=2).coordinates(outer_ring=2)
    want = core.surface_coordinates(V, F, pts, workers=1, outer_ring=2)
    np.testing.assert_array_equal(got.vertices, want.vertices)
    np.testing.assert_allclose(got.weights, want.weights, atol=1e-12)
