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

import math
from dataclasses import dataclass

import numpy as np

from ..mesh.tables import CornerTable

TANGENT_MODES = ("project", "flatten")

# relative rounding slack when testing whether S lies in the corner's wedge
_WEDGE_EPS = 1e-9

# a shot ray whose exit point is within this fraction of its edge from an end passes through that
# vertex: the edge test already grants 1e-9 of slack past the ends (the exit edge is rounding's
# choice there, not geometry's), rays through a vertex miss it by ~1e-13 of an edge after a hundred
# triangles, and snapping onto it moves the ray by at most 1e-9 of an edge
_VERTEX_T = 1e-9
# ... when it arrives there: the way back lies in the exit face's corner at that vertex (to this
# many radians of rounding); a ray that only clips the corner (entering and leaving the face a
# hair from the vertex, already past it) crosses the edge as anywhere else
_VERTEX_A = 1e-9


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


class TangentFrames:
    """Per-vertex 2-D tangent coordinates, for either tangent mode.

    ``to_tangent(corner, phi)`` maps a direction at angle phi inside a corner to a unit 2-D vector in
    the tangent plane of the corner's vertex.

    "project" is only a map of the one-ring onto the tangent plane where every face of the ring
    keeps its orientation there. A ring with a face folded over (a sliver turned back onto its
    neighbours, common in scans) projects onto itself twice: directions in the folded face land
    on the wrong side, and gradient polygons there wind wrongly (a notch in the inside, or a
    polygon refused for a cut locus it does not have). Such vertices (``folded``) take the
    intrinsic Welch–Witkin flattening instead, which is a bijection of every ring.
    """

    def __init__(self, ct: CornerTable, mode: str = "project"):
        if mode not in TANGENT_MODES:
            raise ValueError(f"unknown tangent mode {mode!r}; choose one of {TANGENT_MODES}")
        self.ct, self.mode = ct, mode
        if mode == "flatten":
            self.start, self.scale = ct.ring_angles()
            # the flattened angle 0 is the ring's first edge: lift along that edge's projection
            first = np.full(ct.n_vertices, len(ct.p), dtype=np.int64)
            np.minimum.at(first, ct.p, np.where(self.start == 0, np.arange(len(ct.p)), len(ct.p)))
        else:
            first = np.full(ct.n_vertices, len(ct.p), dtype=np.int64)
            np.minimum.at(first, ct.p, np.arange(len(ct.p)))
        first = np.minimum(first, len(ct.p) - 1)
        n = ct.normals()
        self.folded = np.zeros(ct.n_vertices, dtype=bool)
        if mode == "project":
            # a corner whose triangle's orientation does not survive the projection (e1 x e2 . n <= 0)
            flip = (np.cross(ct.e1, ct.e2) * n[ct.p]).sum(1) <= 0
            self.folded[ct.p[flip]] = True
            if self.folded.any():
                self.start, self.scale = ct.ring_angles()
                zero = np.full(ct.n_vertices, len(ct.p), dtype=np.int64)
                np.minimum.at(zero, ct.p, np.where(self.start == 0, np.arange(len(ct.p)), len(ct.p)))
                first = np.where(self.folded, np.minimum(zero, len(ct.p) - 1), first)
        u = ct.e1[first] - (ct.e1[first] * n).sum(1)[:, None] * n
        ln = np.sqrt((u**2).sum(1))
        u = u / np.where(ln > 0, ln, 1.0)[:, None]
        self.normal, self.u, self.v = n, u, np.cross(n, u)

    def lift(self, points: np.ndarray, g: np.ndarray) -> np.ndarray:
        """Tangent vectors g (..., 2) at vertices ``points`` (...) as vectors in space (..., 3), in
        the plane normal to the vertex normal (for "flatten", up to the flattening's distortion)."""
        return g[..., :1] * self.u[points] + g[..., 1:] * self.v[points]

    def to_tangent(
        self, corner: np.ndarray, phi: np.ndarray, cos_sin: np.ndarray | None = None
    ) -> np.ndarray:
        """Unit 2-D tangent vectors (..., 2) at the corners' vertices for the directions at angle
        ``phi`` inside ``corner`` (``cos_sin`` (..., 2) may pass cos/sin of phi already known)."""
        ct = self.ct
        p = ct.p[corner]
        if self.mode == "flatten":
            ang = self.scale[p] * (self.start[corner] + phi)
            return np.stack([np.cos(ang), np.sin(ang)], -1)
        E = getattr(self, "_E", None)
        if E is None:  # e1, e2 of every corner in its vertex's tangent coordinates
            u, v = self.u[ct.p], self.v[ct.p]
            E = self._E = np.stack(
                [(ct.e1 * u).sum(1), (ct.e1 * v).sum(1), (ct.e2 * u).sum(1), (ct.e2 * v).sum(1)], 1
            )
        Ec = E[corner]
        c, s = (cos_sin[..., 0], cos_sin[..., 1]) if cos_sin is not None else (np.cos(phi), np.sin(phi))
        x = c * Ec[..., 0] + s * Ec[..., 2]
        y = c * Ec[..., 1] + s * Ec[..., 3]
        ln = np.sqrt(x * x + y * y)
        flat = ln < 1e-12  # direction along the normal: keep the in-plane angle instead
        ln = np.where(flat, 1.0, ln)
        out = np.stack([np.where(flat, 1.0, x / ln), np.where(flat, 0.0, y / ln)], -1)
        fold = self.folded[p]
        if fold.any():
            ang = self.scale[p[fold]] * (self.start[corner[fold]] + np.asarray(phi)[fold])
            out[fold] = np.stack([np.cos(ang), np.sin(ang)], -1)
        return out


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
        bnd = ct.boundary_vertex
        for _ in range(max_steps):
            if active.size == 0:
                break
            a = active
            ff = cur_f[a]
            nrm = self.normal[ff]
            sg, cj = single[a], cur_j[a]
            if sg.all():
                js = [(cj, None)]
            else:  # (edge, rays that look at it): the scalar path's order, edge by edge
                js = [(np.where(sg, cj, (cj + 1) % 3), None), ((cj + 2) % 3, ~sg if sg.any() else None)]
            best_s = np.full(len(a), np.inf)
            best_j = np.zeros(len(a), dtype=np.int64)
            best_t = np.zeros(len(a))
            # an exit at s ~ 0 through an edge the ray starts on is only taken when nothing else is
            tiny = 1e-9 * np.maximum(rem[a], 1e-300)
            for j, use in js:
                U = V[F[ff, j]]
                W = V[F[ff, (j + 1) % 3]]
                e = W - U
                den = (_cross(d[a], e) * nrm).sum(1)
                with np.errstate(divide="ignore", invalid="ignore"):
                    s = (_cross(U - x[a], e) * nrm).sum(1) / den
                    t = (_cross(x[a] - U, d[a]) * nrm).sum(1) / (-den)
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
                gv, wv = g[vert], F[fg[vert], lw]
                x[gv] = V[wv]
                out_v = bnd[wv]
                ok[gv[out_v]] = False
                out[gv[out_v]] = x[gv[out_v]]
                through = gv[~out_v]
                c_out, _, d[through] = _through_vertex(ct, 3 * fg[vert][~out_v] + lw[~out_v], al[~out_v])
                cur_f[through] = c_out // 3
                cur_j[through] = (c_out % 3 + 1) % 3
                single[through] = True
                g, jj, fg, U, W = g[~vert], jj[~vert], fg[~vert], U[~vert], W[~vert]
            tw = self.twin[fg * 3 + jj]
            edge_out = tw < 0
            ok[g[edge_out]] = False
            out[g[edge_out]] = x[g[edge_out]]
            g2, tw2 = g[~edge_out], tw[~edge_out]
            nf = tw2 // 3
            # unfold the direction across the edge: keep its along-edge part, turn the rest
            eu = (W - U)[~edge_out]
            eu = eu / np.linalg.norm(eu, axis=1)[:, None]
            w_old = _cross(self.normal[fg[~edge_out]], eu)  # in the old face, pointing inwards
            w_new = _cross(self.normal[nf], -eu)  # in the new face, inwards there
            along = (d[g2] * eu).sum(1)
            across = (d[g2] * w_old).sum(1)  # negative: leaving the old face
            d[g2] = along[:, None] * eu - across[:, None] * w_new
            d[g2] /= np.linalg.norm(d[g2], axis=1)[:, None]
            cur_f[g2] = nf
            cur_j[g2] = tw2 % 3
            single[g2] = False
            active = np.concatenate([g2, through]) if len(through) else g2
        return out, ok, d, end_n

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
        known, convert = self._faces.get, self._face
        inf = math.inf
        sqrt = math.sqrt
        v_lo, v_hi = _VERTEX_T, 1 - _VERTEX_T
        n_rays = len(f)
        outs, oks, dirs, norms, faces = [], [], [], [], []
        for f0, k0, (x0, x1, x2), (d0, d1, d2), r in zip(
            f.tolist(), k.tolist(), x.tolist(), d.tolist(), rem.tolist()
        ):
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
                    E1, E2 = ct.e1[c].tolist(), ct.e2[c].tolist()
                    al = float(
                        np.arctan2(
                            -(0.0 + d0 * E2[0] + d1 * E2[1] + d2 * E2[2]),
                            -(0.0 + d0 * E1[0] + d1 * E1[1] + d2 * E1[2]),
                        )
                    )
                    th = float(ct.angle[c])
                    arrive = al >= -_VERTEX_A and al <= th + _VERTEX_A
                else:
                    arrive = False
                if arrive:  # through it
                    x0, x1, x2 = P[lw]
                    wv = ids[lw]
                    if ct.boundary_vertex[wv]:
                        ok, out = False, (x0, x1, x2)
                        break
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
                    d0, d1, d2 = cs * E1[0] + sn * E2[0], cs * E1[1] + sn * E2[1], cs * E1[2] + sn * E2[2]
                    ff = c // 3
                    rec = known(ff) or convert(ff)
                    js = ((c % 3 + 1) % 3,)  # out through the edge opposite the vertex
                    continue
                tw = twins[best_j]
                if tw < 0:  # through the boundary: the start face stays
                    ok, out = False, (x0, x1, x2)
                    break
                nf = tw // 3
                # unfold the direction across the edge: keep its along-edge part, turn the rest
                ln = sqrt(0.0 + e0 * e0 + e1 * e1 + e2 * e2)
                q0, q1, q2 = _over(e0, e1, e2, ln)
                o0, o1, o2 = n1 * q2 - n2 * q1, n2 * q0 - n0 * q2, n0 * q1 - n1 * q0  # w_old
                rec = known(nf) or convert(nf)
                m0, m1, m2 = rec[1]
                p0, p1, p2 = -q0, -q1, -q2
                v0, v1, v2 = m1 * p2 - m2 * p1, m2 * p0 - m0 * p2, m0 * p1 - m1 * p0  # w_new
                along = 0.0 + d0 * q0 + d1 * q1 + d2 * q2
                across = 0.0 + d0 * o0 + d1 * o1 + d2 * o2
                d0, d1, d2 = along * q0 - across * v0, along * q1 - across * v1, along * q2 - across * v2
                d0, d1, d2 = _over(d0, d1, d2, sqrt(0.0 + d0 * d0 + d1 * d1 + d2 * d2))
                ff = nf
                j0 = tw % 3
                js = ((j0 + 1) % 3, (j0 + 2) % 3)  # leave through one of the other two
            outs.append(out)
            oks.append(ok)
            dirs.append((d0, d1, d2))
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
