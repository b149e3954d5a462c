"""Inverse exponential map exp_p^{-1}(v) from exact geodesic distance fields.

For a source v with exact distance field d (one value per mesh vertex), the first segment of the
geodesic from a vertex p towards v is found locally, without tracing the path (Rustamov 2010,
section 6 asks for that segment; tracing it per (p, v) pair re-propagates every time):

* through a triangle (p, a, b): unfold it flat with p at the origin; the virtual source S is where
  the circles of radius d(a) around a and d(b) around b meet on the far side of ab. If the ray
  p -> S passes between a and b, the geodesic may enter p through that triangle; its distance
  mismatch is | |S| - d(p) |.
* through a neighbour a (a geodesic along an edge, or via a saddle vertex): mismatch
  | d(p) - d(a) - |pa| |.

The candidate with the smallest mismatch over p's one-ring wins. Its direction is mapped to the
tangent plane at p either by projecting along the vertex normal (Max 1999 weights, ``"project"``)
or by Welch–Witkin flattening of the one-ring (angles scaled to sum 2 pi, ``"flatten"``), then
rescaled to length d(p).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mesh.tables import CornerTable
from .frames import TangentFrames

# relative rounding slack when testing whether S lies in the corner's wedge
_WEDGE_EPS = 1e-9


@dataclass
class Candidates:
    """Best first-segment candidate per (vertex, source): chosen ``corner`` (q, n) index into the
    corner table, angle ``phi`` (q, n) inside that corner measured from p->a, ``kind`` (q, n)
    0 = through the triangle, 1 = via vertex a, 2 = via vertex b, ``mismatch`` (q, n) in length
    units, ``t`` (q, n) where the ray crosses the opposite edge a->b (0 at a, 1 at b)."""

    corner: np.ndarray
    phi: np.ndarray
    kind: np.ndarray
    mismatch: np.ndarray
    t: np.ndarray
    source: np.ndarray | None = None  # (q, n, 2) virtual source in the corner's unfolding
    cos_sin: np.ndarray | None = None  # (q, n, 2) (cos phi, sin phi)


def _corners_of(ct: CornerTable, points: np.ndarray):
    """Corners of the given vertices, grouped per vertex: (corner ids, segment starts, counts)."""
    counts = ct.valence[points]
    starts = ct.vertex_start[points]
    total = int(counts.sum())
    seg = np.repeat(np.arange(len(points)), counts)
    offs = np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts)
    cid = ct.by_vertex[np.repeat(starts, counts) + offs]
    seg_start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    return cid, seg, seg_start


def _corner_geometry(ct: CornerTable) -> dict:
    """Per-corner constants of the unfolding (cached on the table): B = (lb cos th, lb sin th),
    AB = B - A, |AB|, 1/|AB|."""
    geo = getattr(ct, "_unfold", None)
    if geo is None:
        Bx, By = ct.lb * np.cos(ct.angle), ct.lb * np.sin(ct.angle)
        ABx = Bx - ct.la
        L2 = ABx**2 + By**2
        geo = ct._unfold = dict(Bx=Bx, By=By, ABx=ABx, L2=L2, invL=1 / np.sqrt(L2))
    return geo


def first_segments(ct: CornerTable, dist: np.ndarray, points: np.ndarray) -> Candidates:
    """Locate the first geodesic segment from every vertex in ``points`` (q,) towards each of the
    n sources whose exact distance fields are the columns of ``dist`` (m, n). Vectorised over all
    (corner, source) pairs; only the winning candidate of each (vertex, source) gets its angle."""
    points = np.asarray(points, dtype=np.int64)
    cid, seg, seg_start = _corners_of(ct, points)
    val = ct.valence[points]
    if len(val) and (val.min() == 0 or val.max() >= 4096):
        raise ValueError("first_segments: a query vertex has no faces or over 4095 of them")
    geo = _corner_geometry(ct)
    p, a, b = ct.p[cid], ct.a[cid], ct.b[cid]
    la, lb = ct.la[cid][:, None], ct.lb[cid][:, None]
    Bx, By, ABx = geo["Bx"][cid][:, None], geo["By"][cid][:, None], geo["ABx"][cid][:, None]
    L2, invL = geo["L2"][cid][:, None], geo["invL"][cid][:, None]
    dp, da, db = dist[p], dist[a], dist[b]  # (Cq, n)
    with np.errstate(invalid="ignore", over="ignore"):
        da2 = da * da
        x = (da2 - db * db + L2) * (0.5 * invL)
        h2 = da2 - x * x
        h = np.sqrt(np.maximum(h2, 0.0))
        # S = A + x u + h w, u = AB/|AB|, w = (ABy, -ABx)/|AB| (away from p)
        Sx = la + (x * ABx + h * By) * invL
        Sy = (x * By - h * ABx) * invL
        sn = np.sqrt(Sx * Sx + Sy * Sy)
        tol = _WEDGE_EPS * sn
        ok = (h2 >= -1e-9 * L2) & (Sy >= -tol) & (Sx * By - Sy * Bx >= -tol * lb)
        mis_s = np.where(ok, np.abs(sn - dp), np.inf)
        mis_a = np.abs(dp - da - la)
        mis_b = np.abs(dp - db - lb)
    mis = np.fmin(np.fmin(mis_s, mis_a), mis_b)  # fmin: NaN (unreached) loses
    mis[np.isnan(mis)] = np.inf
    # per vertex: the corner with the smallest mismatch, in one reduction: non-negative doubles
    # order like their bit patterns, so the corner's rank within its vertex rides in the low 12
    # mantissa bits (a relative 1e-12 of the mismatch; valence < 4096)
    rank = (np.arange(len(cid)) - seg_start[seg])[:, None]
    key = (mis.view(np.int64) & ~np.int64(0xFFF)) | rank
    best = seg_start[:, None] + (np.minimum.reduceat(key, seg_start, axis=0) & 0xFFF)  # (q, n)
    take = lambda arr: np.take_along_axis(arr, best, 0)  # noqa: E731
    ms, ma = take(mis_s), take(mis_a)
    m = take(mis)
    kind = np.where(ms == m, 0, np.where(ma == m, 1, 2))
    corner = cid[best]
    th = ct.angle[corner]
    sx, sy = take(Sx), take(Sy)  # finite where kind == 0, the only place they are used
    phi = np.where(kind == 0, np.clip(np.arctan2(sy, sx), 0.0, th), np.where(kind == 1, 0.0, th))
    # where the ray crosses a->b: t = cross(A, d) / cross(d, AB), d = (cos phi, sin phi)
    cx, snp = np.cos(phi), np.sin(phi)
    gABx, gBy = geo["ABx"][corner], geo["By"][corner]
    with np.errstate(invalid="ignore", divide="ignore"):
        t = (ct.la[corner] * snp) / (cx * gBy - snp * gABx)
    t = np.where(kind == 1, 0.0, np.where(kind == 2, 1.0, np.clip(np.nan_to_num(t), 0.0, 1.0)))
    return Candidates(
        corner=corner,
        phi=phi,
        kind=kind,
        mismatch=m,
        t=t,
        source=np.stack([sx, sy], -1),
        cos_sin=np.stack([cx, snp], -1),
    )


def exp_map_inverse(
    ct: CornerTable,
    frames: TangentFrames,
    dist: np.ndarray,
    points: np.ndarray,
    candidates: Candidates | None = None,
) -> np.ndarray:
    """Gradient polygons g_i = exp_p^{-1}(v_i): (q, n, 2) tangent vectors, in the mesh's length
    unit, at every vertex p of ``points`` (q,) towards the n sources of ``dist`` (m, n)."""
    cand = candidates if candidates is not None else first_segments(ct, dist, points)
    u = frames.to_tangent(cand.corner, cand.phi, cand.cos_sin)  # (q, n, 2)
    d = dist[np.asarray(points)]  # (q, n)
    return u * d[..., None]


def log_map(ct: CornerTable, frames: TangentFrames, dist: np.ndarray, source: int) -> np.ndarray:
    """exp_s^{-1}(x) for every vertex x reached by the distance field ``dist`` (m,) of one source
    vertex s: (m, 2) tangent vectors at s (NaN where not reached).

    Each vertex takes the polar angle (at s) of the point where its geodesic to s crosses the
    opposite edge of its first segment, interpolated along that edge from the angles of the edge's
    ends, resolved outwards from the one-ring of s (the paper's second scenario: one propagation
    from the point, then O(n) per polygon).
    """
    m = ct.n_vertices
    ang = np.full(m, np.nan)
    ring = ct.by_vertex[ct.vertex_start[source] : ct.vertex_start[source + 1]]
    # one-ring of s: directions straight from the tangent frame of s
    na = frames.to_tangent(ring, np.zeros(len(ring)))
    nb = frames.to_tangent(ring, ct.angle[ring])
    ang[ct.a[ring]] = np.arctan2(na[:, 1], na[:, 0])
    ang[ct.b[ring]] = np.arctan2(nb[:, 1], nb[:, 0])
    ang[source] = 0.0
    reached = np.flatnonzero(np.isfinite(dist))
    todo = reached[np.isnan(ang[reached])]
    if len(todo):
        cand = first_segments(ct, dist[:, None], todo)
        c, t, kind = cand.corner[:, 0], cand.t[:, 0], cand.kind[:, 0]
        ua, ub = ct.a[c], ct.b[c]
        need_a = (kind == 1) | ((kind == 0) & (t < 1))
        need_b = (kind == 2) | ((kind == 0) & (t > 0))
        # in the unfolding of x's corner (x at the origin, a, b) the source s sits at S: the angle
        # at s between the geodesics to a and to x is the angle at S between S->a and S->x
        th = ct.angle[c]
        S = cand.source[:, 0]
        A = np.stack([ct.la[c], np.zeros(len(c))], -1)
        B = np.stack([ct.lb[c] * np.cos(th), ct.lb[c] * np.sin(th)], -1)
        psi = lambda P: np.arctan2(P[:, 1] - S[:, 1], P[:, 0] - S[:, 0])  # noqa: E731
        px = psi(np.zeros_like(A))
        da = np.where(kind == 0, np.angle(np.exp(1j * (px - psi(A)))), 0.0)
        db = np.where(kind == 0, np.angle(np.exp(1j * (px - psi(B)))), 0.0)
        pending = np.ones(len(todo), dtype=bool)
        while pending.any():
            k = np.flatnonzero(pending)
            ready = (~need_a[k] | ~np.isnan(ang[ua[k]])) & (~need_b[k] | ~np.isnan(ang[ub[k]]))
            if not ready.any():
                break
            k = k[ready]
            aa = np.where(need_a[k], ang[ua[k]] + da[k], ang[ub[k]] + db[k])
            bb = np.where(need_b[k], ang[ub[k]] + db[k], aa)
            diff = np.angle(np.exp(1j * (bb - aa)))
            ang[todo[k]] = aa + t[k] * diff
            pending[k] = False
    out = np.full((m, 2), np.nan)
    ok = ~np.isnan(ang) & np.isfinite(dist)
    out[ok] = dist[ok, None] * np.stack([np.cos(ang[ok]), np.sin(ang[ok])], -1)
    return out
