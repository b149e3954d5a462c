"""The Euclidean lens: a polygon's region cut from Euclidean bounds that provably hold every
shortest path the construction needs (:class:`LensGrowth`), the fallback of the certified rings."""

from __future__ import annotations

import time

import numpy as np

from ..distances.geodesic import distance_fields
from ..errors import PolygonError
from ..mesh.tables import (
    CornerTable,
    connected_components,
    extract_region,
    face_edges,
    faces_near,
    index_mask,
    trim_region,
    validate_region,
)
from .certificate import paths_stay_inside
from .local import Growth, GrowthInputs, LocalDistances, refuse_multi_fans

MAX_ATTEMPTS = 12


class LensGrowth(Growth):
    """The fallback growth (for what the certified rings do not settle: corners on different
    pieces, polygons too large to be injective): Euclidean ball bounds per corner, the checked
    ball intersection first, then the lens that provably holds every needed geodesic."""

    def __init__(self, g: GrowthInputs):
        super().__init__(g)
        h = self.h
        self._P = P = self.V[self.corners]
        eu = np.sqrt(((P[:, None] - P[None]) ** 2).sum(-1))  # (n, n) Euclidean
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
        #: faces of every propagation run so far (retries included)
        self.propagated: list[int] = []

    # ------------------------------------------------------------------ candidate region + distances
    def distances(self) -> LocalDistances:
        """Cut, validate and propagate on the next candidate region until every corner reaches
        every other one within its bound."""
        c, h = self.corners, self.h
        while self.attempt < MAX_ATTEMPTS:
            self.attempt += 1
            self._progress(0.05)
            t0 = time.perf_counter()
            got = self._cut()
            if got is None:
                continue
            region, loc, mask = got
            ct, dist = self._propagate(region, loc, t0)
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

    def _propagate(self, region, loc: np.ndarray, t0: float):
        """(corner table, (m, n) distances bounded by each corner's bound) of the candidate
        ``region`` (its corners ``loc``), validated first; ``t0`` when its cut started."""
        validate_region(region, self.V)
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
        return ct, dist

    def _cut(self):
        """The next candidate region, restricted to corner 0's connected piece and trimmed:
        (region, its corners, the face mask it was cut with), or None when some corners are on
        another piece of it (then the bounds are doubled and the caller tries again)."""
        V, F, c, h = self.V, self.F, self.corners, self.h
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
            return None
        keep = lab[region.faces[:, 0]] == lab[loc[0]]
        if not keep.all():
            region = extract_region(V, F, index_mask(len(F), region.face_global[keep]))
            loc = region.local(c)
        region = trim_region(region, V, F, loc)
        loc = region.local(c)
        return region, loc, mask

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
