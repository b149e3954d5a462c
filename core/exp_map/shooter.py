"""Straightest geodesics shot across a triangle mesh: exp_p(r u) for a start vertex p, a direction
u in one of p's corners and a length r, unfolded exactly triangle by triangle (:class:`Shooter`),
and the first segments of the log map refined by shooting them onto their targets
(:func:`refine_by_shooting`, the ``exact`` mode)."""

from __future__ import annotations

import math

import numpy as np

from ..mesh.tables import CornerTable
from .frames import TangentFrames

# a shot ray whose exit point is within this fraction of its edge from an end passes through that
# vertex: the edge test already grants 1e-9 of slack past the ends (the exit edge is rounding's
# choice there, not geometry's), rays through a vertex miss it by ~1e-13 of an edge after a hundred
# triangles, and snapping onto it moves the ray by at most 1e-9 of an edge
_VERTEX_T = 1e-9


# ... when it arrives there: the way back lies in the exit face's corner at that vertex (to this
# many radians of rounding); a ray that only clips the corner (entering and leaving the face a
# hair from the vertex, already past it) crosses the edge as anywhere else
_VERTEX_A = 1e-9


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(k, 3) x (k, 3) -> (k, 3) cross products, written out: the shooter calls this a few times per
    triangle crossed, where np.cross's axis handling costs 3x the arithmetic (same formula, same bits)."""
    out = np.empty((max(len(a), len(b)), 3))
    a0, a1, a2 = a[:, 0], a[:, 1], a[:, 2]
    b0, b1, b2 = b[:, 0], b[:, 1], b[:, 2]
    np.subtract(a1 * b2, a2 * b1, out=out[:, 0])
    np.subtract(a2 * b0, a0 * b2, out=out[:, 1])
    np.subtract(a0 * b1, a1 * b0, out=out[:, 2])
    return out


def _over(a: float, b: float, c: float, ln: float) -> tuple[float, float, float]:
    """(a, b, c) / ln as NumPy divides: IEEE inf / NaN (and its warning) for ln = 0, where Python raises."""
    if ln == 0:
        return tuple(float(v) for v in np.array([a, b, c]) / ln)
    return a / ln, b / ln, c / ln


def _half_angles(ct: CornerTable) -> np.ndarray:
    """(M,) half the total angle around every vertex (cached on the table)."""
    half = getattr(ct, "_half_angle", None)
    if half is None:
        half = ct._half_angle = 0.5 * np.bincount(ct.p, weights=ct.angle, minlength=ct.n_vertices)
    return half


def _back_angle(ct: CornerTable, c_in: np.ndarray, d: np.ndarray) -> np.ndarray:
    """(k,) the angle of the way back, -d (k, 3), in the plane of corners ``c_in`` (k,), from their
    edge p->a towards p->b (in [0, angle] when it lies in the corner)."""
    E1, E2 = ct.e1[c_in], ct.e2[c_in]
    return np.arctan2(-(d * E2).sum(1), -(d * E1).sum(1))


