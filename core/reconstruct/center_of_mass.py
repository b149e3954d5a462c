"""Riemannian centre of mass: the point x of the surface minimising U(x) = sum_i b_i d^2(x, v_i).

This is the unique reconstruction of a point from its surface coordinates (Karcher 1977;
Rustamov 2010, sections 3 and 5) and the inverse map that correspondence refinement needs.

The discrete answer (section 8) is the known vertex with the smallest U: the exact distances to
the corners are known at the vertices where the gradient polygons are (the polygon's inside and a
margin of a few rings around it), so U itself picks it. The point is then refined to the zero of
grad U(x) = -2 sum_i b_i exp_x^{-1}(v_i) (Karcher): the field R(x) = sum_i b_i exp_x^{-1}(v_i) is
known (as 3-D tangent vectors) at those vertices, interpolated linearly over each triangle and its
zero located in barycentric coordinates, walking from the triangles around the best vertex across
the edge opposite the most negative barycentric coordinate until a triangle brackets the zero (all
coordinates >= 0): the zero may lie in a triangle that does not touch that vertex, or outside the
polygon (correspondence refinement between surfaces that are not exactly isometric). Starting from
the smallest |R| instead goes wrong near corners and creases, where the estimated exp^{-1} has
near-zeros of R that are not minima of U.

The refined point is verified: U there (from the distances, see :meth:`CenterOfMassSolver.potential`)
may exceed U at no vertex of its triangle's one-ring by more than :data:`MINIMUM_TOL` edges
squared. A zero that fails (the estimated field disagrees with the distances) is replaced by the
minimiser of U over the triangles around the best vertex, which passes by construction.

U has a single minimum when the corners lie in a small enough ball (Karcher's theorem). A polygon
beyond that (large on a bumpy surface) can leave a point whose own coordinates make it a saddle
of U; its centre of mass is then the lowest minimiser found, not the point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SurfaceCoordsError
from ..inside.winding import on_boundary, winding_number

#: a zero of the interpolated field is in a triangle when its barycentric coordinates are all
#: >= -BRACKET_EPS (rounding of the 2 x 2 solve; a flat mesh reconstructs to ~1e-15)
BRACKET_EPS = 1e-9

#: a point counts as a local minimiser of U when U there exceeds U at every vertex of its
#: triangle's one-ring by at most MINIMUM_TOL times the triangle's longest edge squared (U is in
#: length^2 units; a point one edge from the minimiser exceeds the nearest vertex by about that)
MINIMUM_TOL = 0.25


@dataclass
class SurfacePoints:
    """Points on a triangle mesh: ``face`` (r,) triangle index, ``barycentric`` (r, 3) weights of
    the triangle's vertices, ``xyz`` (r, 3) positions, ``vertex`` (r,) the known mesh vertex with
    the smallest U (the paper's discrete answer), ``residual`` (r,) |sum_i b_i exp^{-1}(v_i)| at
    that vertex (length units; 0 at an exact centre of mass), ``bracketed`` (r,) whether the point
    is the zero of grad U found in a triangle (else the minimiser of U over the triangles around
    ``vertex``), ``inside`` (r,) whether the point lies inside or on the polygon (False: it lies
    in the margin searched around it, or beyond), ``potential`` (r,) U at the point (length^2),
    ``minimum`` (r,) whether it is verified a local minimiser of U (False only where its one-ring
    reaches past the vertices searched: the minimiser may lie beyond)."""

    face: np.ndarray
    barycentric: np.ndarray
    xyz: np.ndarray
    vertex: np.ndarray
    residual: np.ndarray
    bracketed: np.ndarray
    inside: np.ndarray
    potential: np.ndarray
    minimum: np.ndarray

    def take(self, index) -> SurfacePoints:
        """The same fields indexed by ``index`` (e.g. 0 for a single point)."""
        return SurfacePoints(*(getattr(self, k)[index] for k in self.__dataclass_fields__))


def face_neighbours(faces: np.ndarray, n_vertices: int) -> np.ndarray:
    """(t, 3): the triangle across the edge opposite local vertex k of each triangle, -1 at a
    boundary (consistently oriented manifold faces)."""
    t = len(faces)
    a = np.roll(faces, -1, axis=1)  # edge opposite k runs a[k] -> b[k]
    b = np.roll(faces, -2, axis=1)
    key = (a * n_vertices + b).ravel()
    order = np.argsort(key)
    want = (b * n_vertices + a).ravel()  # the twin half-edge
    pos = np.clip(np.searchsorted(key[order], want), 0, len(key) - 1)
    hit = key[order][pos] == want
    return np.where(hit, order[pos] // 3, -1).reshape(t, 3)


def minimise_on_triangles(U: np.ndarray, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Minimise over each triangle the quadratic with Hessian 2 I through the values ``U`` (q, 3)
    at its corners ``P`` (q, 3, 3) (that is U(x) = sum_k l_k (U_k - |p_k - x|^2) for barycentric
    l): -> barycentric coordinates (q, 3) of the minimiser and the minimum (q,)."""
    e1, e2 = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
    g11, g12, g22 = (e1 * e1).sum(-1), (e1 * e2).sum(-1), (e2 * e2).sum(-1)
    c1, c2 = U[:, 1] - U[:, 0] - g11, U[:, 2] - U[:, 0] - g22

    def value(a, b):
        return U[:, 0] + c1 * a + c2 * b + a * a * g11 + 2 * a * b * g12 + b * b * g22

    det = g11 * g22 - g12 * g12
    dd = np.where(det > 0, det, 1.0)
    a0 = (-c1 * g22 + c2 * g12) / (2 * dd)  # stationary point
    b0 = (-c2 * g11 + c1 * g12) / (2 * dd)
    inner = (det > 0) & (a0 >= 0) & (b0 >= 0) & (a0 + b0 <= 1)

    # on the sides: a = 0, b = 0 and a + b = 1 (t along e2 -> e1), each a clamped 1-D minimum
    def safe(x):
        return np.where(x > 0, x, 1.0)

    b_s = np.clip(-c2 / (2 * safe(g22)), 0, 1)
    a_s = np.clip(-c1 / (2 * safe(g11)), 0, 1)
    g33 = g11 - 2 * g12 + g22
    t_s = np.clip((c2 - c1 + 2 * (g22 - g12)) / (2 * safe(g33)), 0, 1)
    cand = np.stack(
        [
            np.stack([np.where(inner, a0, 0), np.zeros_like(a_s), a_s, t_s], -1),
            np.stack([np.where(inner, b0, 0), b_s, np.zeros_like(a_s), 1 - t_s], -1),
        ],
        -1,
    )
    val = value(cand[..., 0].T, cand[..., 1].T).T  # (q, 4)
    val[:, 0] = np.where(inner, val[:, 0], np.inf)
    k = np.argmin(val, axis=1)
    r = np.arange(len(U))
    a, b = cand[r, k, 0], cand[r, k, 1]
    return np.stack([1 - a - b, a, b], -1), val[r, k]


def as_masses(weights, n: int) -> np.ndarray:
    """``weights`` (n,) or (r, n) as an (r, n) float array of masses, refused (naming the rows)
    where a row is not finite or sums to 0 (they are scaled to sum 1 by the solver)."""
    w = np.atleast_2d(np.asarray(weights, dtype=np.float64))
    if w.ndim != 2 or w.shape[1] != n:
        raise SurfaceCoordsError(f"weights need {n} columns (one per corner), got shape {w.shape}")
    total = w.sum(1)
    bad = np.flatnonzero(~np.isfinite(w).all(1) | ~(np.abs(total) > 1e-12 * np.abs(w).sum(1)))
    if len(bad):
        raise SurfaceCoordsError(
            f"weights rows {bad[:5].tolist()} are not finite or sum to 0: give masses "
            "that are finite and sum to non-zero (they are scaled to sum 1)"
        )
    return w


class CenterOfMassProblem:
    """What the search for a centre of mass of n points evaluates on a mesh region: U = sum_i w_i d_i^2
    at the vertices and on their triangles, the zero of the interpolated field
    R = sum_i w_i exp^{-1}(v_i) in a triangle, the triangles around a vertex, and whether a point is
    inside the polygon (:class:`CenterOfMassSolver` searches with them).

    vertices (m, 3), faces (t, 3); allowed (k,) the vertices whose gradient polygons are known
    (where the centre may sit); distances (k, n) their exact distances to the n points (length
    units); gradient (k, n, 2) their gradient polygons in tangent coordinates and gradient3
    (k, n, 3) the same vectors in space; inside (k,) bool which of them are inside or on the
    polygon (default: all).
    """

    def __init__(
        self,
        vertices: np.ndarray,
        faces: np.ndarray,
        allowed: np.ndarray,
        distances: np.ndarray,
        gradient: np.ndarray,
        gradient3: np.ndarray,
        inside: np.ndarray | None = None,
    ):
        self.V, self.F = vertices, faces
        self.allowed = np.asarray(allowed, dtype=np.int64)
        self.D2 = np.asarray(distances, dtype=np.float64) ** 2
        self.gradient, self.gradient3 = gradient, gradient3
        self.inside_row = (
            np.ones(len(self.allowed), dtype=bool) if inside is None else np.asarray(inside, bool)
        )
        self.row = np.full(len(vertices), -1)
        self.row[self.allowed] = np.arange(len(self.allowed))
        fv = faces.ravel()
        cnt = np.bincount(fv, minlength=len(vertices))
        self.vf_start = np.concatenate([[0], np.cumsum(cnt)])
        self.vf = np.argsort(fv, kind="stable") // 3
        self.valence = cnt
        self.neighbour = face_neighbours(faces, len(vertices))
        self.face_ok = (self.row[faces] >= 0).all(1)  # all three gradient polygons known
        e1 = vertices[faces[:, 1]] - vertices[faces[:, 0]]
        e2 = vertices[faces[:, 2]] - vertices[faces[:, 0]]
        self.e1, self.e2 = e1, e2
        P = vertices[faces]
        #: (t,) each triangle's longest edge squared (the scale of :data:`MINIMUM_TOL`)
        self.edge2 = (
            (np.stack([P[:, 1] - P[:, 0], P[:, 2] - P[:, 1], P[:, 0] - P[:, 2]], 1) ** 2).sum(-1).max(1)
        )

    def _zero_in(self, face: np.ndarray, w: np.ndarray):
        """Barycentric coordinates (q, 3) of the zero of the linearly interpolated field
        sum_i w_i exp^{-1}(v_i) in triangles ``face`` (q,), and ok (q,) (triangle usable)."""
        ok = self.face_ok[face]
        rows = np.maximum(self.row[self.F[face]], 0)  # (q, 3)
        R = np.einsum("qn,qvnd->qvd", w, self.gradient3[rows])  # (q, 3, 3)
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

    def best_vertex(self, w: np.ndarray, budget: int = 1 << 22) -> np.ndarray:
        """(q,) the allowed vertex with the smallest U = sum_i w_i d_i^2 for each row of ``w``
        (q, n), in row blocks of ``budget`` numbers."""
        best = np.empty(len(w), dtype=np.int64)
        step = max(1, budget // max(len(self.allowed), 1))
        for i in range(0, len(w), step):
            best[i : i + step] = self.allowed[np.argmin(w[i : i + step] @ self.D2.T, axis=1)]
        return best

    def potential(self, w: np.ndarray, face: np.ndarray, bary: np.ndarray) -> np.ndarray:
        """(q,) U at the points ``bary`` (q, 3) of triangles ``face`` (q,): sum_k l_k (U_k -
        |p_k - x|^2) over the triangle's corners p_k (exact where each d_i^2 is a squared distance
        to one unfolded source over the triangle, as exact polyhedral distances are; sum w = 1)."""
        rows = self.row[self.F[face]]  # (q, 3)
        Uk = np.einsum("qn,qvn->qv", w, self.D2[np.maximum(rows, 0)])
        x = np.einsum("qv,qvd->qd", bary, self.V[self.F[face]])
        sq = ((self.V[self.F[face]] - x[:, None]) ** 2).sum(-1)
        use = bary != 0  # a point on a vertex needs only that vertex's U
        terms = np.where(use, bary * (np.where(rows >= 0, Uk, np.nan) - sq), 0.0)
        return terms.sum(1)

    def ring_minimum(self, w: np.ndarray, face: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q,) the smallest U over the vertices of the triangles around each corner of ``face``
        (q,) (its one-ring), and (q,) whether U is known at all of them."""
        K = int(self.valence[self.F[face]].max())
        corner = self.F[face]  # (q, 3)
        offs = np.arange(K)
        pad = offs[None, None, :] >= self.valence[corner][..., None]  # (q, 3, K)
        fr = self.vf[np.minimum(self.vf_start[corner][..., None] + offs, len(self.vf) - 1)]
        ring = self.F[fr].reshape(len(face), -1)  # (q, 9K)
        valid = np.repeat(~pad.reshape(len(face), -1), 3, axis=1)
        rows = self.row[ring]
        U = np.einsum("qn,qmn->qm", w, self.D2[np.maximum(rows, 0)])
        U[~valid | (rows < 0)] = np.inf
        return U.min(1), ~(valid & (rows < 0)).any(1)

    def _star(self, vertex: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The triangles around each of ``vertex`` (q,), padded to the largest valence: (q, K)
        triangle indices and (q, K) which are padding."""
        K = int(self.valence[vertex].max())
        offs = np.arange(K)[None, :]
        pad = offs >= self.valence[vertex][:, None]
        return self.vf[np.minimum(self.vf_start[vertex][:, None] + offs, len(self.vf) - 1)], pad

    def _inside(self, face, bary) -> np.ndarray:
        """Whether each point lies inside or on the polygon: on a vertex, that vertex is; else its
        triangle's vertices all are, or the gradient polygon interpolated at the point (in the
        triangle's plane) winds around it."""
        rows = self.row[self.F[face]]  # (q, 3)
        inside = self.inside_row[np.maximum(rows, 0)].all(1) & self.face_ok[face]
        on_vertex = np.flatnonzero(bary.max(1) == 1)
        inside[on_vertex] = self.inside_row[rows[on_vertex, np.argmax(bary[on_vertex], 1)]]
        check = np.flatnonzero(~inside & self.face_ok[face] & (bary.max(1) < 1))
        rows = np.maximum(rows, 0)
        if len(check):
            f = face[check]
            g3 = np.einsum("qv,qvnd->qnd", bary[check], self.gradient3[rows[check]])  # (c, n, 3)
            e1 = self.e1[f] / np.linalg.norm(self.e1[f], axis=1)[:, None]
            e2 = self.e2[f] - (self.e2[f] * e1).sum(1)[:, None] * e1
            e2 /= np.linalg.norm(e2, axis=1)[:, None]
            g = np.stack([np.einsum("cnd,cd->cn", g3, e1), np.einsum("cnd,cd->cn", g3, e2)], -1)
            wn = winding_number(g)
            inside[check] = (np.abs(np.rint(wn)) >= 1) | on_boundary(g, np.sqrt((g**2).sum(-1)))
        return inside


class CenterOfMassSolver(CenterOfMassProblem):
    """Centre of mass of n points on a mesh region from the gradient polygons of its vertices: the
    best vertex, the walk to the zero of R from the triangles around it, the check that the zero is
    a minimiser of U and, where it is not, the minimiser of U around the best vertex. The arguments
    are :class:`CenterOfMassProblem`'s."""

    def solve(
        self, weights: np.ndarray, budget: int = 1 << 22, max_steps: int = 64, chunk: int = 4096
    ) -> SurfacePoints:
        """weights (r, n) (normalised to sum 1) -> the centres of mass as :class:`SurfacePoints`
        (in chunks of ``chunk`` rows: the triangles around each start vertex hold K x 3 x n x 3
        numbers per row)."""
        w = np.atleast_2d(np.asarray(weights, dtype=np.float64))
        s = w.sum(1, keepdims=True)
        w = w / np.where(s != 0, s, 1.0)
        if len(self.allowed) == 0:
            raise ValueError("no vertex available to place the centre of mass on")
        parts = [self._solve(w[i : i + chunk], budget, max_steps) for i in range(0, len(w), chunk)]
        if len(parts) == 1:
            return parts[0]
        return SurfacePoints(
            *(np.concatenate([getattr(p, k) for p in parts]) for k in SurfacePoints.__dataclass_fields__)
        )

    def _solve(self, w: np.ndarray, budget: int, max_steps: int) -> SurfacePoints:
        best = self.best_vertex(w, budget)
        resid = np.linalg.norm(np.einsum("qn,qnd->qd", w, self.gradient[self.row[best]]), axis=1)
        face, bary, bracketed = self._walk(w, best, max_steps)
        potential = self.potential(w, face, bary)
        ring_min, known = self.ring_minimum(w, face)
        # a zero that is not a minimiser of U (the estimated field disagrees with the distances
        # there), or none found: the minimiser of U around the best vertex instead
        redo = np.flatnonzero(~bracketed | ~(potential <= ring_min + MINIMUM_TOL * self.edge2[face]))
        if len(redo):
            face[redo], bary[redo], potential[redo] = self._descend(w[redo], best[redo])
            ring_min[redo], known[redo] = self.ring_minimum(w[redo], face[redo])
            bracketed[redo] = False
        minimum = known & (potential <= ring_min + MINIMUM_TOL * self.edge2[face])
        if (known & ~minimum).any():
            # the best vertex's triangles hold a point no worse than it, and it beats every known
            # vertex: failing here means the data or this code is inconsistent, not the input
            raise RuntimeError(
                f"internal: {int((known & ~minimum).sum())} centres of mass are not local minima of U"
            )
        xyz = np.einsum("rk,rkd->rd", bary, self.V[self.F[face]])
        inside = self._inside(face, bary)
        return SurfacePoints(
            face=face,
            barycentric=bary,
            xyz=xyz,
            vertex=best,
            residual=resid,
            bracketed=bracketed,
            inside=inside,
            potential=potential,
            minimum=minimum,
        )

    def _walk(self, w: np.ndarray, best: np.ndarray, max_steps: int):
        """The zero of the interpolated field from the triangles around ``best`` (q,): (q,)
        triangles, (q, 3) barycentric coordinates, (q,) whether a triangle brackets it."""
        q = len(w)
        r = np.arange(q)
        # start: the best of the triangles around the best vertex
        cf, pad = self._star(best)  # (q, K)
        K = cf.shape[1]
        lam_all, ok_all = self._zero_in(cf.ravel(), np.repeat(w, K, axis=0))
        score_all = lam_all.min(-1).reshape(q, K)
        score_all[pad | ~ok_all.reshape(q, K)] = -np.inf
        k = np.argmax(score_all, axis=1)
        face = cf[r, k]
        lam = lam_all.reshape(q, K, 3)[r, k]
        score = score_all[r, k]
        best_face, best_lam, best_score = face.copy(), lam.copy(), score.copy()
        # walk towards the zero: across the edge opposite the most negative coordinate
        active = np.flatnonzero(np.isfinite(score) & (score < -BRACKET_EPS))
        slot = np.full(q, -1)  # the faces each walking row has visited
        slot[active] = np.arange(len(active))
        seen = np.full((len(active), max_steps + 1), -1, dtype=np.int64)
        seen[:, 0] = face[active]
        for it in range(1, max_steps + 1):
            if active.size == 0:
                break
            kk = np.argmin(lam[active], axis=1)
            nf = self.neighbour[face[active], kk]
            go = (nf >= 0) & self.face_ok[np.maximum(nf, 0)]
            go &= ~(seen[slot[active]] == nf[:, None]).any(1)  # a cycle: stop at the best so far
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
        bary = np.clip(np.where(bracketed[:, None], best_lam, 0.0), 0, None)
        bsum = bary.sum(1, keepdims=True)
        bary = np.where(bsum > 0, bary / np.where(bsum > 0, bsum, 1.0), 0.0)
        return np.where(bracketed, best_face, cf[r, k]), bary, bracketed

    def _descend(self, w: np.ndarray, best: np.ndarray):
        """The minimiser of U (:meth:`potential`) over the triangles around ``best`` (q,) whose
        corners' U is known, else ``best`` itself: (q,) triangles, (q, 3) barycentric, (q,) U."""
        q = len(w)
        r = np.arange(q)
        cf, pad = self._star(best)  # (q, K)
        K = cf.shape[1]
        tri = self.F[cf].reshape(-1, 3)
        rows = self.row[tri]
        Uk = np.einsum("qn,qvn->qv", np.repeat(w, K, axis=0), self.D2[np.maximum(rows, 0)])
        lam, val = minimise_on_triangles(Uk, self.V[tri])
        val = val.reshape(q, K)
        val[pad | ~self.face_ok[cf]] = np.inf
        k = np.argmin(val, axis=1)
        face, lam = cf[r, k], lam.reshape(q, K, 3)[r, k]
        at_best = self.F[face] == best[:, None]
        own = np.einsum("qn,qn->q", w, self.D2[self.row[best]])
        # no usable triangle, or none lower than the vertex (rounding): the vertex itself
        keep = np.isfinite(val[r, k]) & (val[r, k] < own)
        lam = np.where(keep[:, None], lam, at_best.astype(np.float64))
        return face, lam, np.where(keep, val[r, k], own)
