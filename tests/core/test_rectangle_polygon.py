"""A rectangle placed together with its coordinates (``Placer.rectangle_polygon``, what Place Decal's
redo runs): the corner propagations of the coordinates measure the solve's last sides, instead of
one more round of side propagations.

References the code under test did not produce: the reference path (``Placer.rectangle``, whose
every measurement is a round of side propagations, then a separate ``SurfacePolygon`` on its
corners) and pygeodesic's own exact path lengths between the corners inserted by a plain
1-to-3 split of the whole mesh (``references.insert_plainly``).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from references import insert_plainly, plain_side_lengths

import core
import core.corners.rectangle_solve as rectangle_solve
from core.corners.surface_point import closest_points
from core.mesh import shapes


def _plain_lengths(V, F, pts):
    """pygeodesic's exact path lengths between consecutive points, inserted into the whole mesh by
    :func:`references.insert_plainly`; each propagation is bounded by 1.25 times its side's chord
    (a side not reached within it is infinite: no pass)."""
    from core.distances.geodesic import load_pygeodesic

    X, FF, idx = insert_plainly(V, F, pts)
    alg = load_pygeodesic().PyGeodesicAlgorithmExact(X, FF.astype(np.int32))
    n = len(idx)
    out = []
    for k in range(n):
        bound = 1.25 * np.linalg.norm(X[idx[(k + 1) % n]] - X[idx[k]])
        d, _ = alg.geodesicDistances(np.array([idx[k]], dtype=np.int32), None, bound)
        g = float(d[idx[(k + 1) % n]])
        out.append(g if g < 1e99 else np.inf)
    return np.array(out)


def _assert_exact_sides(V, F, pol, target, what=None):
    """The sides of ``pol``'s corners (pygeodesic on the whole mesh, :func:`_plain_lengths`) are
    ``target`` (4,) to SIDE_RTOL relative, plus the moves of corners that the insertion put onto an
    edge (the solve allows for them: the sides are exact between the inserted points)."""
    from core.corners.rectangle import SIDE_RTOL

    L = _plain_lengths(V, F, pol.corner_points)
    moved = np.zeros(4) if pol.inserted is None else np.asarray(pol.inserted.moved, dtype=float)
    allow = SIDE_RTOL * target + moved + np.roll(moved, -1)
    assert (np.abs(L - target) <= allow).all(), (what, (L - target) / target)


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
    requested exact sides (pygeodesic, to SIDE_RTOL) and the reference path's corners."""
    monkeypatch.setattr(rectangle_solve, "lands_within", lambda miss, before: True)
    V, F, c = _sheet()
    for _, w, hgt, rot in STEPS[:3]:
        pl = core.Placer(V, F)
        pol = pl.rectangle_polygon(c, w, hgt, rot, ring_depth=2)
        # tried after the first measurement, which misses by ~1e-3: the step from there misses too
        assert pl.info["fuse_tried"] and not pl.info["fused"]
        ref = core.Placer(V, F).rectangle(c, w, hgt, rot)
        X = np.array([q.position(V, F) for q in pol.corner_points])
        Y = np.array([q.position(V, F) for q in ref])
        np.testing.assert_allclose(X, Y, atol=1e-9 * w)
        _assert_exact_sides(V, F, pol, np.array([w, hgt, w, hgt]))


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


def _wavy_sheet():
    """The bench's wavy sheet (z = 0.12 sin 5x cos 4y on [-1, 1]^2), on a coarser grid, and the
    bench's decal: (V, F, centre, width, height)."""
    V, F = shapes.grid(201)
    V[:, 2] = 0.12 * np.sin(5 * V[:, 0]) * np.cos(4 * V[:, 1])
    c = closest_points(V, F, [[0.05, -0.03, 0.3]]).points()[0]
    return V, F, c, 0.34, 0.24


