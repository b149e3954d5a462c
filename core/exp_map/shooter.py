"""Straightest geodesics shot across a triangle mesh: exp_p(r u) for a start vertex p, a direction
u in one of p's corners and a length r, unfolded exactly triangle by triangle (:class:`Shooter`),
and the first segments of the log map refined by shooting them onto their targets
(:func:`refine_by_shooting`, the ``exact`` mode)."""

from __future__ import annotations

import numpy as np

from ..mesh.tables import CornerTable
from .frames import TangentFrames
from .scalar_ray import ScalarRays
from .vertex_pass import VERTEX_A, VERTEX_T, back_angle, through_vertex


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


class Shooter:
    """The exponential map exp_p: straightest geodesics shot across the triangles (unfolded
    exactly edge by edge), vectorised over many rays. Used to check exp_p(exp_p^{-1}(v)) = v.

    A few rays (at most :attr:`SCALAR_RAYS`, as exact placement shoots them) are traced one by one
    in Python floats instead: a ray crosses ~100 triangles, and per triangle the vectorised path
    pays a few hundred NumPy calls whatever the number of rays. The scalar path performs the same
    floating-point operations in the same order, so its results are bit-identical.

    A ray that reaches a vertex (within :data:`VERTEX_T` of an edge's end: along an edge, or along
    a regular grid's diagonal) goes on as the straightest geodesic through it (:func:`through_vertex`)
    and leaves it like a ray from that vertex; at a boundary vertex it leaves the region (ok False,
    ending there).

    vertices (m, 3), faces (t, 3) (a consistently oriented manifold region).
    """

    #: most rays traced by the scalar path: for a few rays (what placement shoots) plain Python floats
    #: beat NumPy's per-call overhead; for many rays the vectorised path wins (``bench/run.py shooter``)
    SCALAR_RAYS = 64

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, ct: CornerTable | None = None):
        self.V, self.F = vertices, faces
        # half-edge -> twin, from the corner table (the caller's, when it has one)
        self.twin = (ct if ct is not None else CornerTable(vertices, faces)).twins()
        n = np.cross(
            vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]]
        )
        self.normal = n / np.linalg.norm(n, axis=1)[:, None]
        self._scalar = ScalarRays(self)  # the path for a few rays, its faces as Python lists

    def shoot(
        self, corner: np.ndarray, phi: np.ndarray, length: np.ndarray, ct: CornerTable, max_steps: int = 10000
    ):
        """Rays from the vertex of ``corner`` (R,) at angle ``phi`` (R,) inside that corner, of
        geodesic length ``length`` (R,). Returns endpoints (R, 3), ok (R,) (False where a ray
        left the region through a boundary, or found no way out of a triangle), and the rays' final
        directions (R, 3) and the normals of the triangles they end in (R, 3)."""
        V = self.V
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
            state = (x, d, ok, out, cur_f, cur_j, single)
            active = self._advance(ct, a[go], best_j[go], ff[go], best_t[go], best_s[go], rem, state)
        return out, ok, d, end_n

    def _advance(self, ct: CornerTable, g, jj, fg, bt, bs, rem, state) -> np.ndarray:
        """Rays ``g`` (k,) leaving faces ``fg`` (k,) through their edges ``jj`` (k,) at ``bt`` (k,)
        along it after ``bs`` (k,) of their remaining lengths ``rem``: onto the edge, then through a
        vertex they reach (:meth:`_pass_vertices`) or across the edge into the next face (out of the
        region at the boundary); ``state`` the shot's arrays (x, d, ok, out, face, edge, single),
        updated. Returns the rays still going."""
        V, F = self.V, self.F
        x, d, ok, out, cur_f, cur_j, single = state
        U = V[F[fg, jj]]
        W = V[F[fg, (jj + 1) % 3]]
        x[g] = U + bt[:, None] * (W - U)
        rem[g] -= bs
        at_u = bt <= VERTEX_T
        vert = at_u | (bt >= 1 - VERTEX_T)
        through = g[:0]
        if vert.any():
            # through a vertex: onto it, then on from it as from a start (boundary: out there)
            lw = np.where(at_u, jj, (jj + 1) % 3)[vert]
            al = back_angle(ct, 3 * fg[vert] + lw, d[g[vert]])
            arrive = (al >= -VERTEX_A) & (al <= ct.angle[3 * fg[vert] + lw] + VERTEX_A)
            vert[vert] = arrive
            lw, al = lw[arrive], al[arrive]
        if vert.any():
            through = self._pass_vertices(ct, g[vert], 3 * fg[vert] + lw, al, state)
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
        return np.concatenate([g2, through]) if len(through) else g2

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
        c_out, _, d[through] = through_vertex(ct, cv[~out_v], al[~out_v])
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

    def _shoot_scalar(self, f, k, x, d, rem, max_steps, ct):
        """:meth:`shoot` ray by ray in Python floats (:class:`~core.exp_map.scalar_ray.ScalarRays`:
        bit-identical), from the start faces ``f`` (R,), corners' local indices ``k`` (R,), start
        points ``x`` (R, 3), directions ``d`` (R, 3) and lengths ``rem`` (R,)."""
        *got, self.last_faces = self._scalar.shoot(f, k, x, d, rem, max_steps, ct)
        return tuple(got)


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
    to_corner = _ring_to_corner(ct, points)
    k = len(points)
    psi = ct.ring_angles()[0][corner] + phi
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
        psi[a] = _safeguarded_step(psi[a], s / scale[a], lo[a], hi[a], np.abs(s) > 0.5 * np.abs(prev_s[a]))
        prev_s[a] = s
    # a bracket that shrank onto a saddle vertex is a converged geodesic through it
    width_ok = np.isfinite(lo) & np.isfinite(hi)
    width_ok[width_ok] = np.abs(hi[width_ok] - lo[width_ok]) <= 1e-9
    final = best_psi.copy()
    final[width_ok] = 0.5 * (lo[width_ok] + hi[width_ok])
    c, phi = to_corner(final)
    converged = (best_miss <= 1e-6 * scale) | width_ok
    return c, phi, converged


