"""Certificates that a region's distances are the whole mesh's where they are read: no shortest
path from a corner to a read vertex can leave the region.

Two kinds: the Euclidean lens (:func:`paths_stay_inside`, for any region) and the rim bound of a
corner's own region grown in rings around the polygon's estimate (:func:`rim_shortfall`: the least
length a path through the region's rim can have, against the distances read)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mesh.tables import Region, face_edges
from .local import LocalDistances
from .sections import Surface, section_bound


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


def rim_shortfall(
    c: CornerRegion, X: np.ndarray, d: np.ndarray, surface: Surface | None = None, settle_all: bool = False
) -> np.ndarray:
    """(q,) by how much (length unit) ``d`` at ``X`` exceeds the rim bound of
    :func:`rim_certified`: 0 where certified, ``inf`` where ``d`` is unknown.

    With the whole mesh's ``surface``, a pair (p, exit) that the chord |y* - p| does not settle is
    decided by the section bound (:func:`~core.region.sections.section_bound`): the rest of the
    path, from y* to p on the surface, is at least that long. y* still serves every point y(t) of
    the edge: g(t) >= g(t*) + |t - t*|, and the surface distance from y(t) to p is at least the one
    from y* less |t - t*| (the edge lies on the surface). The worst pairs go first, and once one
    stays short the others keep their chord's shortfall (the corner fails either way; it is an
    upper bound), unless ``settle_all``."""
    short = np.where(np.isfinite(d), 0.0, np.inf)
    idx = np.flatnonzero(np.isfinite(d))
    if len(c.rim_bound) == 0 or len(idx) == 0:
        return short
    Y, lb = c.rim_y, c.rim_bound
    o = X[idx].mean(0)  # centred: the Gram expansion stays accurate
    Xc, Yc = X[idx] - o, Y - o
    y2 = (Yc**2).sum(1)
    step = max(1, (1 << 21) // len(Y))
    sections = surface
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
        dp = d[idx[sl]][pi]
        over = dp - (lb[ei] + np.sqrt(((X[idx[sl]][pi] - Y[ei]) ** 2).sum(1)))
        bad = over > 0
        if sections is not None and bad.any():
            if not _settle(sections, over, Y[ei], X[idx[sl]][pi], dp - lb[ei], settle_all):
                sections = None
            bad = over > 0
        np.maximum.at(short, idx[sl][pi[bad]], over[bad])
    return short


#: most pairs of (read point, exit) the section bound settles at a time (the first batches are
#: smaller: the worst pair alone first, which decides a failing corner at the cost of one pair)
SECTION_BATCH = 64


def _settle(surface: Surface, over: np.ndarray, Y, X, target, settle_all: bool) -> bool:
    """Lower ``over`` (k,) (in place) by the section bound for the pairs the chord leaves short,
    worst first, in batches; False once a batch leaves one short (the rest keep their chord's
    value), unless ``settle_all``."""
    bad = np.flatnonzero(over > 0)
    bad = bad[np.argsort(-over[bad], kind="stable")]
    s, size = 0, 1
    while s < len(bad):
        b = bad[s : s + size]
        over[b] = target[b] - section_bound(surface, Y[b], X[b], target[b])
        if not settle_all and (over[b] > 0).any():
            return False
        s, size = s + size, min(4 * size, SECTION_BATCH)
    return True
