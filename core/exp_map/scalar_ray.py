"""The shooter's path for a few rays (:class:`ScalarRays`): each ray traced alone in Python floats,
performing the same floating-point operations in the same order as the vectorised
:meth:`~core.exp_map.shooter.Shooter.shoot`, so that its results are bit-identical.

Every expression mirrors the vectorised one term by term: NumPy's elementwise float64 operations are
IEEE ones as Python's, a 3-element ``.sum(1)`` is ((0 + a) + b) + c (the 0.0 + only shows in the sign
of a zero) and the row norm sqrt of that sum of squares; the transcendental functions (through a
vertex) are NumPy's own, called on the same values. Division by a zero ``den`` is skipped: there the
vectorised s is not finite, never taken.
"""

from __future__ import annotations

import math

import numpy as np

from ..mesh.tables import CornerTable
from .vertex_pass import VERTEX_T, arrival_scalar, leave_vertex_scalar


def over(a: float, b: float, c: float, ln: float) -> tuple[float, float, float]:
    """(a, b, c) / ln as NumPy divides: IEEE inf / NaN (and its warning) for ln = 0, where Python raises."""
    if ln == 0:
        return tuple(float(v) for v in np.array([a, b, c]) / ln)
    return a / ln, b / ln, c / ln


def unfold_scalar(e, n, m, d) -> tuple[float, float, float]:
    """:meth:`~core.exp_map.shooter.Shooter._unfold` for one ray in Python floats: direction ``d``
    carried across edge ``e`` from the face of normal ``n`` into the face of normal ``m`` (3-tuples
    each)."""
    e0, e1, e2 = e
    n0, n1, n2 = n
    m0, m1, m2 = m
    d0, d1, d2 = d
    # keep the along-edge part, turn the rest
    ln = math.sqrt(0.0 + e0 * e0 + e1 * e1 + e2 * e2)
    q0, q1, q2 = over(e0, e1, e2, ln)
    o0, o1, o2 = n1 * q2 - n2 * q1, n2 * q0 - n0 * q2, n0 * q1 - n1 * q0  # w_old
    p0, p1, p2 = -q0, -q1, -q2
    v0, v1, v2 = m1 * p2 - m2 * p1, m2 * p0 - m0 * p2, m0 * p1 - m1 * p0  # w_new
    along = 0.0 + d0 * q0 + d1 * q1 + d2 * q2
    across = 0.0 + d0 * o0 + d1 * o1 + d2 * o2
    d0, d1, d2 = along * q0 - across * v0, along * q1 - across * v1, along * q2 - across * v2
    return over(d0, d1, d2, math.sqrt(0.0 + d0 * d0 + d1 * d1 + d2 * d2))


def exit_scalar(P, n, js, x, d, r: float) -> tuple[float, int, float]:
    """Where one ray at ``x`` heading ``d`` (3-tuples) with ``r`` left leaves the face of corners
    ``P`` and normal ``n``, looking at its edges ``js``: (distance s, exit edge, position t along it),
    s = inf where no edge is crossed (:meth:`~core.exp_map.shooter.Shooter._exits` for one ray)."""
    n0, n1, n2 = n
    x0, x1, x2 = x
    d0, d1, d2 = d
    inf = math.inf
    best_s, best_j, best_t = inf, 0, 0.0
    # an exit at s ~ 0 through an edge the ray starts on is only taken when nothing else is
    tiny = 1e-9 * max(r, 1e-300)
    for j in js:
        u0, u1, u2 = P[j]
        w0, w1, w2 = P[(j + 1) % 3]
        e0, e1, e2 = w0 - u0, w1 - u1, w2 - u2
        den = 0.0 + (d1 * e2 - d2 * e1) * n0 + (d2 * e0 - d0 * e2) * n1 + (d0 * e1 - d1 * e0) * n2
        if den == 0:
            continue
        a0, a1, a2 = u0 - x0, u1 - x1, u2 - x2
        s = (0.0 + (a1 * e2 - a2 * e1) * n0 + (a2 * e0 - a0 * e2) * n1 + (a0 * e1 - a1 * e0) * n2) / den
        b0, b1, b2 = x0 - u0, x1 - u1, x2 - u2
        t = (0.0 + (b1 * d2 - b2 * d1) * n0 + (b2 * d0 - b0 * d2) * n1 + (b0 * d1 - b1 * d0) * n2) / -den
        if -1e-12 < s < inf and -1e-9 <= t <= 1 + 1e-9:
            if not s > tiny:
                s = 1e300  # rank touching exits last
            if s < best_s:
                best_s, best_j, best_t = s, j, (0.0 if t < 0 else 1.0 if t > 1 else t)
    if 1e300 <= best_s < inf:  # a touching exit taken after all: a step of 0
        best_s = 0.0
    return best_s, best_j, best_t


