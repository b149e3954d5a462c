"""Riemannian centre of mass: the point x of the surface minimising U(x) = sum_i b_i d^2(x, v_i).

This is the unique reconstruction of a point from its surface coordinates (Karcher 1977;
Rustamov 2010, sections 3 and 5) and the inverse map that correspondence refinement needs.

The centre of mass is the zero of grad U(x) = -2 sum_i b_i exp_x^{-1}(v_i) (Karcher). We search
it among the vertices where the gradient polygons are known (the polygon's inside): first the
vertex with the smallest |grad U| (unlike the smallest U, this stays right when some masses are
negative, as mean value coordinates can be), then inside the triangles around it, where the
field sum_i b_i exp_x^{-1}(v_i) (3-D tangent vectors) is interpolated linearly from the three
vertices and its zero located in barycentric coordinates.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class SurfacePoints:
    """Points on a triangle mesh: ``face`` (r,) triangle index, ``barycentric`` (r, 3) weights of
    the triangle's vertices, ``xyz`` (r, 3) positions, ``vertex`` (r,) the mesh vertex with the
    smallest |grad U| (the paper's discrete answer), ``residual`` (r,) |sum_i b_i exp^{-1}(v_i)| at
    that vertex (length units; 0 at an exact centre of mass)."""

    face: np.ndarray
    barycentric: np.ndarray
    xyz: np.ndarray
    vertex: np.ndarray
    residual: np.ndarray


class CenterOfMassSolver:
    """Centre of mass of n points on a mesh region from the gradient polygons of its vertices.

    vertices (m, 3), faces (t, 3); allowed (k,) the vertices where the centre may sit; gradient
    (k, n, 2) their gradient polygons in tangent coordinates and gradient3 (k, n, 3) the same
    vectors in space.
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, allowed: np.ndarray,
                 gradient: np.ndarray, gradient3: np.ndarray):
        self.V, self.F = vertices, faces
        self.allowed = np.asarray(allowed, dtype=np.int64)
        self.gradient, self.gradient3 = gradient, gradient3
        self.row = np.full(len(vertices), -1)
        self.row[self.allowed] = np.arange(len(self.allowed))
        fv = faces.ravel()
        cnt = np.bincount(fv, minlength=len(vertices))
        self.vf_start = np.concatenate([[0], np.cumsum(cnt)])
        self.vf = np.argsort(fv, kind="stable") // 3
        self.valence = cnt
        e1 = vertices[faces[:, 1]] - vertices[faces[:, 0]]
        e2 = vertices[faces[:, 2]] - vertices[faces[:, 0]]
        self.e1, self.e2 = e1, e2

    def solve(self, weights: np.ndarray, budget: int = 1 << 22) -> SurfacePoints:
        """weights (r, n) (normalised to sum 1) -> the centres of mass as :class:`SurfacePoints`."""
        w = np.atleast_2d(np.asarray(weights, dtype=np.float64))
        s = w.sum(1, keepdims=True)
        w = w / np.where(s != 0, s, 1.0)
        if len(self.allowed) == 0:
            raise ValueError("no vertex available to place the centre of mass on")
        G = self.gradient
        best = np.empty(len(w), dtype=np.int64)
        resid = np.empty(len(w))
        step = max(1, budget // max(len(self.allowed), 1))
        for i in range(0, len(w), step):
            r2 = (np.einsum("qn,knd->qkd", w[i:i + step], G) ** 2).sum(-1)     # (c, k)
            j = np.argmin(r2, axis=1)
            best[i:i + step] = self.allowed[j]
            resid[i:i + step] = np.sqrt(r2[np.arange(len(j)), j])
        # one-ring triangles of the best vertex, padded
        K = int(self.valence[best].max())
        offs = np.arange(K)[None, :]
        valid = offs < self.valence[best][:, None]
        cf = self.vf[np.minimum(self.vf_start[best][:, None] + offs, len(self.vf) - 1)]   # (r, K)
        rows = self.row[self.F[cf]]                                                       # (r, K, 3)
        valid &= (rows >= 0).all(-1)
        rows = np.maximum(rows, 0)
        # R at the three vertices, in space: sum_i b_i exp^{-1}(v_i)
        R = np.einsum("rn,rkvnd->rkvd", w, self.gradient3[rows])                          # (r, K, 3, 3)
        e1, e2 = self.e1[cf], self.e2[cf]
        # solve R0 + la (R1 - R0) + lb (R2 - R0) = 0 in the triangle's plane (least squares)
        A1, A2, b0 = R[:, :, 1] - R[:, :, 0], R[:, :, 2] - R[:, :, 0], -R[:, :, 0]
        # express in the plane basis (e1, e2): project with the Gram system of (e1, e2)
        def coords(x):
            return np.stack([(x * e1).sum(-1), (x * e2).sum(-1)], -1)
        M = np.stack([coords(A1), coords(A2)], -1)                                        # (r, K, 2, 2)
        rhs = coords(b0)
        det = M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] * M[..., 1, 0]
        ok = valid & (np.abs(det) > 1e-300)
        dd = np.where(ok, det, 1.0)
        la = (rhs[..., 0] * M[..., 1, 1] - M[..., 0, 1] * rhs[..., 1]) / dd
        lb = (M[..., 0, 0] * rhs[..., 1] - M[..., 1, 0] * rhs[..., 0]) / dd
        lam = np.stack([1 - la - lb, la, lb], -1)
        # the triangle containing the zero (least negative barycentric first)
        score = np.where(ok, lam.min(-1), -np.inf)
        k = np.argmax(score, axis=1)
        r = np.arange(len(w))
        face = cf[r, k]
        inside = score[r, k] >= -1e-9
        bary = np.clip(lam[r, k], 0, None)
        bary /= bary.sum(1, keepdims=True)
        # no zero around the vertex (or no usable triangle): the vertex itself
        pos = np.argmax(self.F[face] == best[:, None], axis=1)
        vb = np.zeros((len(w), 3))
        vb[r, pos] = 1.0
        bary = np.where(inside[:, None], bary, vb)
        xyz = np.einsum("rk,rkd->rd", bary, self.V[self.F[face]])
        return SurfacePoints(face=face, barycentric=bary, xyz=xyz, vertex=best, residual=resid)
