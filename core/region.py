"""The local region: the part of the mesh on which a polygon's exact distances are computed.

Exact distances from the corners are only needed at the points the construction reads (the
vertices inside the polygon and their neighbours), so the propagations run on a small submesh
around the polygon. This module owns that submesh end to end:

* the **bound** per corner (how far its propagation must reach) and the **candidate region**
  cut from Euclidean bounds (:func:`~core.mesh.faces_near`);
* its **validation** (what pygeodesic cannot take, on the region only) and the restriction to
  the corners' connected piece;
* the exact **distances** on it (:func:`~core.geodesic.distance_fields`);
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

from .errors import MeshError, PolygonError
from .geodesic import distance_fields
from .mesh import (CornerTable, Region, connected_components, extract_region, face_edges, faces_near, index_mask,
                   trim_region, validate_region)

Progress = Callable[[float], None] | None

MAX_ATTEMPTS = 12


def edge_scale(V: np.ndarray, F: np.ndarray) -> float:
    """Median edge length of the triangles ``F`` (mesh length unit); 0 for none."""
    e = V[F[:, 1]] - V[F[:, 0]]
    ln = np.sqrt((e ** 2).sum(1))
    ln = ln[np.isfinite(ln)]
    return float(np.median(ln)) if len(ln) else 0.0


def refuse_multi_fans(region: Region, ct: CornerTable) -> None:
    """Raise :class:`MeshError` for region vertices whose faces form 2+ fans (pygeodesic silently
    stops propagating there)."""
    fans = ct.multi_fan_vertices()
    if len(fans):
        raise MeshError(f"non-manifold vertices near the polygon (faces meeting only at a vertex): "
                        f"{region.to_global[fans][:5].tolist()}; Select > Select All by Trait > Non Manifold "
                        "and rip or separate them")


def region_around(V: np.ndarray, F: np.ndarray, point: int, radius: float) -> tuple[Region, int, CornerTable]:
    """The validated region a geodesic of length ``radius`` from vertex ``point`` can reach, on
    the point's connected piece, the point's local index and the region's corner table."""
    region = extract_region(V, F, faces_near(V, F, V[[point]], np.array([radius])))
    lab = connected_components(len(region.vertices), face_edges(region.faces))
    src = int(region.local([point])[0])
    region = extract_region(V, F, index_mask(len(F), region.face_global[lab[region.faces[:, 0]] == lab[src]]))
    region = trim_region(region, V, F, region.local([point]))
    validate_region(region, V)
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
    ("core": the corners' ball intersection, kept only if certified; "lens": the region that
    provably holds every needed geodesic).
    """

    region: Region
    ct: CornerTable
    corners: np.ndarray
    dist: np.ndarray
    corner_distances: np.ndarray
    h: float
    kind: str


class RegionGrowth:
    """Grows a polygon's local region until its distances are exact where they are read.

    vertices (M, 3), faces (T, 3) the whole (triangulated) input; corners (n,) input vertex
    indices. Use::

        growth = RegionGrowth(V, F, corners)
        while True:
            local = growth.distances()            # candidate region -> exact distances on it
            read = classify(local)                # the caller's construction; None: reach further
            if read is None: growth.grow()
            elif growth.certify(local, read): break

    ``timings`` (dict) accumulates seconds in "region" (cut, validation, tables) and "geodesics"
    (propagations). Raises :class:`PolygonError` when the corners are on different pieces, cannot
    reach each other, or no bound works within :data:`MAX_ATTEMPTS` attempts.
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, corners: np.ndarray, workers: int = 1,
                 progress: Progress = None, timings: dict | None = None):
        self.V, self.F, self.corners = vertices, faces, corners
        self.workers = workers
        self._progress = progress or (lambda f: None)
        self.timings = timings if timings is not None else {"region": 0.0, "geodesics": 0.0}
        V, F, c = vertices, faces, corners
        P = V[c]
        self._P = P
        eu = np.sqrt(((P[:, None] - P[None]) ** 2).sum(-1))         # (n, n) Euclidean
        near = faces_near(V, F, P[:1], np.array([0.0]))
        self.h = h = max(edge_scale(V, F[near]), 1e-12 * float(eu.max() or 1.0))
        ext = eu.max(1)
        # the bound per corner: first a guess from the Euclidean extent (geodesics are a little
        # longer), then what the restricted distances demand (they can only overestimate, so a
        # guess they fit is a valid bound); the region is the lens of those bounds
        self.prop = 1.05 * ext + 2 * h          # a guess: the farthest corner, a little longer
        self.reg = self.prop + 2 * h
        self.prev_faces = -1
        # first the intersection H of the corners' balls alone (where the polygon lies); if a needed
        # geodesic could leave it, the lens that provably holds them all
        self.tight = True
        self.attempt = 0
        self._full_valence = None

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
                    raise PolygonError(f"corners {c[~same].tolist()} are on a different connected part of the "
                                       f"mesh than corner {int(c[0])}; pick all corners on one piece")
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
            t1 = time.perf_counter()
            self.timings["region"] += t1 - t0
            dist = distance_fields(region.vertices, region.faces, loc, self.prop, workers=self.workers,
                                   progress=lambda f: self._progress(0.1 + 0.6 * f))
            self.timings["geodesics"] += time.perf_counter() - t1
            cd = dist[loc]                                          # (n, n): d(v_j, v_i) at [j, i]
            if not np.isfinite(cd).all():
                # some corner not reached: grow (a long detour, or another component)
                miss = ~np.isfinite(cd).all(0)
                if len(region.faces) == self.prev_faces and self.attempt > 1 and mask.all():
                    raise PolygonError(f"corners {c[miss].tolist()} cannot reach all other corners; "
                                       "pick corners on one connected piece of surface")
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
            return LocalDistances(region=region, ct=ct, corners=loc, dist=dist, corner_distances=cd, h=h,
                                  kind="core" if self.tight else "lens")
        raise PolygonError("could not bound the polygon's region; the polygon may be too large "
                           "to be injective, pick closer corners")

    # ------------------------------------------------------------------ growth
    def grow(self) -> None:
        """The caller's construction reached where the distances stop: reach further."""
        self.prop = self.prop * 1.3
        self.reg = self.prop + 2 * self.h

    # ------------------------------------------------------------------ certificate
    def certify(self, local: LocalDistances, read: np.ndarray) -> bool:
        """Whether the distances at the local vertices ``read`` (k,) are exact; if not, the next
        :meth:`distances` uses a region that provably holds them."""
        if not self.tight or paths_stay_inside(local, read, self._valence()):
            return True
        self.tight = False
        return False

    def _valence(self) -> np.ndarray:
        if self._full_valence is None:
            self._full_valence = np.bincount(self.F.ravel(), minlength=len(self.V))
        return self._full_valence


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
    rim = np.flatnonzero(local.ct.valence < full_valence[R.to_global])   # cut, not the mesh's own boundary
    if len(rim) == 0:
        return True
    o = R.vertices[read].mean(0)                 # centred: the Gram expansion below stays accurate
    X = R.vertices[read] - o
    W = R.vertices[rim] - o
    slack = 2 * local.h
    step = max(1, (1 << 22) // max(len(read), 1))
    x2 = (X ** 2).sum(1)
    for k in range(0, len(rim), step):
        Wk = W[k:k + step]
        wp = np.sqrt(np.maximum((Wk ** 2).sum(1)[:, None] + x2[None] - 2 * (Wk @ X.T), 0.0))   # (w, p)
        for i, c in enumerate(local.corners):
            wv = np.sqrt(((Wk - (R.vertices[c] - o)) ** 2).sum(1))
            if ((wp - local.dist[read, i][None]).min(1) <= slack - wv).any():
                return False
    return True