def _through_vertex(
    ct: CornerTable, c_in: np.ndarray, al: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rays (k,) arriving at the vertex of corners ``c_in`` (k,) through those corners, the way back
    at angle ``al`` (k,) in them (:func:`_back_angle`), continued as straightest geodesics (Polthier
    & Schmies 2006): they leave at half the vertex's total angle Theta from the way they came, on
    either side (straight on at a flat vertex). Returns the outgoing (corner (k,), phi (k,),
    direction (k, 3)) at the vertex, the angle phi inside the corner from its edge p->a. Interior
    vertices only (a closed fan). :meth:`Shooter._shoot_scalar` repeats these operations in Python
    floats."""
    th = ct.angle[c_in]
    # rounding may put the way back a hair outside the corner
    al = np.where(al < 0, 0.0, np.where(al > th, th, al))
    w = ct.p[c_in]
    turn = _half_angles(ct)[w] + al  # counter-clockwise from c_in's edge p->a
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


class Shooter:
    """The exponential map exp_p: straightest geodesics shot across the triangles (unfolded
    exactly edge by edge), vectorised over many rays. Used to check exp_p(exp_p^{-1}(v)) = v.

    A few rays (at most :attr:`SCALAR_RAYS`, as exact placement shoots them) are traced one by one
    in Python floats instead: a ray crosses ~100 triangles, and per triangle the vectorised path
    pays a few hundred NumPy calls whatever the number of rays. The scalar path performs the same
    floating-point operations in the same order, so its results are bit-identical.

    A ray that reaches a vertex (within :data:`_VERTEX_T` of an edge's end: along an edge, or along
    a regular grid's diagonal) goes on as the straightest geodesic through it (:func:`_through_vertex`)
    and leaves it like a ray from that vertex; at a boundary vertex it leaves the region (ok False,
    ending there).

    vertices (m, 3), faces (t, 3) (a consistently oriented manifold region).
    """

    #: most rays traced by the scalar path: for a few rays (what placement shoots) plain Python floats
    #: beat NumPy's per-call overhead; for many rays the vectorised path wins (``bench/run.py shooter``)
    SCALAR_RAYS = 64

    def __init__(self, vertices: np.ndarray, faces: np.ndarray):
        self.V, self.F = vertices, faces
        m = len(vertices)
        he = np.stack([faces, np.roll(faces, -1, axis=1)], -1).reshape(-1, 2)  # half-edge f*3+j
        key = he[:, 0] * m + he[:, 1]
        order = np.argsort(key)
        want = he[:, 1] * m + he[:, 0]
        pos = np.clip(np.searchsorted(key[order], want), 0, len(key) - 1)
        hit = key[order][pos] == want
        self.twin = np.where(hit, order[pos], -1)  # half-edge -> twin
        n = np.cross(
            vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]]
        )
        self.normal = n / np.linalg.norm(n, axis=1)[:, None]
        self._faces: dict = {}  # face -> its lists for the scalar path (see _face)

    def shoot(
        self, corner: np.ndarray, phi: np.ndarray, length: np.ndarray, ct: CornerTable, max_steps: int = 10000
    ):
        """Rays from the vertex of ``corner`` (R,) at angle ``phi`` (R,) inside that corner, of
        geodesic length ``length`` (R,). Returns endpoints (R, 3), ok (R,) (False where a ray
        left the region through a boundary, or found no way out of a triangle), and the rays' final
        directions (R, 3) and the normals of the triangles they end in (R, 3)."""
        V, F = self.V, self.F
        f = corner // 3
        k = corner % 3
        d = np.cos(phi)[:, None] * ct.e1[corner] + np.sin(phi)[:, None] * ct.e2[corner]
        x = V[ct.p[corner]].copy()
        rem = np.asarray(length, dtype=np.float64).copy()
        if len(f) <= self.SCALAR_RAYS and x.dtype == np.float64 and d.dtype == np.float64:
            return self._shoot_scalar(f, k, x, d, rem, max_steps, ct)
        # first leg: to the opposite edge (local index k+1) of the start triangle
        exit_j = (k + 1) % 3
        # a ray leaving a vertex (the start, or one it passed through) exits through the edge
        # opposite it, cur_j; one that came in through edge cur_j leaves through one of the other two
        single = np.ones(len(f), dtype=bool)
        ok = np.ones(len(f), dtype=bool)
        done = rem <= 0
        out = x.copy()
        end_n = self.normal[f].copy()
        #: after a call, (R,) the triangle each ray ended in (read by surface-point placement)
        self.last_faces = end_f = f.copy()
        active = np.flatnonzero(~done)
        cur_f, cur_j = f.copy(), exit_j
        for _ in range(max_steps):
            if active.size == 0:
                break
            a = active
            ff = cur_f[a]
            nrm = self.normal[ff]
            best_s, best_j, best_t = self._exits(ff, nrm, single[a], cur_j[a], x[a], d[a], rem[a])
            lost = ~np.isfinite(best_s)
            stop = (best_s >= rem[a]) | lost
            fin = a[stop & ~lost]
            out[fin] = x[fin] + rem[fin, None] * d[fin]
            end_n[a[stop]] = nrm[stop]
            end_f[a[stop]] = ff[stop]
            ok[a[lost]] = False
            out[a[lost]] = x[a[lost]]
            go = ~stop
            g = a[go]
            jj = best_j[go]
            fg = ff[go]
            U = V[F[fg, jj]]
            W = V[F[fg, (jj + 1) % 3]]
            x[g] = U + best_t[go, None] * (W - U)
            rem[g] -= best_s[go]
            bt = best_t[go]
            at_u = bt <= _VERTEX_T
            vert = at_u | (bt >= 1 - _VERTEX_T)
            through = g[:0]
            if vert.any():
                # through a vertex: onto it, then on from it as from a start (boundary: out there)
                lw = np.where(at_u, jj, (jj + 1) % 3)[vert]
                al = _back_angle(ct, 3 * fg[vert] + lw, d[g[vert]])
                arrive = (al >= -_VERTEX_A) & (al <= ct.angle[3 * fg[vert] + lw] + _VERTEX_A)
                vert[vert] = arrive
                lw, al = lw[arrive], al[arrive]
            if vert.any():
                through = self._pass_vertices(
                    ct, g[vert], 3 * fg[vert] + lw, al, (x, d, ok, out, cur_f, cur_j, single)
                )
                g, jj, fg, U, W = g[~vert], jj[~vert], fg[~vert], U[~vert], W[~vert]
            tw = self.twin[fg * 3 + jj]
            edge_out = tw < 0
            ok[g[edge_out]] = False
            out[g[edge_out]] = x[g[edge_out]]
            g2, tw2 = g[~edge_out], tw[~edge_out]
            nf = tw2 // 3
            d[g2] = self._unfold(d[g2], (W - U)[~edge_out], fg[~edge_out], nf)
            cur_f[g2] = nf
            cur_j[g2] = tw2 % 3
            single[g2] = False
            active = np.concatenate([g2, through]) if len(through) else g2
        return out, ok, d, end_n

    def _pass_vertices(self, ct: CornerTable, gv, cv, al, state) -> np.ndarray:
        """Rays ``gv`` (k,) arriving at the vertex of corners ``cv`` (k,) at angle ``al`` (k,) in them
        go on from it as from a start (out there at the boundary); ``state`` the shot's arrays (x, d,
        ok, out, face, edge, single), updated. Returns the rays that went on."""
        x, d, ok, out, cur_f, cur_j, single = state
        wv = self.F[cv // 3, cv % 3]
        x[gv] = self.V[wv]
        out_v = ct.boundary_vertex[wv]
        ok[gv[out_v]] = False
        out[gv[out_v]] = x[gv[out_v]]
        through = gv[~out_v]
        c_out, _, d[through] = _through_vertex(ct, cv[~out_v], al[~out_v])
        cur_f[through] = c_out // 3
        cur_j[through] = (c_out % 3 + 1) % 3
        single[through] = True
        return through

    def _exits(self, ff, nrm, sg, cj, xa, da, rema):
        """Where rays at ``xa`` (k, 3) heading ``da`` (k, 3) in faces ``ff`` (k,) (normals ``nrm``)
        leave them: (distance s (k,), exit edge (k,), position t along it (k,)); s = inf where no
        edge is crossed. A ray that left a vertex (``sg``) exits through the edge ``cj`` opposite
        it, one that came in through edge ``cj`` through one of the other two."""
        V, F = self.V, self.F
        if sg.all():
            js = [(cj, None)]
        else:  # (edge, rays that look at it): the scalar path's order, edge by edge
            js = [(np.where(sg, cj, (cj + 1) % 3), None), ((cj + 2) % 3, ~sg if sg.any() else None)]
        best_s = np.full(len(ff), np.inf)
        best_j = np.zeros(len(ff), dtype=np.int64)
        best_t = np.zeros(len(ff))
        # an exit at s ~ 0 through an edge the ray starts on is only taken when nothing else is
        tiny = 1e-9 * np.maximum(rema, 1e-300)
        for j, use in js:
            U = V[F[ff, j]]
            W = V[F[ff, (j + 1) % 3]]
            e = W - U
            den = (_cross(da, e) * nrm).sum(1)
            with np.errstate(divide="ignore", invalid="ignore"):
                s = (_cross(U - xa, e) * nrm).sum(1) / den
                t = (_cross(xa - U, da) * nrm).sum(1) / (-den)
            good = np.isfinite(s) & (s > -1e-12) & (t >= -1e-9) & (t <= 1 + 1e-9)
            if use is not None:
                good &= use
            s = np.where(s > tiny, s, np.where(good, 1e300, s))  # rank touching exits last
            upd = good & (s < best_s)
            best_s = np.where(upd, s, best_s)
            best_j = np.where(upd, j, best_j)
            best_t = np.where(upd, np.clip(t, 0, 1), best_t)
        # a touching exit taken after all is a step of 0; inf (no exit at all) stays lost
        best_s = np.where((best_s >= 1e300) & (best_s < np.inf), 0.0, best_s)
        return best_s, best_j, best_t

    def _unfold(self, d: np.ndarray, edge: np.ndarray, old_f: np.ndarray, new_f: np.ndarray) -> np.ndarray:
        """Directions ``d`` (k, 3) carried across ``edge`` (k, 3) from faces ``old_f`` into ``new_f``
        (k,): the along-edge part is kept, the rest turned into the new face (a rigid unfolding)."""
        eu = edge / np.linalg.norm(edge, axis=1)[:, None]
        w_old = _cross(self.normal[old_f], eu)  # in the old face, pointing inwards
        w_new = _cross(self.normal[new_f], -eu)  # in the new face, inwards there
        along = (d * eu).sum(1)
        across = (d * w_old).sum(1)  # negative: leaving the old face
        d = along[:, None] * eu - across[:, None] * w_new
        return d / np.linalg.norm(d, axis=1)[:, None]

    def _face(self, f: int) -> tuple:
        """Face f as Python lists for :meth:`_shoot_scalar`, converted on first use and kept: (its
        corners' positions [[x, y, z]] * 3, normal [x, y, z], twins of its half-edges [3], vertex
        indices [3]). A shot touches a few hundred faces, so converting a whole region up front would
        cost more than the shot."""
        rec = self._faces[f] = (
            self.V[self.F[f]].tolist(),
            self.normal[f].tolist(),
            self.twin[3 * f : 3 * f + 3].tolist(),
            self.F[f].tolist(),
        )
        return rec

    def _shoot_scalar(self, f, k, x, d, rem, max_steps, ct):
        """:meth:`shoot` ray by ray in Python floats, from the start faces ``f`` (R,), corners' local
        indices ``k`` (R,), start points ``x`` (R, 3), directions ``d`` (R, 3) and lengths ``rem``
        (R,). Every expression mirrors the vectorised one term by term: NumPy's elementwise float64
        operations are IEEE ones as Python's, a 3-element ``.sum(1)`` is ((0 + a) + b) + c (the
        0.0 + only shows in the sign of a zero) and the row norm sqrt of that sum of squares; the
        transcendental functions (through a vertex) are NumPy's own, called on the same values.
        Division by a zero ``den`` is skipped: there the vectorised s is not finite, never taken."""
        n_rays = len(f)
        outs, oks, dirs, norms, faces = [], [], [], [], []
        for f0, k0, xs, ds, r in zip(f.tolist(), k.tolist(), x.tolist(), d.tolist(), rem.tolist()):
            out, ok, dr, end, end_f = self._ray_scalar(f0, k0, xs, ds, r, max_steps, ct)
            outs.append(out)
            oks.append(ok)
            dirs.append(dr)
            norms.append(end[1])
            faces.append(end_f)
        shape = (n_rays, 3)
        #: after a call, (R,) the triangle each ray ended in (read by surface-point placement)
        self.last_faces = np.array(faces, dtype=f.dtype).reshape(n_rays)
        return (
            np.array(outs, dtype=np.float64).reshape(shape),
            np.array(oks, dtype=bool).reshape(n_rays),
            np.array(dirs, dtype=np.float64).reshape(shape),
            np.array(norms, dtype=np.float64).reshape(shape),
        )

    def _ray_scalar(self, f0: int, k0: int, xs, ds, r: float, max_steps: int, ct: CornerTable):
        """One ray of :meth:`_shoot_scalar`: (end point, ok, final direction, the end face's record,
        the end face). The exit search stays inline in the loop over the triangles crossed: it runs
        in Python floats at every crossing, where a call costs about as much as its arithmetic."""
        known, convert = self._faces.get, self._face
        inf = math.inf
        v_lo, v_hi = _VERTEX_T, 1 - _VERTEX_T
        (x0, x1, x2), (d0, d1, d2) = xs, ds
        out, ok = (x0, x1, x2), True
        rec = known(f0) or convert(f0)
        end, end_f = rec, f0  # the face returned (and its normal)
        ff, js = f0, ((k0 + 1) % 3,)  # first leg: to the opposite edge of the start triangle
        for _ in range(0 if r <= 0 else max_steps):
            P, (n0, n1, n2), twins, ids = rec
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
                s = (
                    0.0 + (a1 * e2 - a2 * e1) * n0 + (a2 * e0 - a0 * e2) * n1 + (a0 * e1 - a1 * e0) * n2
                ) / den
                b0, b1, b2 = x0 - u0, x1 - u1, x2 - u2
                t = (
                    0.0 + (b1 * d2 - b2 * d1) * n0 + (b2 * d0 - b0 * d2) * n1 + (b0 * d1 - b1 * d0) * n2
                ) / -den
                if -1e-12 < s < inf and -1e-9 <= t <= 1 + 1e-9:
                    if not s > tiny:
                        s = 1e300  # rank touching exits last
                    if s < best_s:
                        best_s, best_j, best_t = s, j, (0.0 if t < 0 else 1.0 if t > 1 else t)
            if 1e300 <= best_s < inf:  # a touching exit taken after all: a step of 0
                best_s = 0.0
            if best_s == inf:  # no way out (as the vectorised "lost")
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
            if best_t <= v_lo or best_t >= v_hi:  # at a vertex: _back_angle's, _through_vertex's steps
                lw = best_j if best_t <= v_lo else (best_j + 1) % 3
                c = 3 * ff + lw
                al, th, arrive = _arrival_scalar(ct, c, d0, d1, d2)
            else:
                arrive = False
            if arrive:  # through it
                x0, x1, x2 = P[lw]
                wv = ids[lw]
                if ct.boundary_vertex[wv]:
                    ok, out = False, (x0, x1, x2)
                    break
                c, d0, d1, d2 = _leave_vertex_scalar(ct, c, wv, al, th)
                ff = c // 3
                rec = known(ff) or convert(ff)
                js = ((c % 3 + 1) % 3,)  # out through the edge opposite the vertex
                continue
            tw = twins[best_j]
            if tw < 0:  # through the boundary: the start face stays
                ok, out = False, (x0, x1, x2)
                break
            nf = tw // 3
            rec = known(nf) or convert(nf)
            d0, d1, d2 = _unfold_scalar((e0, e1, e2), (n0, n1, n2), rec[1], (d0, d1, d2))
            ff = nf
            j0 = tw % 3
            js = ((j0 + 1) % 3, (j0 + 2) % 3)  # leave through one of the other two
        return out, ok, (d0, d1, d2), end, end_f


def _arrival_scalar(ct: CornerTable, c: int, d0: float, d1: float, d2: float) -> tuple[float, float, bool]:
    """:func:`_back_angle` for one ray heading (d0, d1, d2) at corner ``c``'s vertex: (the angle it
    arrives at in the corner, the corner's angle, whether it arrives inside the corner)."""
    E1, E2 = ct.e1[c].tolist(), ct.e2[c].tolist()
    al = float(
        np.arctan2(
            -(0.0 + d0 * E2[0] + d1 * E2[1] + d2 * E2[2]),
            -(0.0 + d0 * E1[0] + d1 * E1[1] + d2 * E1[2]),
        )
    )
    th = float(ct.angle[c])
    return al, th, al >= -_VERTEX_A and al <= th + _VERTEX_A