def _spot():
    """Spot, a real mesh coarse for the decal (about eight edges across it): (V, F, centre, width, height)."""
    from conftest import _load, triangles

    V, faces = _load("spot.obj")
    diag = float(np.linalg.norm(V.max(0) - V.min(0)))
    return V, triangles(faces), core.SurfacePoint(2997, np.array([0.3, 0.3, 0.4])), 0.12 * diag, 0.08 * diag


#: a redo panel's steps as (kind, width scale, rotation, offset in widths): the first placement, slider
#: drags of the width, the angle and the offset, then a width step with the placer's memory dropped
KINDS = [
    ("first", 1.0, 0.2, 0.0),
    ("width", 1.03, 0.2, 0.0),
    ("width", 1.06, 0.2, 0.0),
    ("rotation", 1.06, 0.25, 0.0),
    ("rotation", 1.06, 0.3, 0.0),
    ("offset", 1.06, 0.3, 0.03),
    ("offset", 1.06, 0.3, 0.06),
    ("cold", 1.09, 0.3, 0.06),
]
SURFACES = {"wavy sheet": _wavy_sheet, "spot": _spot}


@functools.lru_cache(maxsize=None)
def _redo_run(surface: str):
    """(V, F, [(kind, requested sides (4,), SurfacePolygon, Placer.info)]) of :data:`KINDS` through
    one Placer on ``surface``, each placed with its coordinates as Place Decal's redo does."""
    V, F, c, w, hgt = SURFACES[surface]()
    pl = core.Placer(V, F)
    out = []
    for kind, s, rot, off in KINDS:
        if kind == "cold":
            pl.solver.last = pl.solver.before_last = None
        center = pl.shoot(c, [rot], [off * w])[0] if off else c
        pol = pl.rectangle_polygon(center, s * w, hgt, rot, ring_depth=2)
        out.append((kind, np.array([s * w, hgt, s * w, hgt]), pol, dict(pl.info)))
    return V, F, out


@pytest.mark.parametrize("surface", list(SURFACES))
def test_every_redo_step_has_sides_within_side_rtol_of_whole_mesh_geodesics(surface):
    """Width, angle and offset steps and a cold solve, on the bench's wavy sheet and on spot: the
    accepted corners' sides, measured again by pygeodesic on the whole mesh with the corners inserted
    here by a plain split, are the requested lengths to SIDE_RTOL relative (a corner the insertion
    moved onto an edge may add its move, as the solve allows for it). Most were accepted by the
    coordinates' own propagations."""
    V, F, out = _redo_run(surface)
    for kind, target, pol, info in out:
        _assert_exact_sides(V, F, pol, target, (kind, info))
    assert sum(info["fused"] for *_, info in out) >= len(out) // 2, [info for *_, info in out]


@pytest.mark.parametrize("surface", list(SURFACES))
def test_no_redo_step_builds_its_coordinates_twice(surface):
    """The coordinates' propagations measure a solve's last corners only where a Newton step is
    predicted to land within the tolerance (one that misses costs the whole polygon, built again
    for the corners solved on): every polygon built to measure a step is accepted."""
    _, _, out = _redo_run(surface)
    assert all(info["fused"] == info["fuse_tried"] for *_, info in out), [info for *_, info in out]


def test_a_warm_redo_step_on_the_wavy_sheet_takes_two_or_three_rounds_of_side_propagations():
    """Near the last solution a Newton step's corners can jump (a geodesic that sweeps over a vertex
    turns by its angle defect); shot again and corrected before they are measured, a warm step on
    the wavy sheet is measured at most three times by side propagations and mostly twice, then by
    the coordinates' own."""
    _, _, out = _redo_run("wavy sheet")
    warm = [info for kind, _, _, info in out if kind in ("width", "rotation", "offset")]
    assert all(info["warm"] for info in warm)
    rounds = [info["iterations"] for info in warm]
    assert max(rounds) <= 3 and sum(r == 2 for r in rounds) >= 4, rounds