def _ring_to_corner(ct: CornerTable, points: np.ndarray):
    """The map from ring angles psi (k,) around the vertices ``points`` (k,) (counter-clockwise from
    each vertex's first corner, taken modulo the total angle at an interior vertex, clamped at a
    boundary one) to (corner (k,), phi (k,) inside that corner)."""
    start, _ = ct.ring_angles()
    total = np.zeros(ct.n_vertices)
    np.maximum.at(total, ct.p, start + ct.angle)
    big = 64.0
    key = ct.p * big + start
    order = np.argsort(key)
    skey = key[order]
    closed = ~ct.boundary_vertex[points]
    period = total[points]

    def to_corner(psi_):
        q = np.where(closed, np.mod(psi_, period), np.clip(psi_, 0, period))
        j = np.clip(np.searchsorted(skey, points * big + q, "right") - 1, 0, len(skey) - 1)
        c = order[j]
        c = np.where(ct.p[c] == points, c, ct.by_vertex[ct.vertex_start[points]])
        return c, np.clip(q - start[c], 0, ct.angle[c])

    return to_corner


def _safeguarded_step(psi, step, lo, hi, slow) -> np.ndarray:
    """(k,) the next ring angles: the Newton step psi - ``step`` (the sideways miss over the length),
    or the bracket's midpoint where [lo, hi] is finite and the step leaves it or the miss shrank
    ``slow``ly."""
    new = psi - step
    bracket = np.isfinite(lo) & np.isfinite(hi)
    mid = np.where(bracket, 0.5 * (np.where(bracket, lo, 0) + np.where(bracket, hi, 0)), psi)
    use_mid = bracket & ((new <= np.minimum(lo, hi)) | (new >= np.maximum(lo, hi)) | slow)
    return np.where(use_mid, mid, new)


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