def _leave_vertex_scalar(ct: CornerTable, c: int, wv: int, al: float, th: float):
    """:func:`_through_vertex` for one ray arriving at vertex ``wv`` in corner ``c`` at angle ``al``
    (of the corner's ``th``): (the corner it leaves through, its direction d0, d1, d2)."""
    al = 0.0 if al < 0 else th if al > th else al
    turn = float(_half_angles(ct)[wv]) + al
    for _ in range(int(ct.valence[wv])):
        th = float(ct.angle[c])
        if not turn > th:
            break
        turn -= th
        c = int(ct.succ[c])
    E1, E2 = ct.e1[c].tolist(), ct.e2[c].tolist()
    cs, sn = float(np.cos(turn)), float(np.sin(turn))
    return c, cs * E1[0] + sn * E2[0], cs * E1[1] + sn * E2[1], cs * E1[2] + sn * E2[2]


def _unfold_scalar(e, n, m, d) -> tuple[float, float, float]:
    """:meth:`Shooter._unfold` for one ray in Python floats: direction ``d`` carried across edge
    ``e`` from the face of normal ``n`` into the face of normal ``m`` (3-tuples each)."""
    e0, e1, e2 = e
    n0, n1, n2 = n
    m0, m1, m2 = m
    d0, d1, d2 = d
    # keep the along-edge part, turn the rest
    ln = math.sqrt(0.0 + e0 * e0 + e1 * e1 + e2 * e2)
    q0, q1, q2 = _over(e0, e1, e2, ln)
    o0, o1, o2 = n1 * q2 - n2 * q1, n2 * q0 - n0 * q2, n0 * q1 - n1 * q0  # w_old
    p0, p1, p2 = -q0, -q1, -q2
    v0, v1, v2 = m1 * p2 - m2 * p1, m2 * p0 - m0 * p2, m0 * p1 - m1 * p0  # w_new
    along = 0.0 + d0 * q0 + d1 * q1 + d2 * q2
    across = 0.0 + d0 * o0 + d1 * o1 + d2 * o2
    d0, d1, d2 = along * q0 - across * v0, along * q1 - across * v1, along * q2 - across * v2
    return _over(d0, d1, d2, math.sqrt(0.0 + d0 * d0 + d1 * d1 + d2 * d2))


