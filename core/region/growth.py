"""The growth of a polygon's local region until its distances are certified (:class:`RegionGrowth`).

First per corner: a region of rings around the polygon's Euclidean estimate, grown for a corner
whose rim certificate falls short (:class:`CertifiedGrowth`); when that does not settle, the
Euclidean lens, which provably holds every needed geodesic (:class:`LensGrowth`). The caller
classifies each proposal and either asks to grow or to certify what it read.
"""

from __future__ import annotations

import time

import numpy as np

from ..distances.geodesic import distance_jobs
from ..errors import MeshError
from ..inputs import Progress
from ..mesh.tables import (
    CornerTable,
    Region,
    validate_region,
)
from .certificate import (
    CornerRegion,
    corner_region,
    one_ring,
    rim_edges,
    rim_shortfall,
)
from .lens import LensGrowth
from .local import Growth, GrowthInputs, LocalDistances, edge_scale, refuse_multi_fans
from .rings import RingPool, on_union, ring_regions, whole_piece
from .sections import Surface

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


#: the rim certificate bounds the rest of a path leaving the region by the surface's sections
#: across the chord, not by the chord alone (:mod:`.sections`): on a surface that bends over a
#: large polygon the chord falls short of the geodesics by more than the rings' margin, and a
#: corner whose distances were exact would be propagated again on more rings
SECTIONS = True


#: a union of corner regions above this fraction of the mesh's faces is replaced by the corners'
#: whole connected piece: its distances need no certificate (it has no rim), and one propagation
#: per corner there costs less than more rounds of growing regions that end near it anyway (far-
#: apart corners, and polygons too large to be injective)
WHOLE_FRACTION = 0.4


def start_rings(edges: float, read_rings: int = 2) -> tuple[int, float]:
    """(rings k0 every corner starts from, slack s of the estimate in edges per corner) for a polygon
    ``edges`` median edges across whose construction reads ``read_rings`` rings around its inside."""
    small = edges < SMALL_EDGES
    slack = ESTIMATE_SLACK * (min(1.0, edges / SMALL_EDGES) ** SLACK_POWER)
    # never fewer rings than the construction reads around the inside (outer rings of coordinates
    # read more): a region short of them fails its certificate by construction and retries
    k0 = max(SMALL_RINGS if small else MIN_RINGS, int(read_rings), int(np.ceil(RINGS_PER_EDGE * edges)))
    return k0, slack


