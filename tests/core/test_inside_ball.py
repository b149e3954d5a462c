"""The geodesic-ball refusal (core.inside.ball.refuse_too_large) with what it reads of the whole mesh
kept across polygons (MeshPieces): the same answers as computed afresh, on every piece of a mesh, and
again after the mesh's arrays changed."""

from __future__ import annotations

import numpy as np
import pytest

import core
from core.corners.surface_point import SurfacePoint
from core.inside.ball import MeshPieces, refuse_too_large
from core.mesh.shapes import icosphere


def two_pieces():
    """(V, F, (ellipsoid vertices, hemisphere vertices)): a prolate ellipsoid (semi-axes 5, 1, 1, area
    ~50) with a hole of one triangle, and beside it a unit hemisphere (a sheet: area ~6.3, its rim
    capped by pi), in one mesh."""
    S, T = icosphere(3)
    E = S * [5.0, 1.0, 1.0]
    B = S + [0.0, 4.0, 0.0]
    V = np.concatenate([E, B])
    top = T[S[T].mean(1)[:, 2] > 0]
    F = np.concatenate([T[1:], top + len(S)])
    return V, F, (np.arange(len(S)), np.unique(top) + len(S))


def extreme(V, ids, d):
    return int(ids[np.argmax(V[ids] @ np.asarray(d, float))])


def outcome(fn):
    """(exception type, message) of ``fn()``, or None when it returns."""
    try:
        fn()
    except core.SurfaceCoordsError as e:
        return type(e), str(e)
    return None


def polygons(V, ids):
    """Corner lists on the mesh of :func:`two_pieces`: the ellipsoid's tips (too large: refused),
    three spread corners on it (pass after reading its area), three on the hemisphere's rim (too
    large for its area, passed after reading the caps of its boundary), corners on both pieces
    (refused)."""
    E, B = ids
    tips = [extreme(V, E, d) for d in ([1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0])]
    spread = [extreme(V, E, d) for d in ([0.02, 1, 0], [0, 0, 1], [-0.02, 1, 0])]
    ball = [extreme(V, B, d) for d in ([1, 0, 0.01], [0, 1, 0.3], [-1, 0, 0.01])]
    mixed = [spread[0], ball[1], ball[2]]
    return [tips, spread, ball, mixed]


def test_kept_mesh_pieces_refuse_exactly_what_a_fresh_refusal_does_in_any_order():
    V, F, ids = two_pieces()
    cases = polygons(V, ids)
    fresh = [outcome(lambda c=c: refuse_too_large(V, F, np.array(c))) for c in cases]
    assert fresh[0] is not None and "too large to be injective" in fresh[0][1]
    assert fresh[1] is None and fresh[2] is None
    assert fresh[3] is not None and "different connected part" in fresh[3][1]
    for order in ([0, 1, 2, 3], [2, 1, 0, 3], [3, 2, 0, 1]):
        kept = MeshPieces()
        for k in order + order:
            got = outcome(lambda c=cases[k], p=kept: refuse_too_large(V, F, np.array(c), pieces=p))
            assert got == fresh[k], f"polygon {k} in order {order}"


def test_kept_mesh_pieces_follow_a_mesh_whose_arrays_changed():
    """The same arrays changed in place (the ellipsoid blown up into a sphere of radius 5: its tips
    now fit), then faces dropped: every answer is the one computed afresh on the mesh as it is."""
    V, F, ids = two_pieces()
    tips = np.array(polygons(V, ids)[0])
    kept = MeshPieces()
    with pytest.raises(core.PolygonError, match="too large to be injective"):
        refuse_too_large(V, F, tips, pieces=kept)
    V[ids[0], 1:] *= 5.0  # in place: the same array object
    assert refuse_too_large(V, F, tips) is None
    assert refuse_too_large(V, F, tips, pieces=kept) is None
    V[ids[0], 1:] /= 5.0
    with pytest.raises(core.PolygonError, match="too large to be injective"):
        refuse_too_large(V, F, tips, pieces=kept)
    # faces gone: the ellipsoid's boundary grows
    F2 = F[len(F) // 8 :]
    ball = np.array(polygons(V, ids)[2])
    assert outcome(lambda: refuse_too_large(V, F2, ball, pieces=kept)) == outcome(
        lambda: refuse_too_large(V, F2, ball)
    )
    # as many faces, one of them now a bridge from the ellipsoid to the hemisphere: one piece
    mixed = np.array(polygons(V, ids)[3])
    assert "different connected part" in outcome(lambda: refuse_too_large(V, F, mixed, pieces=kept))[1]
    F3 = F.copy()
    F3[0] = [ids[0][0], *F[-1][:2]]
    assert outcome(lambda: refuse_too_large(V, F3, mixed, pieces=kept)) == outcome(
        lambda: refuse_too_large(V, F3, mixed)
    )
    bridged = outcome(lambda: refuse_too_large(V, F3, mixed))
    assert bridged is None or "different connected part" not in bridged[1]


def test_a_polygon_with_corners_on_faces_is_refused_from_its_input_mesh_with_or_without_kept_pieces():
    """SurfacePolygon with corners inside faces near the ellipsoid's tips: refused before any
    propagation, the same with a kept MeshPieces (read from the input mesh, not the copy with the
    corners inserted) as without; a small polygon there is accepted both ways."""
    V, F, ids = two_pieces()
    tips = polygons(V, ids)[0]
    fan = [int(np.flatnonzero((F == v).any(1))[0]) for v in tips]
    big = [SurfacePoint(t, (0.6, 0.2, 0.2)) for t in fan]
    kept = MeshPieces()
    for pieces in (None, kept, kept):
        with pytest.raises(core.PolygonError, match="too large to be injective"):
            core.SurfacePolygon(V, F, big, workers=1, pieces=pieces)
    c = extreme(V, ids[1], [0, 0, 1])
    small = core.geodesic_polygon(V, F, c, radius=0.4, n=4)
    a = core.SurfacePolygon(V, F, small, workers=1)
    b = core.SurfacePolygon(V, F, small, workers=1, pieces=kept)
    np.testing.assert_array_equal(a.inside, b.inside)
    np.testing.assert_array_equal(a.coordinates().weights, b.coordinates().weights)