def refine_by_shooting(
    ct: CornerTable,
    shooter: Shooter,
    points: np.ndarray,
    length: np.ndarray,
    corner: np.ndarray,
    phi: np.ndarray,
    target_xyz: np.ndarray,
    tol: float = 1e-10,
    max_iter: int = 40,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Make the first segments exact by shooting: find the ring angle psi at p whose straightest
    geodesic of length d_i(p) ends on v_i (Newton on the endpoint's sideways miss, bracketed
    bisection where the miss jumps, as it does across the shadow of a saddle vertex: there the
    root is the geodesic through that vertex).

    points (k,) vertices p, length (k,) d_i(p), corner / phi (k,) the first guesses (from
    :func:`first_segments`), target_xyz (k, 3) v_i. Returns (corner (k,), phi (k,), converged (k,)).
    """
    start, _ = ct.ring_angles()
    total = np.zeros(ct.n_vertices)
    np.maximum.at(total, ct.p, start + ct.angle)
    big = 64.0
    key = ct.p * big + start
    order = np.argsort(key)
    skey = key[order]
    k = len(points)
    psi = start[corner] + phi
    closed = ~ct.boundary_vertex[points]
    period = total[points]

    def to_corner(psi_):
        q = np.where(closed, np.mod(psi_, period), np.clip(psi_, 0, period))
        j = np.clip(np.searchsorted(skey, points * big + q, "right") - 1, 0, len(skey) - 1)
        c = order[j]
        c = np.where(ct.p[c] == points, c, ct.by_vertex[ct.vertex_start[points]])
        return c, np.clip(q - start[c], 0, ct.angle[c])

    lo = np.full(k, -np.inf)
    hi = np.full(k, np.inf)
    best_psi, best_miss = psi.copy(), np.full(k, np.inf)
    done = length <= 0
    scale = np.maximum(length, 1e-300)
    prev_s = np.full(k, np.inf)
    for _ in range(max_iter):
        a = np.flatnonzero(~done)
        if a.size == 0:
            break
        c, phi = to_corner(psi)
        end, ok, d, n = shooter.shoot(c[a], phi[a], length[a], ct)
        m = end - target_xyz[a]
        miss = np.sqrt((m**2).sum(1))
        s = (m * np.cross(n, d)).sum(1)
        better = miss < best_miss[a]
        best_psi[a[better]] = psi[a[better]]
        best_miss[a[better]] = miss[better]
        lo[a] = np.where(s < 0, psi[a], lo[a])  # the miss grows with psi: keep a bracket
        hi[a] = np.where(s > 0, psi[a], hi[a])
        conv = (miss <= tol * scale[a]) | (np.abs(hi[a] - lo[a]) <= 1e-13 * np.maximum(1.0, np.abs(psi[a])))
        conv |= ~ok
        done[a[conv]] = True
        step = psi[a] - s / scale[a]
        bracket = np.isfinite(lo[a]) & np.isfinite(hi[a])
        mid = np.where(bracket, 0.5 * (np.where(bracket, lo[a], 0) + np.where(bracket, hi[a], 0)), psi[a])
        slow = np.abs(s) > 0.5 * np.abs(prev_s[a])
        use_mid = bracket & ((step <= np.minimum(lo[a], hi[a])) | (step >= np.maximum(lo[a], hi[a])) | slow)
        psi[a] = np.where(use_mid, mid, step)
        prev_s[a] = s
    # a bracket that shrank onto a saddle vertex is a converged geodesic through it
    width_ok = np.isfinite(lo) & np.isfinite(hi)
    width_ok[width_ok] = np.abs(hi[width_ok] - lo[width_ok]) <= 1e-9
    final = best_psi.copy()
    final[width_ok] = 0.5 * (lo[width_ok] + hi[width_ok])
    c, phi = to_corner(final)
    converged = (best_miss <= 1e-6 * scale) | width_ok
    return c, phi, converged


def shot_gradients(
    ct: CornerTable,
    shooter: Shooter,
    frames: TangentFrames,
    dist: np.ndarray,
    corner_xyz: np.ndarray,
    pts: np.ndarray,
    corner: np.ndarray,
    phi: np.ndarray,
):
    """Gradient polygons (k, n, 2) of vertices ``pts`` (k,) whose first segments are shot onto the
    corners (:func:`refine_by_shooting`, from first guesses ``corner`` / ``phi`` (k, n)); also the
    refined (corner, phi) (k, n) and the converged flags of the pairs shot. ``dist`` (m, n) the
    corners' distance fields, ``corner_xyz`` (n, 3) where the corners are."""
    n = len(corner_xyz)
    P = np.repeat(pts, n)
    I = np.tile(np.arange(n), len(pts))
    L = dist[P, I]
    todo = np.flatnonzero(L > 0)
    c, ph, conv = refine_by_shooting(
        ct, shooter, P[todo], L[todo], corner.reshape(-1)[todo], phi.reshape(-1)[todo], corner_xyz[I[todo]]
    )
    u = frames.to_tangent(c, ph)
    sc, sp = corner.reshape(-1).copy(), phi.reshape(-1).copy()
    sc[todo], sp[todo] = c, ph
    g = np.zeros((len(P), 2))
    g[todo] = u * L[todo, None]
    return g.reshape(len(pts), n, 2), sc.reshape(len(pts), n), sp.reshape(len(pts), n), conv
