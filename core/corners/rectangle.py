"""The geodesic rectangle's solve: the four distances along two diagonals through the centre and
their opening angle alpha, such that the exact geodesic sides have the requested lengths.

Corner k lies at angle rotation + base_k + sign_k alpha from the reference direction, at distance
r_k along the geodesic. The residual is (the 4 sides - their targets, r0 + r2 - r1 - r3): zero for
a rectangle whose diagonals are equally long and cross at the centre.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import PolygonError
from .frame import CenterFrame, directions, shoot_from
from .side_lengths import measure_sides
from .surface_point import SurfacePoint

#: relative tolerance on the rectangle's side lengths
SIDE_RTOL = 1e-10
#: accepted when the iteration stalls above SIDE_RTOL: a corner within 1e-4 rad of an edge is moved
#: onto it when inserted (:data:`~core.corners.surface_point.SPLIT_MIN_ANGLE`), which perturbs the measured
#: sides by up to ~1e-8 relative
SIDE_RTOL_STALLED = 1e-7
MAX_ITER = 40
#: after a measurement that misses by at most this, the next corners may be measured by the
#: coordinates' own corner propagations instead of a round of side propagations, when a Newton step
#: from there is predicted to land within :data:`SIDE_RTOL` (:func:`lands_within`); where it does
#: not, the side propagations measure them as before
FUSE_MISS = 5e-7
#: how far beyond the requested sides (relative) a warm start's first measurement propagates: a
#: warm start lands within about 1e-3 of them (its first miss), and a side not reached within this
#: is extended and measured again, so the margin only sets how much is propagated
WARM_MARGIN = 0.01
#: angle step (radians) of the finite difference for d x_k / d theta_k (the exp map is smooth in
#: the angle between the rays' vertex crossings; 1e-7 rad moves a corner 1e-7 of its distance)
ANGLE_STEP = 1e-7
#: most times a Newton step's corners are shot again and the step corrected (:func:`landing_corrected`)
LANDING_ROUNDS = 3


def first_variation(tangents: dict, dr: np.ndarray, dth: np.ndarray, sign: np.ndarray) -> np.ndarray | None:
    """(5, 5) Jacobian of the rectangle's residual (4 sides - targets, r0 + r2 - r1 - r3) in
    (r0..r3, alpha), from the first variation of length: side k between corners k and j = k+1
    changes by -u_kj . dx_k - u_jk . dx_j (u: unit directions of the side at its ends, ``tangents``
    from :func:`measure_sides`); dx_k = dr[k] d r_k + dth[k] sign[k] d alpha. None where a tangent
    is missing or not finite (Broyden's update is used then)."""
    J = np.zeros((5, 5))
    for k in range(4):
        j = (k + 1) % 4
        ukj, ujk = tangents.get((k, j)), tangents.get((j, k))
        if ukj is None or ujk is None or not (np.isfinite(ukj).all() and np.isfinite(ujk).all()):
            return None
        J[k, k] = -ukj @ dr[k]
        J[k, j] = -ujk @ dr[j]
        J[k, 4] = -(ukj @ dth[k]) * sign[k] - (ujk @ dth[j]) * sign[j]
    J[4, :4] = [1.0, -1.0, 1.0, -1.0]
    return J if np.isfinite(J).all() else None


#: corner k lies at angle rotation + BASE[k] + SIGN[k] alpha
SIGN = np.array([1, -1, 1, -1])
BASE = np.array([np.pi, 0.0, 0.0, np.pi])


def corner_angles(rotation: float, alpha: float) -> np.ndarray:
    """(4,) the corners' angles (radians) in the centre's tangent plane."""
    return rotation + BASE + SIGN * alpha


def planar_start(w: float, hgt: float) -> np.ndarray:
    """(5,) the plane's solution (r0..r3, alpha): half the diagonal, the diagonal's angle."""
    return np.r_[np.full(4, np.hypot(w, hgt) / 2), np.arctan2(hgt, w)]


def planar_residual(x: np.ndarray, rotation: float, target: np.ndarray) -> np.ndarray:
    """(5,) the residual of ``x`` (r0..r3, alpha) in the plane, for the sides ``target`` (4,)."""
    r, a = x[:4], corner_angles(rotation, x[4])
    p = r[:, None] * np.stack([np.cos(a), np.sin(a)], 1)
    d = np.linalg.norm(np.roll(p, -1, 0) - p, axis=1)
    return np.r_[d - target, r[0] + r[2] - r[1] - r[3]]


def planar_jacobian(x: np.ndarray, rotation: float, target: np.ndarray) -> np.ndarray:
    """(5, 5) finite-difference Jacobian of :func:`planar_residual`: Broyden's first guess."""
    J = np.zeros((5, 5))
    f0 = planar_residual(x, rotation, target)
    eps = 1e-7 * max(x[:4].max(), 1e-300)
    for k in range(5):
        dx = np.zeros(5)
        dx[k] = eps if k < 4 else 1e-7
        J[:, k] = (planar_residual(x + dx, rotation, target) - f0) / dx[k]
    return J


@dataclass
class Measurement:
    """One evaluation of the residual on the surface: the corners shot for ``x`` and their exact sides."""

    pts: list[SurfacePoint]  # the corners, as points of the input
    sides: np.ndarray  # (4,) exact geodesic side lengths
    residual: np.ndarray  # (5,)
    miss: float  # the largest relative miss, sides and diagonals
    converged: bool
    dr: np.ndarray  # (4, 3) d x_k / d r_k
    dth: np.ndarray  # (4, 3) d x_k / d theta_k
    tangents: dict  # the sides' directions at their ends (see measure_sides)
    ends: np.ndarray  # (4, 3) the corners' positions (region-local coordinates of the frame)


def measure(
    fr: CenterFrame,
    x: np.ndarray,
    rotation: float,
    target: np.ndarray,
    last: Measurement | None,
    workers,
    warm: bool = False,
) -> Measurement:
    """Shoot the corners of ``x`` from the centre, measure the exact sides (propagating a little
    beyond ``last``'s lengths when there is one, :data:`WARM_MARGIN` beyond the targets for a
    ``warm`` start's first measurement) and judge convergence."""
    r, ang = x[:4], corner_angles(rotation, x[4])
    pts, loc, end = shoot_from(fr, ang, r)
    dr = fr.last_directions.copy()
    c_eps, p_eps = directions(fr, ang + ANGLE_STEP)
    dth = (fr.shooter.shoot(c_eps, p_eps, r, fr.ct)[0] - end) / ANGLE_STEP
    moved = np.zeros(4)
    tangents: dict = {}
    if last is None and warm:
        # started from the last solve: the sides are close to the request, so propagate only a little
        # beyond it (a side not reached there is extended, as any other)
        d = measure_sides(
            fr,
            loc,
            end,
            target,
            margin=WARM_MARGIN,
            workers=workers,
            first=False,
            moved=moved,
            tangents=tangents,
        )
    elif last is None:
        # no side is longer than the way through the centre: a bound that always holds
        r1 = np.roll(r, -1)
        est = np.sqrt(np.maximum(r * r + r1 * r1 - 2 * r * r1 * np.cos(np.roll(ang, -1) - ang), 0.0))
        d = measure_sides(
            fr, loc, end, np.maximum(est, target), workers=workers, moved=moved, tangents=tangents
        )
    else:
        # near the solution a step changes the sides by about the last miss: propagate only a
        # little beyond the last lengths (smaller ellipses; a side not reached is extended)
        d = measure_sides(
            fr,
            loc,
            end,
            np.maximum(last.sides, target),
            margin=min(0.03, max(0.002, 4 * last.miss)),
            workers=workers,
            first=False,
            moved=moved,
            tangents=tangents,
        )
    res, miss, converged = judge(d, r, target, moved)
    return Measurement(pts, d, res, miss, converged, dr, dth, tangents, end.copy())


def lands_within(miss: float, before: float | None) -> bool:
    """Whether the Newton step after a measurement that missed by ``miss`` is predicted to land within
    :data:`SIDE_RTOL`, so that the coordinates' propagations may measure it (:data:`FUSE_MISS`): the
    miss must be at most that, and shrunk by the rate of the step before (``before``: the miss it
    started from) it must be within half the tolerance (the rate is a rough guess, and a last
    measurement that misses costs the whole polygon). A first measurement has no rate: its miss
    alone decides. Where the surface is coarse for the rectangle a step may shrink the miss only a
    hundredfold: there the side propagations measure once more."""
    if miss > FUSE_MISS:
        return False
    return before is None or miss * min(1.0, miss / before) <= 0.5 * SIDE_RTOL


def judge(sides: np.ndarray, r: np.ndarray, target: np.ndarray, moved: np.ndarray) -> tuple:
    """(residual (5,), miss, converged) of measured ``sides`` (4,) for the distances ``r`` (4,)
    along the diagonals, the requested sides ``target`` (4,) and how far each corner was moved
    when inserted, ``moved`` (4,) (see :func:`~core.corners.side_lengths.measure_sides`)."""
    res = np.r_[sides - target, r[0] + r[2] - r[1] - r[3]]
    side_miss = float(np.abs(res[:4] / target).max())
    diagonal_miss = abs(res[4]) / target.max()
    miss = max(side_miss, diagonal_miss)
    # a corner that nearly touches an edge is measured on it (moved <= ~1e-4 of an edge):
    # while it stays that close, no step changes what is measured across the edge, and the
    # sides are as exact as the corners can be inserted (a rectangle on a Blender grid at
    # round sizes puts its corners on the grid lines, up to float32 rounding)
    snap = float(((moved + np.roll(moved, -1)) / target).max())
    converged = miss <= SIDE_RTOL or (
        0 < snap and side_miss <= SIDE_RTOL + snap and diagonal_miss <= SIDE_RTOL
    )
    return res, miss, bool(converged)


def newton_step(
    J: np.ndarray, x: np.ndarray, m: Measurement, last: Measurement | None, step, rotation, target
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The next (Jacobian, step, x) from measurement ``m`` of ``x``: the sides' exact derivatives
    (Newton) where every end direction is known, else Broyden's good update of ``J`` from the
    last measurement and ``step``; the step keeps the corners on their rays and alpha in (0, pi/2)."""
    Ja = first_variation(m.tangents, m.dr, m.dth, SIGN)
    if Ja is not None:
        J = Ja
    elif last is not None:
        dres = m.residual - last.residual
        J = J + np.outer(dres - J @ step, step) / max(step @ step, 1e-300)
    try:
        step = np.linalg.solve(J, -m.residual)
    except np.linalg.LinAlgError:
        J = planar_jacobian(x, rotation, target)
        step = np.linalg.solve(J, -m.residual)
    lim = np.r_[0.5 * x[:4], 0.25]
    step = step * min(1.0, float((lim / np.maximum(np.abs(step), 1e-300)).min()))
    x = x + step
    x[4] = np.clip(x[4], 1e-3, np.pi / 2 - 1e-3)
    return J, step, x


def predicted_residual(m: Measurement, ends: np.ndarray, x: np.ndarray) -> np.ndarray | None:
    """(5,) the residual of ``x`` predicted from measurement ``m`` and where the corners of ``x``
    landed, ``ends`` (4, 3): each side changed by the first variation of length in its ends'
    displacements (see :func:`first_variation`). None where an end direction is missing."""
    pred = m.residual.copy()
    dX = ends - m.ends
    for k in range(4):
        j = (k + 1) % 4
        ukj, ujk = m.tangents.get((k, j)), m.tangents.get((j, k))
        if ukj is None or ujk is None:
            return None
        pred[k] -= ukj @ dX[k] + ujk @ dX[j]
    pred[4] = x[0] + x[2] - x[1] - x[3]
    return pred


def landing_corrected(
    fr: CenterFrame, J: np.ndarray, x: np.ndarray, m: Measurement, rotation: float, target: np.ndarray
) -> np.ndarray:
    """``x`` (a Newton step from measurement ``m``) corrected where its corners land elsewhere than
    the step predicted: on a polyhedral surface a geodesic that sweeps over a vertex turns by the
    vertex's angle defect, so the corners jump by far more than the step's second order. The
    corners are shot again (no propagation), the sides predicted from where they landed
    (:func:`predicted_residual`) and the step corrected with ``J``, up to :data:`LANDING_ROUNDS`
    times. Only the starting point of the next measurement changes: it is measured as any other."""
    for _ in range(LANDING_ROUNDS):
        corner, phi = directions(fr, corner_angles(rotation, x[4]))
        ends, ok, _, _ = fr.shooter.shoot(corner, phi, x[:4], fr.ct)
        pred = predicted_residual(m, ends, x) if ok.all() else None
        if pred is None or np.abs(pred[:4] / target).max() <= 0.1 * SIDE_RTOL:
            break
        try:
            dx = np.linalg.solve(J, -pred)
        except np.linalg.LinAlgError:
            break
        if np.abs(dx[:4]).max() > 1e-3 * x[:4].max():
            break  # not a landing's correction but a step of its own: left to the measurement
        x = x + dx
        x[4] = np.clip(x[4], 1e-3, np.pi / 2 - 1e-3)
    return x


def extrapolate(a: dict, b: dict, p: np.ndarray) -> np.ndarray | None:
    """The solution predicted from the last two solves ``a``, ``b`` (their "x" and parameters "p",
    see ``RectangleSolver.params``) when the request ``p`` continues their change (a slider drag: width,
    height, rotation or offset moving one way): linear in the step, so the first measurement misses
    by the change's second order only. None when it does not."""
    if a["reference"] != b["reference"]:
        return None
    d1 = b["p"] - a["p"]
    d2 = p - b["p"]
    n1, n2 = np.linalg.norm(d1), np.linalg.norm(d2)
    if n1 == 0 or n2 == 0 or d1 @ d2 < 0.999 * n1 * n2:
        return None
    t = n2 / n1
    if t > 3:  # far beyond what was seen: not a prediction
        return None
    x = b["x"] + t * (b["x"] - a["x"])
    return x if np.isfinite(x).all() and (x[:4] > 0).all() else None


def _round_down(x: float, digits: int = 3) -> float:
    """``x`` > 0 rounded down to ``digits`` significant digits (a size that was found, never above)."""
    e = np.floor(np.log10(x)) - (digits - 1)
    return float(np.floor(x / 10.0**e) * 10.0**e)


def grow_by_continuation(solve_at, w: float, hgt: float, failed: PolygonError, max_solves: int = 12):
    """Where the solve from the planar guess fails (a surface that curves strongly at the
    decal's scale: the planar guess is tens of percent off and Broyden wanders), find the
    rectangle by continuation in size: solve a smaller one, then grow it to the requested size
    in steps, each started from the last solution (``solve_at(scale, warm)`` solves the rectangle
    ``scale`` times the size, warm-started or not). If it cannot be grown all the way, the
    error says up to which size a rectangle was found here."""
    solves, s = 0, None
    for s0 in (0.5, 0.25):
        solves += 1
        try:
            solve_at(s0, False)
            s = s0
            break
        except PolygonError:
            continue
    if s is None:
        raise failed
    step = 1.3
    while solves < max_solves:
        nxt = min(1.0, s * step)
        solves += 1
        try:
            pts = solve_at(nxt, True)
        except PolygonError:
            if step < 1.05:
                break
            step = float(np.sqrt(step))
            continue
        s = nxt
        if s >= 1.0:
            return pts
    fw, fh = _round_down(s * w), _round_down(s * hgt)
    raise PolygonError(
        f"a {w:g} x {hgt:g} rectangle with exact geodesic sides was not found around this centre: "
        f"one was found up to {fw:g} x {fh:g} ({100 * s:.0f}% of the size) and not beyond, the "
        f"surface curves too much here (or ends) for a larger one; make the decal at most "
        f"{fw:g} x {fh:g} or move it (the full size: {failed})"
    )
