"""Riemannian centre of mass: the point x of the surface minimising U(x) = sum_i b_i d^2(x, v_i).

This is the unique reconstruction of a point from its surface coordinates (Karcher 1977;
Rustamov 2010, sections 3 and 5) and the inverse map that correspondence refinement needs.

The centre of mass is the zero of grad U(x) = -2 sum_i b_i exp_x^{-1}(v_i) (Karcher). The field
R(x) = sum_i b_i exp_x^{-1}(v_i) is known (as 3-D tangent vectors) at the vertices where the gradient
polygons are known: the polygon's inside and a margin of a few rings around it. It is interpolated
linearly over each triangle and its zero located in barycentric coordinates. The search starts
in the triangles around the vertex with the smallest |R| (unlike the smallest U, this stays right
when some masses are negative, as mean value coordinates can be) and walks across the edge
opposite the most negative barycentric coordinate until a triangle brackets the zero (all
coordinates >= 0): the zero may lie in a triangle that does not touch that vertex, or outside the
polygon (correspondence refinement between surfaces that are not exactly isometric).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .polygon import on_boundary, winding_number

#: a zero of the interpolated field is in a triangle when its barycentric coordinates are all
#: >= -BRACKET_EPS (rounding of the 2 x 2 solve; a flat mesh reconstructs to ~1e-15)
BRACKET_EPS = 1e-9


@dataclass
class SurfacePoints:
    """Points on a triangle mesh: ``face`` (r,) triangle index, ``barycentric`` (r, 3) weights of
    the triangle's vertices, ``xyz`` (r, 3) positions, ``vertex`` (r,) the mesh vertex with the
    smallest |grad U| (the paper's discrete answer), ``residual`` (r,) |sum_i b_i exp^{-1}(v_i)| at
    that vertex (length units; 0 at an exact centre of mass), ``bracketed`` (r,) whether a triangle
    holding the zero of grad U was found (else the point is that vertex), ``inside`` (r,) whether
    the point lies inside or on the polygon (False: it lies in the margin searched around it, or
    beyond)."""

    face: np.ndarray
    barycentric: np.ndarray
    xyz: np.ndarray
    vertex: np.ndarray
    residual: np.ndarray
    bracketed: np.ndarray
    inside: np.ndarray

    def take(self, index) -> "SurfacePoints":
        """The same fields indexed by ``index`` (e.g. 0 for a single point)."""
        return SurfacePoints(*(getattr(self, k)[index] for k in self.__dataclass_fields__))


def face_neighbours(faces: np.ndarray, n_vertices: int) -> np.ndarray:
    """(t, 3): the triangle across the edge opposite local vertex k of each triangle, -1 at a
    boundary (consistently oriented manifold faces)."""
    t = len(faces)
    a = np.roll(faces, -1, axis=1)          # edge opposite k runs a[k] -> b[k]
    b = np.roll(faces, -2, axis=1)
    key = (a * n_vertices + b).ravel()
    order = np.argsort(key)
    want = (b * n_vertices + a).ravel()     # the twin half-edge
    pos = np.clip(np.searchsorted(key[order], want), 0, len(key) - 1)
    hit = key[order][pos] == want
    return np.where(hit, order[pos] // 3, -1).reshape(t, 3)


class CenterOfMassSolver:
    """Centre of mass of n points on a mesh region from the gradient polygons of its vertices.

    vertices (m, 3), faces (t, 3); allowed (k,) the vertices whose gradient polygons are known
    (where the centre may sit); gradient (k, n, 2) their gradient polygons in tangent coordinates
    and gradient3 (k, n, 3) the same vectors in space; inside (k,) bool which of them are inside or
    on the polygon (default: all).
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, allowed: np.ndarray,
                 gradient: np.ndarray, gradient3: np.ndarray, inside: np.ndarray | None = None):
        self.V, self.F = vertices, faces
        self.allowed = np.asarray(allowed, dtype=np.int64)
        self.gradient, self.gradient3 = gradient, gradient3
        self.inside_row = np.ones(len(self.allowed), dtype=bool) if inside is None else np.asarray(inside, bool)
        self.row = np.full(len(vertices), -1)
        self.row[self.allowed] = np.arange(len(self.allowed))
        fv = faces.ravel()
        cnt = np.bincount(fv, minlength=len(vertices))
        self.vf_start = np.concatenate([[0], np.cumsum(cnt)])
        self.vf = np.argsort(fv, kind="stable") // 3
        self.valence = cnt
        self.neighbour = face_neighbours(faces, len(vertices))
        self.face_ok = (self.row[faces] >= 0).all(1)     # all three gradient polygons known
        e1 = vertices[faces[:, 1]] - vertices[faces[:, 0]]
        e2 = vertices[faces[:, 2]] - vertices[faces[:, 0]]
        self.e1, self.e2 = e1, e2

    def _zero_in(self, face: np.ndarray, w: np.ndarray):
        """Barycentric coordinates (q, 3) of the zero of the linearly interpolated field
        sum_i w_i exp^{-1}(v_i) in triangles ``face`` (q,), and ok (q,) (triangle usable)."""
        ok = self.face_ok[face]
        rows = np.maximum(self.row[self.F[face]], 0)                                    # (q, 3)
        R = np.einsum("qn,qvnd->qvd", w, self.gradient3[rows])                          # (q, 3, 3)
        e1, e2 = self.e1[face], self.e2[face]
        # the in-plane part of R0 + la (R1 - R0) + lb (R2 - R0) vanishes: dot with e1 and e2
        A1, A2, b0 = R[:, 1] - R[:, 0], R[:, 2] - R[:, 0], -R[:, 0]
        m00, m01 = (A1 * e1).sum(-1), (A2 * e1).sum(-1)
        m10, m11 = (A1 * e2).sum(-1), (A2 * e2).sum(-1)
        r0, r1 = (b0 * e1).sum(-1), (b0 * e2).sum(-1)
        det = m00 * m11 - m01 * m10
        ok &= np.abs(det) > 1e-300
        dd = np.where(ok, det, 1.0)
        la = (r0 * m11 - m01 * r1) / dd
        lb = (m00 * r1 - m10 * r0) / dd
        lam = np.stack([1 - la - lb, la, lb], -1)
        lam[~ok] = -np.inf
        return lam, ok

    def solve(self, weights: np.ndarray, budget: int = 1 << 22, max_steps: int = 64,
              chunk: int = 4096) -> SurfacePoints:
        """weights (r, n) (normalised to sum 1) -> the centres of mass as :class:`SurfacePoints`
        (in chunks of ``chunk`` rows: the triangles around each start vertex hold K x 3 x n x 3
        numbers per row)."""
        w = np.atleast_2d(np.asarray(weights, dtype=np.float64))
        s = w.sum(1, keepdims=True)
        w = w / np.where(s != 0, s, 1.0)
        if len(self.allowed) == 0:
            raise ValueError("no vertex available to place the centre of mass on")
        parts = [self._solve(w[i:i + chunk], budget, max_steps) for i in range(0, len(w), chunk)]
        if len(parts) == 1:
            return parts[0]
        return SurfacePoints(*(np.concatenate([getattr(p, k) for p in parts])
                               for k in SurfacePoints.__dataclass_fields__))

    def _solve(self, w: np.ndarray, budget: int, max_steps: int) -> SurfacePoints:
        G = self.gradient
        q = len(w)
        best = np.empty(q, dtype=np.int64)
        resid = np.empty(q)
        step = max(1, budget // max(len(self.allowed), 1))
        for i in range(0, q, step):
            r2 = (np.einsum("qn,knd->qkd", w[i:i + step], G) ** 2).sum(-1)     # (c, k)
            j = np.argmin(r2, axis=1)
            best[i:i + step] = self.allowed[j]
            resid[i:i + step] = np.sqrt(r2[np.arange(len(j)), j])
        r = np.arange(q)
        # start: the best of the triangles around the best vertex (padded to the largest valence)
        K = int(self.valence[best].max())
        offs = np.arange(K)[None, :]
        pad = offs >= self.valence[best][:, None]
        cf = self.vf[np.minimum(self.vf_start[best][:, None] + offs, len(self.vf) - 1)]   # (q, K)
        lam_all, ok_all = self._zero_in(cf.ravel(), np.repeat(w, K, axis=0))
        score_all = lam_all.min(-1).reshape(q, K)
        score_all[pad.reshape(q, K) | ~ok_all.reshape(q, K)] = -np.inf
        k = np.argmax(score_all, axis=1)
        face = cf[r, k]
        lam = lam_all.reshape(q, K, 3)[r, k]
        score = score_all[r, k]
        best_face, best_lam, best_score = face.copy(), lam.copy(), score.copy()
        # walk towards the zero: across the edge opposite the most negative coordinate
        active = np.flatnonzero(np.isfinite(score) & (score < -BRACKET_EPS))
        slot = np.full(q, -1)                       # the faces each walking row has visited
        slot[active] = np.arange(len(active))
        seen = np.full((len(active), max_steps + 1), -1, dtype=np.int64)
        seen[:, 0] = face[active]
        for it in range(1, max_steps + 1):
            if active.size == 0:
                break
            kk = np.argmin(lam[active], axis=1)
            nf = self.neighbour[face[active], kk]
            go = (nf >= 0) & self.face_ok[np.maximum(nf, 0)]
            go &= ~(seen[slot[active]] == nf[:, None]).any(1)    # a cycle: stop at the best so far
            active = active[go]
            nf = nf[go]
            if active.size == 0:
                break
            lam_n, _ = self._zero_in(nf, w[active])
            face[active], lam[active] = nf, lam_n
            seen[slot[active], it] = nf
            sc = lam_n.min(-1)
            up = sc > best_score[active]
            u = active[up]
            best_face[u], best_lam[u], best_score[u] = nf[up], lam_n[up], sc[up]
            active = active[sc < -BRACKET_EPS]
        bracketed = best_score >= -BRACKET_EPS
        # a walk that ended in a cycle sits on the edges the cycle shares: the zero's position there
        # differs between the triangles' planes by the field's out-of-plane part (second order)
        cycled = ~bracketed & np.isfinite(best_score) & (best_score > -0.1)
        bracketed |= cycled
        face = np.where(bracketed, best_face, cf[r, k])
        bary = np.clip(np.where(bracketed[:, None], best_lam, 0.0), 0, None)
        bsum = bary.sum(1, keepdims=True)
        bary = np.where(bsum > 0, bary / np.where(bsum > 0, bsum, 1.0), 0.0)
        # not bracketed within the known vertices: the best vertex itself
        pos = np.argmax(self.F[face] == best[:, None], axis=1)
        vb = np.zeros((q, 3))
        vb[r, pos] = 1.0
        bary = np.where(bracketed[:, None], bary, vb)
        xyz = np.einsum("rk,rkd->rd", bary, self.V[self.F[face]])
        inside = self._inside(face, bary, bracketed, best)
        return SurfacePoints(face=face, barycentric=bary, xyz=xyz, vertex=best, residual=resid,
                             bracketed=bracketed, inside=inside)

    def _inside(self, face, bary, bracketed, best) -> np.ndarray:
        """Whether each point lies inside or on the polygon: its triangle's vertices all are, or
        the gradient polygon interpolated at the point (in the triangle's plane) winds around it."""
        rows = np.maximum(self.row[self.F[face]], 0)                                    # (q, 3)
        ins = self.inside_row[rows].all(1) & self.face_ok[face]
        inside = np.where(bracketed, ins, self.inside_row[np.maximum(self.row[best], 0)])
        check = np.flatnonzero(bracketed & ~ins)
        if len(check):
            f = face[check]
            g3 = np.einsum("qv,qvnd->qnd", bary[check], self.gradient3[rows[check]])    # (c, n, 3)
            e1 = self.e1[f] / np.linalg.norm(self.e1[f], axis=1)[:, None]
            e2 = self.e2[f] - (self.e2[f] * e1).sum(1)[:, None] * e1
            e2 /= np.linalg.norm(e2, axis=1)[:, None]
            g = np.stack([np.einsum("cnd,cd->cn", g3, e1), np.einsum("cnd,cd->cn", g3, e2)], -1)
            wn = winding_number(g)
            inside[check] = (np.abs(np.rint(wn)) >= 1) | on_boundary(g, np.sqrt((g ** 2).sum(-1)))
        return inside
