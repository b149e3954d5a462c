"""Straightest geodesics through a vertex (Polthier & Schmies 2006): when a shot ray counts as
arriving at a vertex, and the way it leaves it, at half the vertex's total angle from the way it
came. Vectorised (:func:`through_vertex`) and for one ray in Python floats
(:func:`leave_vertex_scalar`), performing the same floating-point operations in the same order."""

from __future__ import annotations

import numpy as np

from ..mesh.tables import CornerTable

# a shot ray whose exit point is within this fraction of its edge from an end passes through that
# vertex: the edge test already grants 1e-9 of slack past the ends (the exit edge is rounding's
# choice there, not geometry's), rays through a vertex miss it by ~1e-13 of an edge after a hundred
# triangles, and snapping onto it moves the ray by at most 1e-9 of an edge
VERTEX_T = 1e-9


# ... when it arrives there: the way back lies in the exit face's corner at that vertex (to this
# many radians of rounding); a ray that only clips the corner (entering and leaving the face a
# hair from the vertex, already past it) crosses the edge as anywhere else
VERTEX_A = 1e-9


def half_angles(ct: CornerTable) -> np.ndarray:
    """(M,) half the total angle around every vertex (cached on the table)."""
    half = getattr(ct, "_half_angle", None)
    if half is None:
        half = ct._half_angle = 0.5 * np.bincount(ct.p, weights=ct.angle, minlength=ct.n_vertices)
    return half


def back_angle(ct: CornerTable, c_in: np.ndarray, d: np.ndarray) -> np.ndarray:
    """(k,) the angle of the way back, -d (k, 3), in the plane of corners ``c_in`` (k,), from their
    edge p->a towards p->b (in [0, angle] when it lies in the corner)."""
    E1, E2 = ct.e1[c_in], ct.e2[c_in]
    return np.arctan2(-(d * E2).sum(1), -(d * E1).sum(1))


def through_vertex(
    ct: CornerTable, c_in: np.ndarray, al: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rays (k,) arriving at the vertex of corners ``c_in`` (k,) through those corners, the way back
    at angle ``al`` (k,) in them (:func:`back_angle`), continued as straightest geodesics (Polthier
    & Schmies 2006): they leave at half the vertex's total angle Theta from the way they came, on
    either side (straight on at a flat vertex). Returns the outgoing (corner (k,), phi (k,),
    direction (k, 3)) at the vertex, the angle phi inside the corner from its edge p->a. Interior
    vertices only (a closed fan). :func:`leave_vertex_scalar` repeats these operations in Python
    floats."""
    th = ct.angle[c_in]
    # rounding may put the way back a hair outside the corner
    al = np.where(al < 0, 0.0, np.where(al > th, th, al))
    w = ct.p[c_in]
    turn = half_angles(ct)[w] + al  # counter-clockwise from c_in's edge p->a
    c = c_in.copy()
    steps = np.zeros(len(c), dtype=np.int64)
    cap = ct.valence[w]
    for _ in range(int(cap.max(initial=0))):
        walk = (turn > ct.angle[c]) & (steps < cap)
        if not walk.any():
            break
        turn = np.where(walk, turn - ct.angle[c], turn)
        c = np.where(walk, ct.succ[c], c)
        steps += walk
    return c, turn, np.cos(turn)[:, None] * ct.e1[c] + np.sin(turn)[:, None] * ct.e2[c]


def arrival_scalar(ct: CornerTable, c: int, d0: float, d1: float, d2: float) -> tuple[float, float, bool]:
    """:func:`back_angle` for one ray heading (d0, d1, d2) at corner ``c``'s vertex: (the angle it
    arrives at in the corner, the corner's angle, whether it arrives inside the corner)."""
    E1, E2 = ct.e1[c].tolist(), ct.e2[c].tolist()
    al = float(
        np.arctan2(
            -(0.0 + d0 * E2[0] + d1 * E2[1] + d2 * E2[2]),
            -(0.0 + d0 * E1[0] + d1 * E1[1] + d2 * E1[2]),
        )
    )
    th = float(ct.angle[c])
    return al, th, al >= -VERTEX_A and al <= th + VERTEX_A


def leave_vertex_scalar(ct: CornerTable, c: int, wv: int, al: float, th: float):
    """:func:`through_vertex` for one ray arriving at vertex ``wv`` in corner ``c`` at angle ``al``
    (of the corner's ``th``): (the corner it leaves through, its direction d0, d1, d2)."""
    al = 0.0 if al < 0 else th if al > th else al
    turn = float(half_angles(ct)[wv]) + al
    for _ in range(int(ct.valence[wv])):
        th = float(ct.angle[c])
        if not turn > th:
            break
        turn -= th
        c = int(ct.succ[c])
    E1, E2 = ct.e1[c].tolist(), ct.e2[c].tolist()
    cs, sn = float(np.cos(turn)), float(np.sin(turn))
    return c, cs * E1[0] + sn * E2[0], cs * E1[1] + sn * E2[1], cs * E1[2] + sn * E2[2]