class ScalarRays:
    """A few rays of a :class:`~core.exp_map.shooter.Shooter` (its ``V``, ``F``, ``normal``,
    ``twin``), traced one by one in Python floats: a ray crosses ~100 triangles, and per triangle the
    vectorised path pays a few hundred NumPy calls whatever the number of rays. The faces a ray
    touches are converted to Python lists on first use and kept."""

    def __init__(self, shooter):
        self.shooter = shooter
        self.faces: dict = {}  # face -> its lists (see face)

    def face(self, f: int) -> tuple:
        """Face f as Python lists, converted on first use and kept: (its corners' positions
        [[x, y, z]] * 3, normal [x, y, z], twins of its half-edges [3], vertex indices [3]). A shot
        touches a few hundred faces, so converting a whole region up front would cost more than the
        shot."""
        got = self.faces.get(f)
        if got is None:
            sh = self.shooter
            got = self.faces[f] = (
                sh.V[sh.F[f]].tolist(),
                sh.normal[f].tolist(),
                sh.twin[3 * f : 3 * f + 3].tolist(),
                sh.F[f].tolist(),
            )
        return got

    def shoot(self, f, k, x, d, rem, max_steps, ct):
        """The shot ray by ray, from the start faces ``f`` (R,), corners' local indices ``k`` (R,),
        start points ``x`` (R, 3), directions ``d`` (R, 3) and lengths ``rem`` (R,): (endpoints (R, 3),
        ok (R,), final directions (R, 3), end normals (R, 3), end faces (R,)), as the vectorised
        :meth:`~core.exp_map.shooter.Shooter.shoot` returns them."""
        n_rays = len(f)
        outs, oks, dirs, norms, faces = [], [], [], [], []
        for f0, k0, xs, ds, r in zip(f.tolist(), k.tolist(), x.tolist(), d.tolist(), rem.tolist()):
            out, ok, dr, end, end_f = self.ray(f0, k0, xs, ds, r, max_steps, ct)
            outs.append(out)
            oks.append(ok)
            dirs.append(dr)
            norms.append(end[1])
            faces.append(end_f)
        shape = (n_rays, 3)
        return (
            np.array(outs, dtype=np.float64).reshape(shape),
            np.array(oks, dtype=bool).reshape(n_rays),
            np.array(dirs, dtype=np.float64).reshape(shape),
            np.array(norms, dtype=np.float64).reshape(shape),
            np.array(faces, dtype=f.dtype).reshape(n_rays),
        )

    def ray(self, f0: int, k0: int, xs, ds, r: float, max_steps: int, ct: CornerTable):
        """One ray of :meth:`shoot`: (end point, ok, final direction, the end face's record, the end
        face)."""
        face = self.face
        v_lo, v_hi = VERTEX_T, 1 - VERTEX_T
        (x0, x1, x2), (d0, d1, d2) = xs, ds
        out, ok = (x0, x1, x2), True
        rec = face(f0)
        end, end_f = rec, f0  # the face returned (and its normal)
        ff, js = f0, ((k0 + 1) % 3,)  # first leg: to the opposite edge of the start triangle
        for _ in range(0 if r <= 0 else max_steps):
            P, n, twins, ids = rec
            best_s, best_j, best_t = exit_scalar(P, n, js, (x0, x1, x2), (d0, d1, d2), r)
            if best_s == math.inf:  # no way out (as the vectorised "lost")
                ok, out, end, end_f = False, (x0, x1, x2), rec, ff
                break
            if best_s >= r:
                out, end, end_f = (x0 + r * d0, x1 + r * d1, x2 + r * d2), rec, ff
                break
            u0, u1, u2 = P[best_j]
            w0, w1, w2 = P[(best_j + 1) % 3]
            e0, e1, e2 = w0 - u0, w1 - u1, w2 - u2
            x0, x1, x2 = u0 + best_t * e0, u1 + best_t * e1, u2 + best_t * e2
            r -= best_s
            if best_t <= v_lo or best_t >= v_hi:  # at a vertex: back_angle's, through_vertex's steps
                lw = best_j if best_t <= v_lo else (best_j + 1) % 3
                c = 3 * ff + lw
                al, th, arrive = arrival_scalar(ct, c, d0, d1, d2)
            else:
                arrive = False
            if arrive:  # through it
                x0, x1, x2 = P[lw]
                wv = ids[lw]
                if ct.boundary_vertex[wv]:
                    ok, out = False, (x0, x1, x2)
                    break
                c, d0, d1, d2 = leave_vertex_scalar(ct, c, wv, al, th)
                ff = c // 3
                rec = face(ff)
                js = ((c % 3 + 1) % 3,)  # out through the edge opposite the vertex
                continue
            tw = twins[best_j]
            if tw < 0:  # through the boundary: the start face stays
                ok, out = False, (x0, x1, x2)
                break
            nf = tw // 3
            rec = face(nf)
            d0, d1, d2 = unfold_scalar((e0, e1, e2), n, rec[1], (d0, d1, d2))
            ff = nf
            j0 = tw % 3
            js = ((j0 + 1) % 3, (j0 + 2) % 3)  # leave through one of the other two
        return out, ok, (d0, d1, d2), end, end_f
