"""The rings of faces around a polygon's Euclidean estimate S, and the corner regions cut from them.

S = {x : sum_j |x - v_j| <= level} on the corners' connected part of it; ring r holds the vertices r
edges from S (0 on S). A corner given k rings propagates on the faces within k rings of S
(:func:`ring_regions`); the union of every corner's region is cut first from a pool of faces around
S that holds every ring the corners need (:class:`RingPool`), so that trimming and rims are
decided where every face of a vertex the rings reach is known. The certificate loop that decides
the k per corner is :class:`~core.region.growth.CertifiedGrowth`.
"""

from __future__ import annotations

import numpy as np

from ..mesh.tables import Region, connected_components, extract_region, face_edges, trim_region
from .certificate import CornerRegion


def subregion(region: Region, face_mask: np.ndarray) -> Region:
    """The masked faces (T_r,) bool of a region, as a region of the same input (indices composed)."""
    sub = extract_region(region.vertices, region.faces, face_mask)
    return Region(
        sub.vertices, sub.faces, region.to_global[sub.to_global], region.face_global[sub.face_global]
    )


class RingPool:
    """The faces near S with enough margin for the rings the corners need.

    vertices (M, 3), faces (T, 3) the whole mesh; corners (n,) its vertex indices; ``h`` the median
    edge near them and ``level`` the sum of distances that bounds S (both in the mesh's length unit).
    ``pad`` is the margin, in units of (rings + 2) longest edges, doubled until the rings fit.
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, corners: np.ndarray, h: float, level: float):
        self.V, self.F, self.corners, self.h, self.level = vertices, faces, corners, h, level
        self.pad = 1.0

    def pool(self, kmax: int):
        """(pool Region, ring number of every pool vertex from S (0 on S), faces per pool vertex in
        the whole mesh (exact where the rings reach)) for rings up to ``kmax``; None when no pool
        holds the rings (fall back)."""
        V, F, c = self.V, self.F, self.corners
        P = V[c]
        n = len(c)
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
            hop = self._hops(pool, vid[keep & (tot <= self.level)], kmax)
            if not (~inner & (hop <= kmax + 1)).any():
                return pool, hop, val
            if near.all():
                return None  # pragma: no cover
            self.pad *= 2.0
        return None  # pragma: no cover

    def _hops(self, pool: Region, on_s: np.ndarray, kmax: int) -> np.ndarray:
        """(m,) rings from S of every pool vertex up to kmax + 1 (int64 max beyond); ``on_s`` the
        input vertices within the level (S before its restriction to the corners' part)."""
        g = pool.to_global
        loc = np.searchsorted(g, self.corners)
        s = np.zeros(len(g), dtype=bool)
        s[np.searchsorted(g, on_s)] = True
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
        return hop

    def union(self, kmax: int):
        """The union of the corners' regions for rings up to ``kmax``, trimmed, on the corners'
        connected part: (union Region (input indices), its corners (n,), rings from S (m,), faces
        per vertex in the whole mesh (m,)); None when no pool holds the rings or the corners are
        apart (other pieces, or a polygon no few rings join): the lens settles those."""
        got = self.pool(kmax)
        if got is None:
            return None
        pool, hop, val = got
        PV, PF = pool.vertices, pool.faces
        # in pool-local indices first (the pool holds every face around the vertices the rings
        # reach, so trimming and rims are decided there)
        u = extract_region(PV, PF, hop[PF].min(1) <= kmax)
        ploc = np.searchsorted(pool.to_global, self.corners)
        uloc = np.searchsorted(u.to_global, ploc)
        lab = connected_components(len(u.vertices), face_edges(u.faces))
        if (lab[uloc] != lab[uloc[0]]).any():
            return None
        keep = lab[u.faces[:, 0]] == lab[uloc[0]]
        if not keep.all():
            u = subregion(u, keep)
            uloc = np.searchsorted(u.to_global, ploc)
        u = trim_region(u, PV, PF, uloc)
        uloc = np.searchsorted(u.to_global, ploc)
        union = Region(u.vertices, u.faces, pool.to_global[u.to_global], pool.face_global[u.face_global])
        return union, uloc, hop[u.to_global], val[u.to_global]


def whole_piece(vertices: np.ndarray, faces: np.ndarray, corners: np.ndarray):
    """(Region, its corners (n,)): the connected piece of the mesh (M, 3), (T, 3) that holds
    corner 0, trimmed; None when some corners are on other pieces."""
    lab = connected_components(len(vertices), face_edges(faces))
    region = extract_region(vertices, faces, lab[faces[:, 0]] == lab[corners[0]])
    loc = np.searchsorted(region.to_global, corners)
    if (loc >= len(region.to_global)).any() or (
        region.to_global[np.minimum(loc, len(region.to_global) - 1)] != corners
    ).any():
        return None
    region = trim_region(region, vertices, faces, loc)
    return region, np.searchsorted(region.to_global, corners)


def ring_regions(union: Region, uloc: np.ndarray, hop_u: np.ndarray, groups: dict[int, list[int]]):
    """One region per ring count k of ``groups`` (k -> the corners given k rings), cut from the
    ``union`` (its corners ``uloc`` (n,), ``hop_u`` (m,) rings from S per vertex) and trimmed:
    [(k, corners, region, their sources in it)], or None when a corner fell out of its region."""
    out = []
    for k, members in groups.items():
        reg = extract_region(union.vertices, union.faces, hop_u[union.faces].min(1) <= k)
        reg = trim_region(reg, union.vertices, union.faces, np.searchsorted(reg.to_global, uloc[members]))
        src = np.searchsorted(reg.to_global, uloc[members])
        if (src >= len(reg.to_global)).any() or (
            reg.to_global[np.minimum(src, len(reg.to_global) - 1)] != uloc[members]
        ).any():
            return None  # pragma: no cover
        out.append((k, members, reg, src))
    return out


def on_union(union: Region, done: list[CornerRegion]) -> np.ndarray:
    """(m, n) the distances of every corner's last region ``done`` (n,) on the ``union`` (inf beyond
    them; input indices are sorted in both)."""
    m = len(union.vertices)
    dist = np.full((m, len(done)), np.inf)
    for i, ci in enumerate(done):
        p = np.clip(np.searchsorted(union.to_global, ci.to_global), 0, m - 1)
        ok = union.to_global[p] == ci.to_global
        dist[p[ok], i] = ci.dist[ok]
    return dist