class CertifiedGrowth(Growth):
    """Per-corner regions: the polygon's estimate plus k_i rings, certified at the rim.

    The estimate S of the polygon is {x : sum_j |x - v_j| <= max_i sum_j |v_i - v_j| + s n h} (in
    the plane the sum of distances is convex, so it peaks over the polygon at a corner; on the
    corners' connected part of it; s is :data:`ESTIMATE_SLACK`, less for a small polygon, see
    :data:`SMALL_EDGES`). Corner i propagates on S plus k_i rings of faces (:mod:`.rings`); the rim
    certificate (:func:`rim_certified`) then says where those distances are exact, and a corner whose
    certificate fails where the construction reads grows its own rings only, by about as many rings
    as edge lengths it is short (:func:`rim_shortfall`); k starts from :data:`MIN_RINGS`
    (:data:`SMALL_RINGS` for a small polygon).
    """

    def __init__(self, g: GrowthInputs, rings: int | None = None, read_rings: int = 2):
        super().__init__(g)
        corners, h = self.corners, self.h
        P = self.V[corners]
        eu = np.sqrt(((P[:, None] - P[None]) ** 2).sum(-1))
        n = len(corners)
        k0, slack = start_rings(float(eu.max()) / h, read_rings)  # the polygon's diameter in edges
        self.level = float(eu.sum(1).max()) + slack * n * h
        k0 = k0 if rings is None else int(rings)
        self.k = np.full(n, k0, dtype=np.int64)
        self.rings = RingPool(self.V, self.F, corners, h, self.level)
        self.rounds = 0
        self.done: dict[int, CornerRegion] = {}
        self.given_up = False
        #: the corners' whole connected piece is the region (see :data:`WHOLE_FRACTION`); None: it
        #: has a defect, so regions keep growing instead
        self.whole: bool | None = False
        #: faces of every propagation run so far (retries included)
        self.propagated: list[int] = []
        #: the whole mesh, for the rim certificate's section bound (None: the chord alone)
        self.surface: Surface | None = Surface(self.V, self.F) if SECTIONS else None

    # --------------------------------------------------------------- distances
    def distances(self) -> LocalDistances | None:
        """Propagate every corner whose rings changed, on its own region; the union of the
        regions carries the distances (``inf`` where a corner's region ends). None: give up."""
        if self.given_up or self.rounds >= MAX_ROUNDS:
            return None
        self.rounds += 1
        self._progress(0.05)
        t0 = time.perf_counter()
        if self.whole:
            local = self._whole_piece(t0)
            if local is not None or self.given_up:
                return local
        got = self.rings.union(int(self.k.max()))
        if got is None:
            self.given_up = True  # no pool holds the rings, or the corners are apart: the lens
            return None
        union, uloc, hop_u, val_u = got
        if len(union.faces) > WHOLE_FRACTION * len(self.F) and self.whole is not None:
            self.whole = True
            local = self._whole_piece(t0)
            if local is not None or self.given_up:
                return local
        validate_region(union, self.V)
        ct = CornerTable(union.vertices, union.faces)
        refuse_multi_fans(union, ct)
        if not self._propagate(union, uloc, hop_u, val_u, t0):
            self.given_up = True  # pragma: no cover
            return None
        dist = on_union(union, [self.done[i] for i in range(len(self.corners))])
        cd = dist[uloc]
        if not np.isfinite(cd).all():
            self._grow(~np.isfinite(cd).all(0))
            return self.distances()
        return self._local(
            union,
            ct,
            uloc,
            dist,
            np.array([self.done[i].rings for i in range(len(self.corners))]),
            np.array([self.done[i].faces for i in range(len(self.corners))]),
        )

    def _propagate(self, union: Region, uloc, hop_u, val_u, t0: float) -> bool:
        """Propagate the corners whose rings changed, one region per distinct ring count (corners
        that agree share it, and its solver), cut from the ``union`` (its corners ``uloc``, ``hop_u``
        rings from S and ``val_u`` faces in the whole mesh per vertex); False when a corner fell
        out of its region."""
        groups: dict[int, list[int]] = {}
        for i in range(len(self.corners)):
            if not (i in self.done and self.done[i].rings == self.k[i]):
                groups.setdefault(int(self.k[i]), []).append(i)
        regs = ring_regions(union, uloc, hop_u, groups)
        if regs is None:
            return False  # pragma: no cover
        for _, members, reg, _ in regs:
            self.propagated += [len(reg.faces)] * len(members)
        t1 = time.perf_counter()
        self.timings["region"] += t1 - t0
        jobs = [(reg.vertices, reg.faces, src, np.inf) for _, _, reg, src in regs]
        fields = distance_jobs(jobs, workers=self.workers, progress=lambda f: self._progress(0.1 + 0.6 * f))
        t2 = time.perf_counter()
        self.timings["geodesics"] += t2 - t1
        for (k, members, reg, _), d in zip(regs, fields):
            gl = union.to_global[reg.to_global]
            rim = rim_edges(reg, val_u[reg.to_global])
            for j, i in enumerate(members):
                self.done[i] = corner_region(reg, gl, d[:, j], rim, k)
        self.timings["region"] += time.perf_counter() - t2
        return True

    def _local(self, region, ct, loc, dist, rings, corner_faces) -> LocalDistances:
        """The certified distances ``dist`` on ``region`` (its corners ``loc``), each corner's rings
        and region faces."""
        return LocalDistances(
            region=region,
            ct=ct,
            corners=loc,
            dist=dist,
            corner_distances=dist[loc],
            h=self.h,
            kind="certified",
            rings=rings,
            corner_faces=corner_faces,
        )

    def _whole_piece(self, t0: float) -> LocalDistances | None:
        """Every corner propagated on the corners' whole connected piece (no rim: exact)."""
        V, c = self.V, self.corners
        got = whole_piece(V, self.F, c)
        if got is None:
            self.given_up = True  # corners on other pieces: the lens says so
            return None
        region, loc = got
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
        return self._local(region, ct, loc, dist, np.full(len(c), -1), np.full(len(c), len(region.faces)))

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
            need[i] = rim_shortfall(self.done[i], X, local.dist[read, i], self.surface).max(initial=0.0)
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

    First the certified rings (:class:`CertifiedGrowth`: per-corner regions of a few rings around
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
        args = GrowthInputs(vertices, faces, corners, self.h, workers, progress, timings, self._valence)
        self._cert = CertifiedGrowth(args, rings=rings, read_rings=self.read_rings) if certified else None
        self._lens = None if certified else LensGrowth(args)
        self._args = args

    @property
    def propagated(self) -> list[int]:
        """The faces of every corner propagation run so far, in order (retries and the fallback's
        included): as many entries as corners when no corner was propagated twice."""
        cert = self._cert.propagated if self._cert is not None else []
        return cert + (self._lens.propagated if self._lens is not None else [])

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
            self._lens = LensGrowth(self._args)
        return self._lens.distances()

    def grow(self) -> None:
        (self._lens or self._cert).grow()

    def certify(self, local: LocalDistances, inside: np.ndarray) -> bool:
        """Whether the distances are exact wherever the construction read them for the inside
        vertices ``inside`` (k,) (region-local): those and two rings around them."""
        if local.kind == "certified":
            return self._cert.certify(local, inside, self.read_rings)
        R = local.region
        return self._lens.certify(local, one_ring(R.faces, len(R.vertices), inside, rings=self.read_rings))
