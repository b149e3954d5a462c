"""Riemannian centre of mass: the point x of the surface minimising U(x) = sum_i b_i d^2(x, v_i).

This is the unique reconstruction of a point from its surface coordinates (Karcher 1977;
Rustamov 2010, sections 3 and 5) and the inverse map used by correspondence refinement.

Inside one triangle the exact distance from v_i is |x - S_i| in the triangle's unfolding, S_i the
virtual source of v_i seen from that triangle (found from the exact distances at its three
vertices). So on a triangle U(x) = |x - x*|^2 + const with x* = sum_i b_i S_i (for sum b_i = 1):
its minimiser over the triangle is the point of the triangle closest to x*.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class SurfacePoints:
    """Points on a triangle mesh: ``face`` (r,) triangle index, ``barycentric`` (r, 3) weights of
    the triangle's vertices, ``xyz`` (r, 3) positions, ``vertex`` (r,) the mesh vertex minimising U
    (the paper's discrete answer), ``energy`` (r,) U at the point (squared length units)."""

    face: np.ndarray
    barycentric: np.ndarray
    xyz: np.ndarray
    vertex: np.ndarray
    energy: np.ndarray


def _closest_in_triangle(x: np.ndarray, P1x: np.ndarray, P2: np.ndarray) -> np.ndarray:
    """Barycentric coordinates (..., 3) of the point of triangle (0, (P1x, 0), P2) closest to x
    (..., 2). All arrays broadcast."""
    # barycentric of x itself
    x2, y2 = P2[..., 0], P2[..., 1]
    l2 = x[..., 1] / y2
    l1 = (x[..., 0] - l2 * x2) / P1x
    l0 = 1 - l1 - l2
    bary = np.stack([l0, l1, l2], -1)
    inside = (bary >= 0).all(-1)
    P = [np.zeros_like(x), np.stack([P1x, np.zeros_like(P1x)], -1), P2]
    best_d = np.full(x.shape[:-1], np.inf)
    best = bary.copy()
    for i, j in ((0, 1), (1, 2), (2, 0)):
        e = P[j] - P[i]
        t = np.clip(((x - P[i]) * e).sum(-1) / np.maximum((e * e).sum(-1), 1e-300), 0, 1)
        q = P[i] + t[..., None] * e
        d = ((q - x) ** 2).sum(-1)
        upd = d < best_d
        bb = np.zeros(x.shape[:-1] + (3,))
        bb[..., i] = 1 - t
        bb[..., j] = t
        best = np.where((upd & ~inside)[..., None], bb, best)
        best_d = np.where(upd, d, best_d)
    return best


class CenterOfMassSolver:
    """Minimises U on a mesh region given the exact distance fields of the n points.

    vertices (m, 3), faces (t, 3), dist (m, n) exact distances (inf where unknown), allowed (m,)
    bool: vertices where the minimiser may sit (e.g. the polygon's inside and its one-ring).
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, dist: np.ndarray, allowed: np.ndarray):
        self.V, self.F, self.dist = vertices, faces, dist
        self.allowed = np.flatnonzero(allowed & np.isfinite(dist).all(1))
        # per-face 2-D frame: P0 = 0, P1 = (l01, 0), P2 = (x2, y2)
        e1 = vertices[faces[:, 1]] - vertices[faces[:, 0]]
        e2 = vertices[faces[:, 2]] - vertices[faces[:, 0]]
        self.l01 = np.sqrt((e1 ** 2).sum(1))
        u = e1 / self.l01[:, None]
        x2 = (e2 * u).sum(1)
        y2 = np.sqrt(np.maximum((e2 ** 2).sum(1) - x2 ** 2, 0))
        self.P2 = np.stack([x2, y2], 1)
        # vertex -> faces (CSR, padded)
        fv = faces.ravel()
        order = np.argsort(fv, kind="stable")
        cnt = np.bincount(fv, minlength=len(vertices))
        self.vf_start = np.concatenate([[0], np.cumsum(cnt)])
        self.vf = order // 3
        self.valence = cnt
        dd = dist[faces]                                           # (t, 3, n)
        finite = np.isfinite(dd).all((1, 2))
        dd = np.where(np.isfinite(dd), dd, 0.0)
        sq = dd ** 2
        P1sq = self.l01 ** 2
        P2sq = (self.P2 ** 2).sum(1)
        Sx = (P1sq[:, None] - sq[:, 1] + sq[:, 0]) / (2 * self.l01[:, None])
        Sy = (P2sq[:, None] - sq[:, 2] + sq[:, 0] - 2 * Sx * x2[:, None]) / (2 * y2[:, None])
        self.S = np.stack([Sx, Sy], -1)                            # (t, n, 2) virtual sources
        self.face_ok = finite

    def solve(self, weights: np.ndarray, chunk: int = 2048) -> SurfacePoints:
        """weights (r, n) (normalised to sum 1) -> the minimisers of U as :class:`SurfacePoints`."""
        w = np.atleast_2d(np.asarray(weights, dtype=np.float64))
        s = w.sum(1, keepdims=True)
        w = w / np.where(s != 0, s, 1.0)
        if len(self.allowed) == 0:
            raise ValueError("no vertex available to place the centre of mass on")
        D2 = self.dist[self.allowed] ** 2                          # (k, n)
        best = np.empty(len(w), dtype=np.int64)
        for i in range(0, len(w), chunk):
            U = D2 @ w[i:i + chunk].T                              # (k, c)
            best[i:i + chunk] = self.allowed[np.argmin(U, axis=0)]
        # candidate faces: the one-ring of the best vertex, padded
        K = int(self.valence[best].max())
        offs = np.arange(K)[None, :]
        valid = offs < self.valence[best][:, None]
        idx = np.minimum(self.vf_start[best][:, None] + offs, len(self.vf) - 1)
        cf = self.vf[idx]                                          # (r, K)
        valid &= self.face_ok[cf]
        S = self.S[cf]                                             # (r, K, n, 2)
        xs = np.einsum("rn,rknd->rkd", w, S)
        const = np.einsum("rn,rkn->rk", w, (S ** 2).sum(-1)) - (xs ** 2).sum(-1)
        bary = _closest_in_triangle(xs, self.l01[cf], self.P2[cf])
        P = np.stack([bary[..., 1] * self.l01[cf] + bary[..., 2] * self.P2[cf][..., 0],
                      bary[..., 2] * self.P2[cf][..., 1]], -1)
        U = ((P - xs) ** 2).sum(-1) + const
        U = np.where(valid, U, np.inf)
        k = np.argmin(U, axis=1)
        r = np.arange(len(w))
        face = cf[r, k]
        b = bary[r, k]
        xyz = np.einsum("rk,rkd->rd", b, self.V[self.F[face]])
        return SurfacePoints(face=face, barycentric=b, xyz=xyz, vertex=best, energy=U[r, k])
