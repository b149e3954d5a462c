"""The rectangle's solve on the surface (:class:`RectangleSolver`): Newton/Broyden iteration on the
exact sides (:mod:`core.corners.rectangle`) from the plane's solution or the last solve, remembering
the last two solves for the next start (a redo panel's or a handle's next step).
"""

from __future__ import annotations

import numpy as np

from ..errors import MeshError, PolygonError
from .frame import center_key, local_edge_length, shoot_from
from .rectangle import (
    MAX_ITER,
    SIDE_RTOL_STALLED,
    corner_angles,
    extrapolate,
    judge,
    landing_corrected,
    lands_within,
    measure,
    newton_step,
    planar_jacobian,
    planar_start,
)
from .surface_point import SurfacePoint


class RectangleSolver:
    """The solves of one :class:`~core.corners.placement.Placer` (its mesh ``V``, ``F``, frames,
    ``workers``, ``polygon`` and ``info``): :attr:`last` and :attr:`before_last` are the last two
    solutions (corners' distances and angle ``x`` (5,), Jacobian ``J`` (5, 5), targets, size, centre,
    reference, parameters), from which the next solve starts."""

    def __init__(self, placer):
        self.placer = placer
        self.last: dict | None = None  # the last rectangle solve
        self.before_last: dict | None = None  # the one before (a slider drag is extrapolated from both)

    def solve(self, center, w, hgt, rot, reference, warm, polygon=None):
        """(corners, SurfacePolygon or None) of the rectangle by Newton/Broyden iteration on the
        exact sides (:mod:`core.corners.rectangle`), from ``warm`` (the last solve) or the plane's
        solution; with ``polygon`` (SurfacePolygon arguments) the last measurement may be the
        coordinates' own (see :meth:`~core.corners.placement.Placer.rectangle_polygon`)."""
        target = np.array([w, hgt, w, hgt])
        x, J = self.start(center, w, hgt, rot, reference, warm, target)
        h0 = local_edge_length(self.placer.V, self.placer.F, center)
        reach = r0 = planar_start(w, hgt)[:4].max()  # the region is cut for the planar size
        fr = self.placer.frame(center, 2.6 * reach + 4 * h0, reference)
        last = step = before = None
        best, stall = (np.inf, None, None), 0
        fuse = polygon is not None
        for it in range(MAX_ITER):
            r = x[:4]
            if r.max() > 1.3 * reach:  # the corners went farther: a larger region
                reach = r.max()
                fr = self.placer.frame(center, 2.6 * reach + 4 * h0, reference)
            if fuse and last is not None and lands_within(last.miss, before):
                fuse = False  # once: where it misses, the side propagations take over
                got = self.measured_by_polygon(fr, x, rot, target, polygon)
                if got is not None:
                    self.placer.info["fused"] = True
                    return self.done(got[0], x, J, target, w, hgt, center, reference, rot), got[1]
            m = measure(fr, x, rot, target, last, self.placer.workers, warm is not None)
            self.placer.info["iterations"] = it + 1
            # how each measurement missed, for diagnosis
            self.placer.info.setdefault("misses", []).append(m.miss)
            if m.converged:
                return self.done(m.pts, x, J, target, w, hgt, center, reference, rot), None
            if m.miss < best[0]:
                best, stall = (m.miss, m.pts, x.copy()), 0
            else:
                stall += 1
                if stall >= 4 and best[0] <= SIDE_RTOL_STALLED:
                    return self.done(best[1], best[2], J, target, w, hgt, center, reference, rot), None
                if stall >= 6:  # no progress: it does not exist (fail fast)
                    break
            if r.max() > 4 * r0:  # the corners run away from the centre
                break
            if it >= 8 and best[0] > 1e-2:  # feasible rectangles are within 1e-3 by now (Broyden)
                break
            x0 = x.copy()
            J, step, x = newton_step(J, x, m, last, step, rot, target)
            x = landing_corrected(fr, J, x, m, rot, target)
            step, last, before = x - x0, m, last.miss if last is not None else None
        if best[0] <= SIDE_RTOL_STALLED:
            return self.done(best[1], best[2], J, target, w, hgt, center, reference, rot), None
        raise PolygonError(
            f"a {w:g} x {hgt:g} rectangle with exact geodesic sides does not exist around "
            f"this centre (the side lengths did not converge; worst miss {np.abs(m.residual).max():.3g}); "
            "the decal is too large for the curvature here, make it smaller"
        )

    def measured_by_polygon(self, fr, x, rot, target, polygon):
        """(corners, SurfacePolygon) of the corners of ``x`` when its exact corner-to-corner distances
        (each side from both of its ends: the worse one is judged) have converged, else None."""
        pts = shoot_from(fr, corner_angles(rot, x[4]), x[:4])[0]
        self.placer.info["fuse_tried"] = True
        try:
            pol = self.placer.polygon(pts, **polygon)
        except (PolygonError, MeshError):
            return None  # judged by the side propagations instead (the caller raises it there)
        n = len(pts)
        nxt = (np.arange(n) + 1) % n
        cd = pol.corner_distances  # [j, i]: corner j in corner i's field
        ahead, back = cd[nxt, np.arange(n)], cd[np.arange(n), nxt]
        sides = np.where(np.abs(ahead - target) >= np.abs(back - target), ahead, back)
        moved = pol.inserted.moved if pol.inserted is not None else np.zeros(n)
        res, miss, converged = judge(sides, x[:4], target, np.asarray(moved, dtype=np.float64))
        self.placer.info.setdefault("misses", []).append(miss)
        return (pts, pol) if converged else None

    def start(self, center, w, hgt, rot, reference, warm, target):
        """(x (5,), J (5, 5)) to start from: the plane's solution and Jacobian, or where the last
        solve ended (its Jacobian too); a change of size moves the solution by about J^-1 (the
        change of the targets): one Newton step, no measurement."""
        if warm is None:
            x = planar_start(w, hgt)
            return x, planar_jacobian(x, rot, target)
        J = warm["J"].copy()
        x = self.extrapolated(center, w, hgt, rot, reference)
        if x is None:
            x = warm["x"].copy()
            dt = np.r_[target - warm["target"], 0.0]
            try:
                x = x + np.linalg.solve(J, dt)
            except np.linalg.LinAlgError:
                pass
        x[4] = np.clip(x[4], 1e-3, np.pi / 2 - 1e-3)
        if not (np.isfinite(x).all() and (x[:4] > 0).all()):
            raise PolygonError("warm start left the admissible range")
        self.placer.info["warm"] = True
        return x, J

    def params(self, center, w, hgt, rot) -> np.ndarray:
        """A placement's parameters as one vector in length units: size, rotation (times the size,
        so that a turn moves the corners about that much) and the centre's position."""
        xyz = (
            center.position(self.placer.V, self.placer.F)
            if isinstance(center, SurfacePoint)
            else self.placer.V[int(center)]
        )
        return np.r_[w, hgt, rot * np.hypot(w, hgt) / 2, np.asarray(xyz, dtype=np.float64)]

    def extrapolated(self, center, w, hgt, rot, reference):
        """The solution predicted from the last two solves (:func:`~core.corners.rectangle.extrapolate`)."""
        a, b = self.before_last, self.last
        if a is None or b is None or center_key(center, reference)[1] != b["reference"]:
            return None
        return extrapolate(a, b, self.params(center, w, hgt, rot))

    def done(self, pts, x, J, target, w, hgt, center, reference, rot):
        xyz = (
            center.position(self.placer.V, self.placer.F)
            if isinstance(center, SurfacePoint)
            else self.placer.V[int(center)]
        )
        self.before_last = self.last
        self.last = {
            "x": x.copy(),
            "J": J.copy(),
            "target": target.copy(),
            "width": w,
            "height": hgt,
            "xyz": np.asarray(xyz, dtype=np.float64),
            "reference": center_key(center, reference)[1],
            "p": self.params(center, w, hgt, rot),
        }
        return pts
