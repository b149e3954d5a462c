"""The local region: the part of the mesh on which a polygon's exact distances are computed.

Exact distances from the corners are only needed at the points the construction reads (the
vertices inside the polygon and their neighbours), so the propagations run on a small submesh
around the polygon. This module owns that submesh end to end:

* the **bound** per corner (how far its propagation must reach) and the **candidate region**
  cut from Euclidean bounds (:func:`~core.mesh.tables.faces_near`);
* its **validation** (what pygeodesic cannot take, on the region only) and the restriction to
  the corners' connected piece;
* the exact **distances** on it (:func:`~core.distances.geodesic.distance_fields`);
* the **certificate** that no needed shortest path leaves the region, and the **growth** of the
  region while the certificate or the caller (the inside test reaching where the distances stop)
  asks for more.

Interface: :class:`RegionGrowth` proposes :class:`LocalDistances`; the caller classifies and
either asks to :meth:`~RegionGrowth.grow` or to :meth:`~RegionGrowth.certify` what it read.
:func:`region_around` is the single-centre region (one propagation from a point).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..distances.geodesic import distance_fields, distance_jobs
from ..errors import MeshError, PolygonError
from ..inputs import Progress
from ..mesh.tables import (
    CornerTable,
    Region,
    connected_components,
    extract_region,
    face_edges,
    faces_near,
    index_mask,
    trim_region,
    validate_region,
)

MAX_ATTEMPTS = 12


def edge_scale(V: np.ndarray, F: np.ndarray) -> float:
    """Median edge length of the triangles ``F`` (mesh length unit); 0 for none."""
    e = V[F[:, 1]] - V[F[:, 0]]
    ln = np.sqrt((e**2).sum(1))
    ln = ln[np.isfinite(ln)]
    return float(np.median(ln)) if len(ln) else 0.0


def refuse_multi_fans(region: Region, ct: CornerTable) -> None:
    """Raise :class:`MeshError` for region vertices whose faces form 2+ fans (pygeodesic silently
    stops propagating there)."""
    fans = ct.multi_fan_vertices()
    if len(fans):
        raise MeshError(
            f"non-manifold vertices near the polygon (faces meeting only at a vertex): "
            f"{region.to_global[fans][:5].tolist()}; Select > Select All by Trait > Non Manifold "
            "and rip or separate them"
        )


def region_around(
    V: np.ndarray, F: np.ndarray, point: int, radius: float, n_input: int | None = None
) -> tuple[Region, int, CornerTable]:
    """The validated region a geodesic of length ``radius`` from vertex ``point`` can reach, on
    the point's connected piece, the point's local index and the region's corner table.
    ``n_input``: ``V`` holds the input's vertices first and then points inserted into a copy
    (:func:`~core.mesh.tables.validate_region` does not name those as vertices)."""
    region = extract_region(V, F, faces_near(V, F, V[[point]], np.array([radius])))
    lab = connected_components(len(region.vertices), face_edges(region.faces))
    src = int(region.local([point])[0])
    region = extract_region(V, F, index_mask(len(F), region.face_global[lab[region.faces[:, 0]] == lab[src]]))
    region = trim_region(region, V, F, region.local([point]))
    validate_region(region, V, n_input)
    ct = CornerTable(region.vertices, region.faces)
    refuse_multi_fans(region, ct)
    return region, int(region.local([point])[0]), ct


@dataclass
class LocalDistances:
    """Exact distance fields of the corners on a validated local region.

    ``region`` the submesh (local indices), ``ct`` its corner table, ``corners`` (n,) the corners'
    local indices, ``dist`` (m, n) distance of local vertex k from corner i at [k, i] (``inf``
    past the corner's bound), ``corner_distances`` (n, n) d(v_j, v_i) at [j, i], ``h`` the median
    edge length near the polygon (mesh length unit), ``kind`` which candidate region it is
    ("certified": per-corner rings around the polygon, certified at their rim; "core": the
    corners' ball intersection, kept only if checked; "lens": the region that provably holds every
    needed geodesic).
    """

    region: Region
    ct: CornerTable
    corners: np.ndarray
    dist: np.ndarray
    corner_distances: np.ndarray
    h: float
    kind: str
    #: (n,) rings around the polygon's estimate each corner propagated on, and (n,) the faces of
    #: its region ("certified" regions only)
    rings: np.ndarray | None = None
    corner_faces: np.ndarray | None = None


class _LensGrowth:
    """The fallback growth (for what the certified rings do not settle: corners on different
    pieces, polygons too large to be injective): Euclidean ball bounds per corner, the checked
    ball intersection first, then the lens that provably holds every needed geodesic."""

    def __init__(
        self,
        vertices: np.ndarray,
        faces: np.ndarray,
        corners: np.ndarray,
        h: float,
        workers: int,
        progress,
        timings: dict,
        full_valence: Callable[[], np.ndarray],
    ):
        self.V, self.F, self.corners = vertices, faces, corners
        self.workers = workers
        self._progress = progress
        self.timings = timings
        self._P = P = vertices[corners]
        eu = np.sqrt(((P[:, None] - P[None]) ** 2).sum(-1))  # (n, n) Euclidean
        self.h = h
        ext = eu.max(1)
        # the bound per corner: first a guess from the Euclidean extent (geodesics are a little
        # longer), then what the restricted distances demand (they can only overestimate, so a
        # guess they fit is a valid bound); the region is the lens of those bounds
        self.prop = 1.05 * ext + 2 * h  # a guess: the farthest corner, a little longer
        self.reg = self.prop + 2 * h
        self.prev_faces = -1
        # first the intersection H of the corners' balls alone (where the polygon lies); if a needed
        # geodesic could leave it, the lens that provably holds them all
        self.tight = True
        self.attempt = 0
        self._valence = full_valence
        #: faces of every propagation run so far (retries included)
        self.propagated: list[int] = []

    # ------------------------------------------------------------------ candidate region + distances
    def distances(self) -> LocalDistances:
        """Cut, validate and propagate on the next candidate region until every corner reaches
        every other one within its bound."""
        V, F, c, h = self.V, self.F, self.corners, self.h
        while self.attempt < MAX_ATTEMPTS:
            self.attempt += 1
            self._progress(0.05)
            t0 = time.perf_counter()
            mask = faces_near(V, F, self._P, self.reg, hull="core" if self.tight else True, pad=2 * h)
            region = extract_region(V, F, mask)
            loc = region.local(c)
            # restrict to the component holding corner 0
            lab = connected_components(len(region.vertices), face_edges(region.faces))
            if (loc < 0).any():
                raise PolygonError("internal: a corner fell outside its own region")  # pragma: no cover
            same = lab[loc] == lab[loc[0]]
            if not same.all():
                if len(region.faces) == self.prev_faces or mask.all():
                    raise PolygonError(
                        f"corners {c[~same].tolist()} are on a different connected part of the "
                        f"mesh than corner {int(c[0])}; pick all corners on one piece"
                    )
                self.prev_faces = len(region.faces)
                self.reg = self.reg * 2
                self.prop = self.prop * 2
                continue
            keep = lab[region.faces[:, 0]] == lab[loc[0]]
            if not keep.all():
                region = extract_region(V, F, index_mask(len(F), region.face_global[keep]))
                loc = region.local(c)
            region = trim_region(region, V, F, loc)
            loc = region.local(c)
            validate_region(region, V)
            ct = CornerTable(region.vertices, region.faces)
            refuse_multi_fans(region, ct)
            self.propagated += [len(region.faces)] * len(loc)
            t1 = time.perf_counter()
            self.timings["region"] += t1 - t0
            dist = distance_fields(
                region.vertices,
                region.faces,
                loc,
                self.prop,
                workers=self.workers,
                progress=lambda f: self._progress(0.1 + 0.6 * f),
            )
            self.timings["geodesics"] += time.perf_counter() - t1
            cd = dist[loc]  # (n, n): d(v_j, v_i) at [j, i]
            if not np.isfinite(cd).all():
                # some corner not reached: grow (a long detour, or another component)
                miss = ~np.isfinite(cd).all(0)
                if len(region.faces) == self.prev_faces and self.attempt > 1 and mask.all():
                    raise PolygonError(
                        f"corners {c[miss].tolist()} cannot reach all other corners; "
                        "pick corners on one connected piece of surface"
                    )
                self.prev_faces = len(region.faces)
                self.prop = np.where(miss, self.prop * 2, self.prop)
                self.reg = self.prop + 2 * h
                continue
            # the farthest polygon point from a corner is (in the plane) a corner; if curvature makes
            # it farther, the caller's frontier check grows the bound
            need = cd.max(0) + 2 * h
            if (need > self.prop).any():
                self.prop = np.maximum(self.prop, 1.01 * need)
                self.reg = self.prop + 2 * h
                self.prev_faces = len(region.faces)
                continue
            self.prev_faces = len(region.faces)
            return LocalDistances(
                region=region,
                ct=ct,
                corners=loc,
                dist=dist,
                corner_distances=cd,
                h=h,
                kind="core" if self.tight else "lens",
            )
        raise PolygonError(
            "could not bound the polygon's region; the polygon may be too large "
            "to be injective, pick closer corners"
        )

    # ------------------------------------------------------------------ growth
    def grow(self) -> None:
        """The caller's construction reached where the distances stop: reach further."""
        self.prop = self.prop * 1.3
        self.reg = self.prop + 2 * self.h

    # ------------------------------------------------------------------ certificate
    def certify(self, local: LocalDistances, read: np.ndarray) -> bool:
        """Whether the distances at the local vertices ``read`` (k,) are exact; if not, the next
        :meth:`distances` uses a region that provably holds them."""
        read = read[np.isfinite(local.dist[read]).all(1)]
        if not self.tight or paths_stay_inside(local, read, self._valence()):
            return True
        self.tight = False
        return False


def paths_stay_inside(local: LocalDistances, read: np.ndarray, full_valence: np.ndarray) -> bool:
    """Whether no shortest path from a corner to a vertex of ``read`` can leave the region (then
    its distances there are exact).

    The distances were computed inside the region, so they can only be too long: D_i(p) >= d_i(p).
    A shortest path from corner i to a point p that left the region would cross its cut rim at
    some y with |y - v_i| + |y - p| <= d_i(p) <= D_i(p). If no rim vertex comes within two edges of
    that for any (i, p), every such path stays inside. ``full_valence`` (M,) faces per input vertex
    (tells the cut rim from the mesh's own boundary).
    """
    R = local.region
    rim = np.flatnonzero(local.ct.valence < full_valence[R.to_global])  # cut, not the mesh's own boundary
    if len(rim) == 0:
        return True
    o = R.vertices[read].mean(0)  # centred: the Gram expansion below stays accurate
    X = R.vertices[read] - o
    W = R.vertices[rim] - o
    slack = 2 * local.h
    step = max(1, (1 << 22) // max(len(read), 1))
    x2 = (X**2).sum(1)
    for k in range(0, len(rim), step):
        Wk = W[k : k + step]
        wp = np.sqrt(np.maximum((Wk**2).sum(1)[:, None] + x2[None] - 2 * (Wk @ X.T), 0.0))  # (w, p)
        for i, c in enumerate(local.corners):
            wv = np.sqrt(((Wk - (R.vertices[c] - o)) ** 2).sum(1))
            if ((wp - local.dist[read, i][None]).min(1) <= slack - wv).any():
                return False
    return True


# ---------------------------------------------------------------------- the certified rings
#: rings to start from per median edge of the polygon's diameter, and at least MIN_RINGS. Off by
#: default: the rings a polygon needs do not grow with its size on regular meshes, so a start that
#: scales with the polygon overshoots; growing a failing corner by what its certificate says it is
#: short costs less (bench/RESULTS.md has the comparison)
RINGS_PER_EDGE = 0.0
MIN_RINGS = 3
#: slack of the polygon estimate S, in edges per corner on the sum of distances
ESTIMATE_SLACK = 1.0
#: a polygon fewer median edges across than this starts from SMALL_RINGS rings (or as many as the
#: construction reads, if more) and an estimate slack of ESTIMATE_SLACK * (diameter /
#: SMALL_EDGES)^SLACK_POWER: the Euclidean estimate falls short of a geodesic polygon by about the
#: cube of its size (the arc-chord difference), so a small one needs little slack, and the rim
#: certificate holds right at the rim of what the construction reads. This keeps small polygons'
#: regions near the polygon's own size (a constant slack would add rings of margin they do not
#: need) at the price of a few more retries; larger polygons keep the full slack, since a cubic one
#: there makes corners retry (scripts/region_start_sweep.py compares the start policies)
SMALL_EDGES = 15.0
SMALL_RINGS = 2
SLACK_POWER = 3
MAX_ROUNDS = 6
#: a union of corner regions above this fraction of the mesh's faces is replaced by the corners'
#: whole connected piece: its distances need no certificate (it has no rim), and one propagation
#: per corner there costs less than more rounds of growing regions that end near it anyway (far-
#: apart corners, and polygons too large to be injective)
WHOLE_FRACTION = 0.4


def one_ring(faces: np.ndarray, n_vertices: int, vertices: np.ndarray, rings: int = 1) -> np.ndarray:
    """(k,) ``vertices`` and every vertex within ``rings`` edges of them (local indices of a
    submesh with ``faces`` (t, 3))."""
    m = np.zeros(n_vertices, dtype=bool)
    m[vertices] = True
    for _ in range(rings):
        m[faces[m[faces].any(1)]] = True
    return np.flatnonzero(m)


@dataclass
class CornerRegion:
    """One corner's certified propagation: its region's size (``rings``, ``faces``), the distances
    on it by input vertex (``to_global`` (m,), ``dist`` (m,)), and per rim edge (a, b) the exit
    point ``rim_y`` (e, 3) where the lower bound of :func:`rim_shortfall` is decided and
    ``rim_bound`` (e,) the least length of a path in the region to that point."""

    rings: int
    faces: int
    to_global: np.ndarray
    dist: np.ndarray
    rim_y: np.ndarray
    rim_bound: np.ndarray


def _subregion(region: Region, face_mask: np.ndarray) -> Region:
    """The masked faces of a region, as a region of the same input (indices composed)."""
    sub = extract_region(region.vertices, region.faces, face_mask)
    return Region(
        sub.vertices, sub.faces, region.to_global[sub.to_global], region.face_global[sub.face_global]
    )


def rim_edges(region: Region, valence: np.ndarray) -> np.ndarray:
    """(e, 2) the region's rim edges (local vertex pairs): its boundary edges that are exits.

    ``valence`` (m,) faces per region vertex in the whole mesh. A boundary edge of the region is
    an exit unless both its ends keep all their faces: then it is the mesh's own boundary, and a
    hole is no exit.
    """
    und = np.sort(face_edges(region.faces), axis=1)
    key = und[:, 0] * len(region.vertices) + und[:, 1]
    _, first, cnt = np.unique(key, return_index=True, return_counts=True)
    bnd = und[first[cnt == 1]]
    cut = np.bincount(region.faces.ravel(), minlength=len(region.vertices)) < valence
    return bnd[cut[bnd].any(1)]


def rim_exit_bound(
    A: np.ndarray, B: np.ndarray, da: np.ndarray, db: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Per rim edge, where a path leaving through it is shortest at the least: (y (e, 3), g (e,)).

    ``A``, ``B`` (e, 3) the edge's ends, ``da``, ``db`` (e,) the region's distances there. At the
    point y(t) = A + t (B - A)/L the region's distance is at least g(t) = max(da - t, db - (L - t))
    (it is 1-Lipschitz along the edge, which lies in the region). A path exiting at y(t) and
    ending at p is at least f(t) = g(t) + |y(t) - p| long. f falls on [0, t*] (slope -1 + at most
    1) and rises after, for every p, so its least value is at t* = (da - db + L) / 2, where g is
    (da + db - L) / 2: one point y* per edge serves every p, and g(t*) + |y* - p| is at least the
    segment bound g(t*) + dist(p, ab) (sharper where y* is not p's foot on the edge). t* is
    clipped to the edge for distances that break the Lipschitz bound by rounding.
    """
    L = np.sqrt(((B - A) ** 2).sum(1))
    t = np.clip(0.5 * (da - db + L), 0.0, L)
    g = np.maximum(da - t, db - (L - t))
    return A + (t / np.maximum(L, 1e-300))[:, None] * (B - A), g


def corner_region(
    region: Region, to_global: np.ndarray, dist: np.ndarray, rim: np.ndarray, rings: int = 0
) -> CornerRegion:
    """The certificate data of one propagation: ``region`` the submesh it ran on, ``to_global``
    (m,) its vertices' input indices, ``dist`` (m,) the distances from the corner on it, ``rim``
    (e, 2) its rim edges (:func:`rim_edges`)."""
    y, g = rim_exit_bound(
        region.vertices[rim[:, 0]], region.vertices[rim[:, 1]], dist[rim[:, 0]], dist[rim[:, 1]]
    )
    return CornerRegion(
        rings=rings, faces=len(region.faces), to_global=to_global, dist=dist, rim_y=y, rim_bound=g
    )


def rim_certified(c: CornerRegion, X: np.ndarray, d: np.ndarray) -> np.ndarray:
    """(q,) bool: distance ``d`` (q,) at points ``X`` (q, 3) is the true distance from the corner.

    Any path from the corner to p that leaves the region first exits at a point y on a rim edge
    (a, b), and its prefix lies in the region, so its length is at least d_R(y) + |y - p| >=
    g(t*) + |y* - p| (:func:`rim_exit_bound`). When d_R(p) is at most that over every rim edge, no
    path through the outside is shorter: d_R(p) is exact.
    """
    return rim_shortfall(c, X, d) == 0.0


def rim_shortfall(c: CornerRegion, X: np.ndarray, d: np.ndarray) -> np.ndarray:
    """(q,) by how much (length unit) ``d`` at ``X`` exceeds the rim bound of
    :func:`rim_certified`: 0 where certified, ``inf`` where ``d`` is unknown."""
    short = np.where(np.isfinite(d), 0.0, np.inf)
    idx = np.flatnonzero(np.isfinite(d))
    if len(c.rim_bound) == 0 or len(idx) == 0:
        return short
    Y, lb = c.rim_y, c.rim_bound
    o = X[idx].mean(0)  # centred: the Gram expansion stays accurate
    Xc, Yc = X[idx] - o, Y - o
    y2 = (Yc**2).sum(1)
    step = max(1, (1 << 21) // len(Y))
    for s in range(0, len(idx), step):
        sl = slice(s, s + step)
        x = Xc[sl]
        x2 = (x**2).sum(1)
        py = np.sqrt(np.maximum(x2[:, None] + y2[None] - 2 * (x @ Yc.T), 0.0))
        # the Gram form rounds (its squares by up to ~4 eps (|x|^2 + |y|^2), so a distance by up to
        # the root of that: 1e-8 of the polygon's size for a point next to an exit point): it only
        # selects the pairs that may be close, with that much margin, and they are decided exactly below
        gram = np.sqrt(16 * np.finfo(float).eps * (float(x2.max()) + float(y2.max())))
        close = lb[None] + py - d[idx[sl]][:, None] < 1e-9 * (1.0 + d[idx[sl]][:, None]) + gram
        if not close.any():
            continue
        pi, ei = np.nonzero(close)
        over = d[idx[sl]][pi] - (lb[ei] + np.sqrt(((X[idx[sl]][pi] - Y[ei]) ** 2).sum(1)))
        bad = over > 0
        np.maximum.at(short, idx[sl][pi[bad]], over[bad])
    return short


class _CertifiedGrowth:
    """Per-corner regions: the polygon's estimate plus k_i rings, certified at the rim.

    The estimate S of the polygon is {x : sum_j |x - v_j| <= max_i sum_j |v_i - v_j| + s n h} (in
    the plane the sum of distances is convex, so it peaks over the polygon at a corner; on the
    corners' connected part of it; s is :data:`ESTIMATE_SLACK`, less for a small polygon, see
    :data:`SMALL_EDGES`). Corner i propagates on S plus k_i rings of faces; the rim certificate
    (:func:`rim_certified`) then says where those distances are exact, and a corner whose
    certificate fails where the construction reads grows its own rings only, by about as many rings
    as edge lengths it is short (:func:`rim_shortfall`); k starts from :data:`MIN_RINGS`
    (:data:`SMALL_RINGS` for a small polygon).
    """

    def __init__(
        self,
        vertices: np.ndarray,
        faces: np.ndarray,
        corners: np.ndarray,
        h: float,
        workers: int,
        progress,
        timings: dict,
        full_valence: Callable[[], np.ndarray],
        rings: int | None = None,
        read_rings: int = 2,
    ):
        self.V, self.F, self.corners = vertices, faces, corners
        self.h, self.workers, self._progress, self.timings = h, workers, progress, timings
        self._valence = full_valence
        P = vertices[corners]
        eu = np.sqrt(((P[:, None] - P[None]) ** 2).sum(-1))
        n = len(corners)
        edges = float(eu.max()) / h  # the polygon's diameter in edges
        small = edges < SMALL_EDGES
        slack = ESTIMATE_SLACK * (min(1.0, edges / SMALL_EDGES) ** SLACK_POWER)
        self.level = float(eu.sum(1).max()) + slack * n * h
        # never fewer rings than the construction reads around the inside (outer rings of coordinates
        # read more): a region short of them fails its certificate by construction and retries
        k0 = max(SMALL_RINGS if small else MIN_RINGS, int(read_rings), int(np.ceil(RINGS_PER_EDGE * edges)))
        k0 = k0 if rings is None else int(rings)
        self.k = np.full(n, k0, dtype=np.int64)
        self.pad = 1.0  # the pool's margin, in units of (rings + 2) longest edges
        self.rounds = 0
        self.done: dict[int, CornerRegion] = {}
        self.given_up = False
        #: the corners' whole connected piece is the region (see :data:`WHOLE_FRACTION`); None: it
        #: has a defect, so regions keep growing instead
        self.whole: bool | None = False
        #: faces of every propagation run so far (retries included)
        self.propagated: list[int] = []

    # --------------------------------------------------------------- the pool and its rings
    def _pool(self):
        """The faces near S with enough margin for the largest k: (pool Region, ring number of
        every pool vertex from S (0 on S), faces per pool vertex in the whole mesh (exact where the
        rings reach)); None when no pool holds the rings (fall back)."""
        V, F, c = self.V, self.F, self.corners
        P = V[c]
        n = len(c)
        kmax = int(self.k.max())
        for _ in range(8):
            margin = self.pad * (kmax + 2) * self.h * 2.0
            centre = P.mean(0)
            rad = self.level / n + margin  # sum_j |x - v_j| >= n |x - centroid|
            with np.errstate(invalid="ignore"):
                d = np.abs(V - centre)
                box = (d[:, 0] <= rad) & (d[:, 1] <= rad) & (d[:, 2] <= rad)
            vid = np.flatnonzero(box)
            tot = np.sqrt(((V[vid][:, None] - P[None]) ** 2).sum(-1)).sum(1)
            keep = tot <= self.level + n * margin
            near = np.zeros(len(V), dtype=bool)
            near[vid[keep]] = True
            fm = near[F[:, 0]] | near[F[:, 1]] | near[F[:, 2]]
            pool = extract_region(V, F, fm)
            g = pool.to_global
            # every face of a vertex in ``near`` is in the pool, so its count there is the mesh's
            # (outside ``near``: unknown, and the rings must not reach there)
            val = np.bincount(pool.faces.ravel(), minlength=len(g))
            inner = near[g]
            loc = np.searchsorted(g, c)
            s = np.zeros(len(g), dtype=bool)
            s[np.searchsorted(g, vid[keep & (tot <= self.level)])] = True
            s[loc] = True
            # S on the corners' connected part of it
            ee = face_edges(pool.faces)
            lab = connected_components(len(g), ee[s[ee[:, 0]] & s[ee[:, 1]]])
            s &= np.isin(lab, lab[loc])
            hop = np.full(len(g), np.iinfo(np.int64).max)
            hop[s] = 0
            for r in range(kmax + 1):
                fv = pool.faces[(hop[pool.faces] == r).any(1)].ravel()
                hop[fv] = np.minimum(hop[fv], r + 1)
            if not (~inner & (hop <= kmax + 1)).any():
                return pool, hop, val
            if near.all():
                return None  # pragma: no cover
            self.pad *= 2.0
        return None  # pragma: no cover

    # --------------------------------------------------------------- distances
    def distances(self) -> LocalDistances | None:
        """Propagate every corner whose rings changed, on its own region; the union of the
        regions carries the distances (``inf`` where a corner's region ends). None: give up."""
        if self.given_up or self.rounds >= MAX_ROUNDS:
            return None
        self.rounds += 1
        self._progress(0.05)
        V, c = self.V, self.corners
        t0 = time.perf_counter()
        if self.whole:
            local = self._whole_piece(t0)
            if local is not None or self.given_up:
                return local
        got = self._pool()
        if got is None:
            self.given_up = True
            return None
        pool, hop, val = got
        PV, PF = pool.vertices, pool.faces
        kmax = int(self.k.max())
        # the union of the corners' regions, in pool-local indices first (the pool holds every
        # face around the vertices the rings reach, so trimming and rims are decided there)
        u = extract_region(PV, PF, hop[PF].min(1) <= kmax)
        ploc = np.searchsorted(pool.to_global, c)
        uloc = np.searchsorted(u.to_global, ploc)
        lab = connected_components(len(u.vertices), face_edges(u.faces))
        if (lab[uloc] != lab[uloc[0]]).any():
            # corners apart (other pieces, or a polygon no few rings join): the lens settles it
            self.given_up = True
            return None
        keep = lab[u.faces[:, 0]] == lab[uloc[0]]
        if not keep.all():
            u = _subregion(u, keep)
            uloc = np.searchsorted(u.to_global, ploc)
        u = trim_region(u, PV, PF, uloc)
        if len(u.faces) > WHOLE_FRACTION * len(self.F) and self.whole is not None:
            self.whole = True
            local = self._whole_piece(t0)
            if local is not None or self.given_up:
                return local
        uloc = np.searchsorted(u.to_global, ploc)
        union = Region(u.vertices, u.faces, pool.to_global[u.to_global], pool.face_global[u.face_global])
        validate_region(union, V)
        ct = CornerTable(union.vertices, union.faces)
        refuse_multi_fans(union, ct)
        hop_u = hop[u.to_global]
        val_u = val[u.to_global]
        # one region per distinct ring count (corners that agree share it, and its solver)
        todo = [i for i in range(len(c)) if not (i in self.done and self.done[i].rings == self.k[i])]
        groups: dict[int, list[int]] = {}
        for i in todo:
            groups.setdefault(int(self.k[i]), []).append(i)
        jobs, regs = [], []
        for k, members in groups.items():
            reg = extract_region(union.vertices, union.faces, hop_u[union.faces].min(1) <= k)
            reg = trim_region(reg, union.vertices, union.faces, np.searchsorted(reg.to_global, uloc[members]))
            src = np.searchsorted(reg.to_global, uloc[members])
            if (src >= len(reg.to_global)).any() or (
                reg.to_global[np.minimum(src, len(reg.to_global) - 1)] != uloc[members]
            ).any():
                self.given_up = True  # pragma: no cover
                return None
            jobs.append((reg.vertices, reg.faces, src, np.inf))
            regs.append((k, members, reg))
            self.propagated += [len(reg.faces)] * len(members)
        t1 = time.perf_counter()
        self.timings["region"] += t1 - t0
        fields = distance_jobs(jobs, workers=self.workers, progress=lambda f: self._progress(0.1 + 0.6 * f))
        t2 = time.perf_counter()
        self.timings["geodesics"] += t2 - t1
        for (k, members, reg), d in zip(regs, fields):
            gl = union.to_global[reg.to_global]
            rim = rim_edges(reg, val_u[reg.to_global])
            for j, i in enumerate(members):
                self.done[i] = corner_region(reg, gl, d[:, j], rim, k)
        # the distances of every corner on the union (input indices are sorted in both)
        m = len(union.vertices)
        dist = np.full((m, len(c)), np.inf)
        for i in range(len(c)):
            ci = self.done[i]
            p = np.clip(np.searchsorted(union.to_global, ci.to_global), 0, m - 1)
            ok = union.to_global[p] == ci.to_global
            dist[p[ok], i] = ci.dist[ok]
        self.timings["region"] += time.perf_counter() - t2
        cd = dist[uloc]
        if not np.isfinite(cd).all():
            miss = ~np.isfinite(cd).all(0)
            self._grow(miss)
            return self.distances()
        return LocalDistances(
            region=union,
            ct=ct,
            corners=uloc,
            dist=dist,
            corner_distances=cd,
            h=self.h,
            kind="certified",
            rings=np.array([self.done[i].rings for i in range(len(c))]),
            corner_faces=np.array([self.done[i].faces for i in range(len(c))]),
        )

    def _whole_piece(self, t0: float) -> LocalDistances | None:
        """Every corner propagated on the corners' whole connected piece (no rim: exact)."""
        V, F, c = self.V, self.F, self.corners
        lab = connected_components(len(V), face_edges(F))
        region = extract_region(V, F, lab[F[:, 0]] == lab[c[0]])
        loc = np.searchsorted(region.to_global, c)
        if (loc >= len(region.to_global)).any() or (
            region.to_global[np.minimum(loc, len(region.to_global) - 1)] != c
        ).any():
            self.given_up = True  # corners on other pieces: the lens says so
            return None
        region = trim_region(region, V, F, loc)
        loc = np.searchsorted(region.to_global, c)
        try:
            validate_region(region, V)
            ct = CornerTable(region.vertices, region.faces)
            refuse_multi_fans(region, ct)
        except MeshError:
            # a defect somewhere on the piece: keep growing regions that may stay clear of it
            self.whole = None
            return None
        self.propagated += [len(region.faces)] * len(c)
        t1 = time.perf_counter()
        self.timings["region"] += t1 - t0
        dist = distance_jobs(
            [(region.vertices, region.faces, loc, np.inf)],
            workers=self.workers,
            progress=lambda f: self._progress(0.1 + 0.6 * f),
        )[0]
        self.timings["geodesics"] += time.perf_counter() - t1
        for i in range(len(c)):
            self.done[i] = CornerRegion(
                rings=-1,
                faces=len(region.faces),
                to_global=region.to_global,
                dist=dist[:, i],
                rim_y=np.zeros((0, 3)),
                rim_bound=np.zeros(0),
            )
        cd = dist[loc]
        if not np.isfinite(cd).all():
            self.given_up = True  # not reachable on the piece: the lens says so
            return None
        return LocalDistances(
            region=region,
            ct=ct,
            corners=loc,
            dist=dist,
            corner_distances=cd,
            h=self.h,
            kind="certified",
            rings=np.full(len(c), -1),
            corner_faces=np.full(len(c), len(region.faces)),
        )

    def _grow(self, which: np.ndarray, extra: np.ndarray | None = None) -> None:
        if self.whole is True:
            self.given_up = True  # pragma: no cover  (no rim: nothing to grow)
            return
        before = self.k.copy()
        step = np.maximum(2, (self.k + 1) // 2)
        if extra is not None:
            step = np.maximum(step, extra)
        self.k = np.where(which, self.k + step, self.k)
        if (self.k == before).all():
            self.given_up = True  # pragma: no cover

    def grow(self) -> None:
        """The construction reached where some distances stop: more rings for every corner."""
        self._grow(np.ones(len(self.k), dtype=bool))

    def certify(self, local: LocalDistances, inside: np.ndarray, rings: int = 2) -> bool:
        """Certify every corner's distances where the construction read them (the inside vertices
        and ``rings`` rings around them: two for the inside test of their neighbours); grow the
        corners that fail."""
        R = local.region
        read = one_ring(R.faces, len(R.vertices), inside, rings=rings)
        X = R.vertices[read]
        need = np.zeros(len(self.corners))
        for i in range(len(self.corners)):
            need[i] = rim_shortfall(self.done[i], X, local.dist[read, i]).max(initial=0.0)
        fail = need > 0
        if fail.any():
            # about one ring per edge length short (a ring moves the rim about an edge further)
            extra = np.where(np.isfinite(need), np.ceil(need / self.h), 0).astype(np.int64) + 1
            self._grow(fail, extra)
            return False
        return True


class RegionGrowth:
    """Grows a polygon's local region until its distances are exact where they are read.

    vertices (M, 3), faces (T, 3) the whole (triangulated) input; corners (n,) input vertex
    indices. Use::

        growth = RegionGrowth(V, F, corners)
        while True:
            local = growth.distances()            # candidate region -> exact distances on it
            inside = classify(local)              # the caller's construction; None: reach further
            if inside is None: growth.grow()
            elif growth.certify(local, inside): break

    First the certified rings (:class:`_CertifiedGrowth`: per-corner regions of a few rings around
    the polygon, certified at their rim, ``kind="certified"``; ``rings`` overrides the starting
    number of rings); what they do not settle within :data:`MAX_ROUNDS` falls back to the
    Euclidean lens (``kind`` "core" or "lens"; ``certified=False`` starts there).
    ``timings`` (dict) accumulates seconds in "region" (cut, validation, tables) and "geodesics"
    (propagations). Raises :class:`PolygonError` when the corners are on different pieces, cannot
    reach each other, or no bound works within :data:`MAX_ATTEMPTS` attempts.
    """

    def __init__(
        self,
        vertices: np.ndarray,
        faces: np.ndarray,
        corners: np.ndarray,
        workers: int = 1,
        progress: Progress = None,
        timings: dict | None = None,
        certified: bool = True,
        rings: int | None = None,
        read_rings: int = 2,
    ):
        self.V, self.F, self.corners = vertices, faces, corners
        #: rings of vertices around the inside whose distances the construction reads (2: the
        #: inside test of the inside's neighbours; one more per outer ring of coordinates wanted)
        self.read_rings = int(read_rings)
        progress = progress or (lambda f: None)
        timings = timings if timings is not None else {"region": 0.0, "geodesics": 0.0}
        P = vertices[corners]
        eu = np.sqrt(((P[:, None] - P[None]) ** 2).sum(-1))
        around = np.unique(np.flatnonzero(faces.ravel() == corners[0]) // 3)  # corner 0's faces
        self.h = max(edge_scale(vertices, faces[around]), 1e-12 * float(eu.max() or 1.0))
        self._full_valence = None
        args = (vertices, faces, corners, self.h, workers, progress, timings, self._valence)
        self._cert = _CertifiedGrowth(*args, rings=rings, read_rings=self.read_rings) if certified else None
        self._lens = None if certified else _LensGrowth(*args)
        self._args = args

    def _valence(self) -> np.ndarray:
        if self._full_valence is None:
            self._full_valence = np.bincount(self.F.ravel(), minlength=len(self.V))
        return self._full_valence

    def distances(self) -> LocalDistances:
        """The next candidate region with its exact distance fields (see the class docstring)."""
        if self._lens is None:
            local = self._cert.distances()
            if local is not None:
                return local
            self._lens = _LensGrowth(*self._args)
        return self._lens.distances()

    @property
    def propagated(self) -> list[int]:
        """The faces of every corner propagation run so far, in order (retries and the fallback's
        included): as many entries as corners when no corner was propagated twice."""
        return (self._cert.propagated if self._cert else []) + (self._lens.propagated if self._lens else [])

    def grow(self) -> None:
        (self._lens or self._cert).grow()

    def certify(self, local: LocalDistances, inside: np.ndarray) -> bool:
        """Whether the distances are exact wherever the construction read them for the inside
        vertices ``inside`` (k,) (region-local): those and two rings around them."""
        if local.kind == "certified":
            return self._cert.certify(local, inside, self.read_rings)
        R = local.region
        return self._lens.certify(local, one_ring(R.faces, len(R.vertices), inside, rings=self.read_rings))
