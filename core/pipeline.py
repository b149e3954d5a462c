"""Surface barycentric coordinates (Rustamov 2010): the public entry points.

:class:`SurfacePolygon` keeps the validated local region, its exact distance fields and geodesic
solver, so that coordinates of every kind, reconstructions and sides are computed from one
preprocessing (the paper's first scenario: fixed polygon, many points).
:func:`coordinates_at_point` is the second scenario: one propagation from a point, then O(n) per
polygon.
"""

from __future__ import annotations

import time
from typing import Sequence

import numpy as np

from .corners.surface_point import SurfacePoint, insert_points, is_surface_point_list
from .errors import MeshError, PolygonError, SurfaceCoordsError, UndefinedCoordinatesError, format_vertices
from .exp_map.frames import TANGENT_MODES
from .exp_map.gradients import RegionGradients
from .inputs import (
    Progress,
    as_choice,
    as_corner_list,
    as_count,
    as_index,
    as_vertices,
)
from .inside.ball import MeshPieces
from .inside.classify import InsideSet, classify_inside
from .inside.injectivity import refuse_degenerate, refuse_non_injective
from .inside.sides import OpenSides, trace_sides
from .mesh.triangulation import triangulate
from .outputs.coordinates import RingCoordinates, SurfaceCoordinates, ring_weights
from .reconstruct.center_of_mass import CenterOfMassSolver, SurfacePoints, as_masses
from .region.growth import RegionGrowth
from .region.local import LocalDistances
from .weights.planar import PLANAR_KINDS, planar_coordinates

#: growths of the region tried when its rim cuts the traced sides before they count as open
MAX_OPEN_GROWTHS = 4

#: the most corners a polygon may have (one exact propagation each, and the planar coordinates are
#: O(n) per point): refused above, before any work
MAX_CORNERS = 64


def _as_surface_points(corners, n_vertices: int) -> list:
    """A corner list holding surface points, its vertex entries checked as a vertex-only list's
    (no silent truncation of 2.6 to 2)."""
    points = list(corners)
    if len(points) < 3:
        raise PolygonError(f"a polygon needs at least 3 corners, got {len(points)}")
    for k, q in enumerate(points):
        if not isinstance(q, SurfacePoint):
            points[k] = as_index(q, n_vertices, f"corner {k}")
    return points


def _refuse_corners(
    V: np.ndarray, F: np.ndarray, c: np.ndarray, points: np.ndarray, pieces: MeshPieces | None
) -> None:
    """Refuse corners at vertices ``c`` (n,) of the input mesh (V, F) (a corner on a face: a
    vertex of that face) that are loose, not finite or too many, and a polygon with corners at
    ``points`` (n, 3) too large to be injective, before any propagation; ``pieces`` what is known
    of the mesh (:class:`~core.inside.ball.MeshPieces`)."""
    pieces = pieces.of(V, F) if pieces is not None else MeshPieces.once(V, F)
    used = pieces.used
    if not used[c].all():
        raise PolygonError(
            f"corner vertices {c[~used[c]].tolist()} belong to no face; pick vertices of the surface"
        )
    if not np.isfinite(points).all():
        raise MeshError(
            f"corner vertices {c[~np.isfinite(points).all(1)].tolist()} have NaN/infinite coordinates"
        )
    if len(c) > MAX_CORNERS:
        raise PolygonError(
            f"{len(c)} corners: at most {MAX_CORNERS} are supported (each corner costs one exact "
            "geodesic propagation); pick fewer corners, e.g. every k-th vertex of the loop"
        )
    pieces.refuse_too_large(c, points=points)


class PreparedPolygon:
    """The preprocessing of a :class:`SurfacePolygon` (the paper's first scenario: a fixed polygon,
    many queries): the corners checked (surface points inserted into a copy of the mesh), the
    certified local region, its exact distance fields, the inside with its gradient polygons, and
    what it took (``timings``, ``propagated``, ``region_kind``). The arguments are
    :class:`SurfacePolygon`'s."""

    def __init__(
        self,
        vertices,
        faces,
        corners: Sequence[int],
        tangent: str = "project",
        progress: Progress = None,
        exact: bool = False,
        workers: int | None = None,
        *,
        _triangles=None,
        _certified: bool = True,
        ring_depth: int = 1,
        pieces: MeshPieces | None = None,
    ):
        as_choice(tangent, TANGENT_MODES, "tangent mode")
        V = as_vertices(vertices)
        F, origin = _triangles if _triangles is not None else triangulate(faces, V)
        if len(F) and (F.min() < 0 or F.max() >= len(V)):
            raise MeshError(f"faces refer to vertex indices outside 0..{len(V) - 1}")
        workers = None if workers is None else as_count(workers, "workers", 1, SurfaceCoordsError)
        self.n_input_vertices = len(V)
        self.input_vertices, self.triangles, self.triangle_origin = V, F, origin
        #: the mesh the pipeline runs on: the input, or a copy with surface-point corners inserted
        #: (``self.inserted``; results are mapped back to input vertices and triangles)
        self._V, self._F, self.inserted = V, F, None
        if is_surface_point_list(corners):
            self.corner_points = _as_surface_points(corners, len(V))
            self.inserted = ins = insert_points(V, F, self.corner_points)
            self._V, self._F = ins.vertices, ins.faces
            c = ins.index
            #: (n,) the input vertex of every corner, -1 for a corner on a face or an edge
            self.corners = np.where(c < len(V), c, -1)
        else:
            c = as_corner_list(corners, len(V))
            self.corner_points = None
            self.corners = c
        self._work_corners = c
        self.tangent = tangent
        self.exact = bool(exact)
        self.workers = None if workers is None else int(workers)
        # the refusals read the input mesh (so that ``pieces`` serves every polygon on it): a corner
        # inserted on a face is on that face's piece
        on_input = c.copy()
        for k, q in enumerate(self.corner_points or ()):
            if c[k] >= len(V):
                on_input[k] = F[q.face, 0]
        _refuse_corners(V, F, on_input, self._V[c], pieces)
        self._progress = progress or (lambda f: None)
        self._certified = _certified
        #: outer rings of vertices whose coordinates :meth:`outer_ring` may give (their distances,
        #: and their one-rings', are certified with the inside's)
        self.ring_depth = as_count(ring_depth, "ring_depth", 1, SurfaceCoordsError)
        #: seconds spent per stage: "region" (cut, validation, tables), "geodesics" (exact
        #: propagations), "exp_map" (first segments, gradient polygons, inside test)
        self.timings = {"region": 0.0, "geodesics": 0.0, "exp_map": 0.0}
        self._build()

    # ------------------------------------------------------------------ preprocessing
    def _build(self) -> None:
        """The paper's pipeline (:func:`certified_inside`), then exact first segments in exact mode."""
        local, inside, growth = certified_inside(
            self._V,
            self._F,
            self._work_corners,
            self.tangent,
            self.timings,
            workers=self.workers,
            progress=self._progress,
            certified=self._certified,
            read_rings=1 + self.ring_depth,
        )
        #: the faces of every corner propagation the region growth ran (retries included): one
        #: entry per corner when none was retried
        self.propagated = growth.propagated
        self._adopt(local, inside)
        if self.exact:
            t3 = time.perf_counter()
            self._shoot_exact()
            self.timings["exact"] = time.perf_counter() - t3
        self._progress(1.0)

    def _adopt(self, local: LocalDistances, inside: InsideSet) -> None:
        self.local = local
        self.region, self.ct, self.dist = local.region, local.ct, local.dist
        #: which region the distances came from: "core" (the corners' ball intersection, checked)
        #: or "lens" (provably holding every needed geodesic)
        self.region_kind = local.kind
        self.local_corners, self.h, self.corner_distances = local.corners, local.h, local.corner_distances
        self.inside_local = inside.vertices
        #: (r_all,) which inside vertices are input vertices (not inserted corners)
        self._is_input = local.region.to_global[inside.vertices] < self.n_input_vertices
        self.gradient, self.gradient3 = inside.gradient, inside.gradient3
        #: (r, n) the first segment of each geodesic: corner (of ``ct``) it leaves through, angle in it
        self.segment_corner, self.segment_phi = inside.segment_corner, inside.segment_phi
        self.frames = inside.frames
        #: gradient polygons at any vertex of the region, with this polygon's settings
        self.gradients = RegionGradients(local, inside.frames, self.exact, self._F, len(self._V))
        self.orientation = inside.orientation
        #: the sides the inside test traced (None when it did not trace them)
        self._traced = inside.sides

    def _shoot_exact(self) -> None:
        """Replace the local first-segment estimates of the inside vertices by shot geodesics
        that end on the corners (:func:`~core.exp_map.shooter.refine_by_shooting`)."""
        pts = self.inside_local
        g, sc, sp, conv = self.gradients.shoot(pts, self.segment_corner, self.segment_phi)
        self.segment_corner, self.segment_phi = sc, sp
        self.gradient = g
        self.gradient3 = self.frames.lift(pts[:, None], self.gradient)
        #: fraction of (point, corner) pairs whose shot geodesic reached the corner
        self.exact_converged = float(conv.mean()) if len(conv) else 1.0


class SurfacePolygon(PreparedPolygon):
    """A geodesic polygon on a triangle mesh, with everything its coordinates need.

    vertices (M, 3) float; faces (T, 3) int or a list of polygons (split into triangles by
    :func:`core.mesh.triangulation.triangulate`);
    corners: n >= 3 distinct vertex indices, in polygon order; tangent: ``"project"`` (vertex
    normals, Max's weights) or ``"flatten"`` (Welch–Witkin one-ring flattening); ``exact`` shoots
    every first segment onto its corner; ``workers``: the corners' propagations run in that many
    worker processes (spawned, on every platform; same results), ``None`` (default, "Automatic"):
    all cores when the work is worth a pool start, or whenever the process's pool already runs;
    1: in this process (:func:`~core.distances.geodesic.distance_jobs`); ``pieces``: a
    :class:`~core.inside.ball.MeshPieces` kept across polygons on one mesh (what the geodesic-ball
    refusal reads of the whole mesh is then computed once; it checks that the mesh is the same).

    Only a local region is used: the triangles a geodesic from a corner can reach within the
    polygon's needs (its geodesic extent from each corner, with a margin). That region is checked
    for every defect pygeodesic cannot take (:class:`MeshError`); defects elsewhere do not matter.

    Raises :class:`PolygonError` for corners that are too few, repeated, out of range, loose, on
    different components, or for a polygon too large to be injective.
    """

    # ------------------------------------------------------------------ queries
    @property
    def inside(self) -> np.ndarray:
        """(r,) input indices of the vertices inside or on the polygon."""
        return self.region.to_global[self.inside_local[self._is_input]]

    def coordinates(self, planar: str = "mean_value", outer_ring: bool | int = False) -> SurfaceCoordinates:
        """Coordinates of every inside vertex with planar coordinates ``planar`` (one of
        :data:`~core.weights.planar.PLANAR_KINDS`); with ``outer_ring``, also those of the ring of vertices
        just outside (:meth:`outer_ring`, in ``.ring``; an int: that many rings, at most
        :attr:`ring_depth`)."""
        as_choice(planar, PLANAR_KINDS, "planar coordinates")
        keep = self._is_input
        try:
            w = planar_coordinates(self.gradient[keep], planar)
        except UndefinedCoordinatesError as e:
            bad = self.inside[np.asarray(e.rows, dtype=np.int64)]
            raise UndefinedCoordinatesError(
                f"{planar} coordinates are undefined at {len(bad)} of the {len(self.inside)} vertices "
                "inside the "
                f"polygon (vertices {format_vertices(bad)}): there the gradient polygon is not convex and "
                "its weights sum to "
                "zero; use mean_value (defined for any polygon) or corners that make a convex polygon",
                e.rows,
            ) from None
        return SurfaceCoordinates(
            vertices=self.inside,
            weights=w,
            gradient=self.gradient[keep],
            distances=self.dist[self.inside_local[keep]],
            corners=self.corners,
            planar=planar,
            tangent=self.tangent,
            polygon=self,
            exact=self.exact,
            ring=self.outer_ring(planar, int(outer_ring)) if outer_ring else None,
        )

    #: relative residual |sum_i b_i g_i| / max_i |g_i| above which a ring row is not coordinates
    RING_TOLERANCE = 1e-9

    def outer_ring(self, planar: str = "mean_value", depth: int = 1) -> RingCoordinates:
        """Coordinates on the vertices just outside the polygon (:class:`RingCoordinates`): every
        outside vertex within ``depth`` edges of an inside vertex (1: its outside neighbours; 2 also
        reaches the faces near a corner on a face that hold no inside vertex). Their distances are
        certified with the inside's (the polygon was built with ``ring_depth >= depth``: the
        inside and depth + 1 rings are), so their gradient polygons are as exact as inside."""
        as_choice(planar, PLANAR_KINDS, "planar coordinates")
        depth = as_count(depth, "outer ring depth", 1, SurfaceCoordsError)
        if depth > self.ring_depth:
            raise SurfaceCoordsError(
                f"{depth} outer rings were asked for, but the polygon was built for "
                f"{self.ring_depth}: pass ring_depth={depth} to SurfacePolygon"
            )
        R = self.region
        pts, unusable = self.gradients.outer_ring(self.inside_local, depth, self.n_input_vertices)
        g, _ = self.gradients.at(pts)
        w, good = ring_weights(g, planar, self.RING_TOLERANCE)
        keep = pts[good]
        undefined = np.r_[unusable, pts[~good]]
        return RingCoordinates(
            vertices=R.to_global[keep],
            weights=w[good],
            gradient=g[good],
            distances=self.dist[keep],
            undefined=np.sort(R.to_global[undefined]),
        )

    #: rings of vertices around the inside where :meth:`center_of_mass` also looks for the centre
    MARGIN_RINGS = 3

    def center_of_mass(self, weights: np.ndarray) -> SurfacePoints:
        """The Riemannian centre of mass of the corners with masses ``weights`` ((n,) or (r, n)),
        as points on the input mesh (triangle indices into the triangulated input, barycentric,
        xyz; ``vertex`` is the input vertex with the smallest U), computed with this polygon's
        settings.

        The centre is searched over the polygon and :attr:`MARGIN_RINGS` rings of vertices around
        it; ``inside`` is False where it lies outside the polygon; ``minimum`` says that the point
        was verified a local minimiser of U (see :mod:`core.center_of_mass`)."""
        w = as_masses(weights, len(self.corners))
        single = np.ndim(weights) == 1
        sp = self.center_of_mass_solver().solve(w)
        face, bary, vert = self.region.face_global[sp.face], sp.barycentric, self.region.to_global[sp.vertex]
        if self.inserted is not None:  # back from the copy with inserted corners to the input
            face, bary = self.inserted.to_input_point(face, sp.xyz, self.triangles, self.input_vertices)
            vert = np.where(vert < self.n_input_vertices, vert, self.triangles[face, np.argmax(bary, axis=1)])
        out = SurfacePoints(
            face=face,
            barycentric=bary,
            xyz=sp.xyz,
            vertex=vert,
            residual=sp.residual,
            bracketed=sp.bracketed,
            inside=sp.inside,
            potential=sp.potential,
            minimum=sp.minimum,
        )
        return out.take(0) if single else out

    def center_of_mass_solver(self) -> CenterOfMassSolver:
        """The centre-of-mass solver of this polygon (built on first use, then kept), in the
        region's own indices: the inside and :attr:`MARGIN_RINGS` rings around it."""
        if getattr(self, "_com", None) is None:
            margin = self.gradients.margin(self.inside_local, self.MARGIN_RINGS)
            gm, gm3 = self.gradients.at(margin)
            allowed = np.r_[self.inside_local, margin]
            inside = np.r_[np.ones(len(self.inside_local), bool), np.zeros(len(margin), bool)]
            self._com = CenterOfMassSolver(
                self.region.vertices,
                self.region.faces,
                allowed,
                self.dist[allowed],
                np.concatenate([self.gradient, gm]),
                np.concatenate([self.gradient3, gm3]),
                inside,
            )
        return self._com

    @property
    def sides(self) -> list[np.ndarray]:
        """n exact geodesic polylines (k_i, 3), from corner i to corner i+1 (xyz of the input): the
        sides the inside test traced (:func:`~core.inside.sides.trace_sides`, pygeodesic on the strip of
        faces each can cross)."""
        if getattr(self, "_sides", None) is None:
            traced = self._traced
            if traced is None:
                n = len(self.local_corners)
                L = self.corner_distances[(np.arange(n) + 1) % n, np.arange(n)]
                traced = trace_sides(self.region, self.dist, self.local_corners, L, self.workers)
            self._sides = [t.points for t in traced]
        return self._sides


def certified_inside(
    V: np.ndarray,
    F: np.ndarray,
    corners: np.ndarray,
    tangent: str,
    timings: dict,
    **growth_options,
) -> tuple[LocalDistances, InsideSet, RegionGrowth]:
    """The paper's pipeline on the mesh (V, F) for corner vertices ``corners`` (n,): region -> exact
    distances -> exp^-1 -> inside, the region grown until its distances are certified for the
    inside, then the refusals of polygons that bound no disc (the planar coordinates come per
    query). ``growth_options`` go to :class:`~core.region.growth.RegionGrowth`; ``timings``
    ("region", "geodesics", "exp_map": seconds) is added to. Returns (the distances, the inside,
    the growth)."""
    growth = RegionGrowth(V, F, corners, timings=timings, **growth_options)
    workers = growth_options.get("workers", 1)
    opened = 0

    def classify(local: LocalDistances, trace: bool, log_maps: dict) -> InsideSet | None:
        nonlocal opened
        t0 = time.perf_counter()
        try:
            # exp^-1 -> inside
            return classify_inside(local, tangent, trace=trace, log_maps=log_maps, workers=workers)
        except OpenSides:
            # the region's rim cuts the polygon; past a few growths, the sides themselves are open
            opened += 1
            if opened > MAX_OPEN_GROWTHS:
                raise
            return None
        finally:
            timings["exp_map"] += time.perf_counter() - t0

    # the sides are traced (n more propagations, on thin strips) once the region holds the
    # winding's inside, and on every region after that
    trace = False
    while True:
        local = growth.distances()  # region -> exact distances on it
        log_maps: dict = {}  # the gradient polygons on this region, for both passes
        inside = classify(local, trace, log_maps)
        if inside is not None and not trace:
            trace = True
            inside = classify(local, trace, log_maps)
        if inside is None:  # the interior reaches where distances stop
            growth.grow()
        elif growth.certify(local, inside.vertices):
            break
    refuse_degenerate(local, inside)
    refuse_non_injective(local, inside)
    return local, inside, growth


def surface_coordinates(
    vertices,
    faces,
    corners: Sequence[int],
    planar: str = "mean_value",
    tangent: str = "project",
    progress: Progress = None,
    exact: bool = False,
    workers: int | None = None,
    outer_ring: bool | int = False,
) -> SurfaceCoordinates:
    """Surface barycentric coordinates of every mesh vertex inside or on the polygon.

    vertices (M, 3) float; faces (T, 3) int or a list of polygons; corners: n >= 3 vertex indices
    in polygon order. Returns :class:`SurfaceCoordinates` (``vertices`` (r,), ``weights`` (r, n)).
    ``exact=True`` makes every first segment exact by shooting geodesics onto the corners (slower:
    O(path length) per pair instead of O(1); see :func:`~core.exp_map.shooter.refine_by_shooting`).
    ``workers``: processes for the corners' propagations (None: all cores, when worth it; 1: here).
    ``outer_ring=True`` also gives the coordinates of the vertices just outside, in ``.ring``
    (:class:`RingCoordinates`; ``.with_ring()`` concatenates them with a separate inside mask);
    ``outer_ring=2`` the two rings outside (what a decal's edge needs where a corner lies on a face).
    """
    as_choice(planar, PLANAR_KINDS, "planar coordinates")
    depth = max(1, int(outer_ring)) if outer_ring is not False else 1
    return SurfacePolygon(
        vertices,
        faces,
        corners,
        tangent=tangent,
        progress=progress,
        exact=exact,
        workers=workers,
        ring_depth=depth,
    ).coordinates(planar, outer_ring=outer_ring)


def center_of_mass(
    vertices,
    faces,
    corners: Sequence[int],
    weights,
    tangent: str | None = None,
    exact: bool | None = None,
    workers: int | None = None,
) -> np.ndarray:
    """Riemannian centre of mass of the corners with masses ``weights``: (n,) -> (3,) xyz on the
    surface, (r, n) -> (r, 3). Use :meth:`SurfacePolygon.center_of_mass` for faces/barycentrics.

    The gradient polygons must be built as the weights' were: pass the same ``tangent`` and
    ``exact`` as to :func:`surface_coordinates` (defaults ``"project"``, False), or pass its
    :class:`SurfaceCoordinates` result as ``weights``: its settings are used (and its polygon
    reused when the mesh and corners are the same); explicit settings that contradict it raise."""
    if isinstance(weights, SurfaceCoordinates):
        res = weights
        for name, given, used in (("tangent", tangent, res.tangent), ("exact", exact, res.exact)):
            if given is not None and given != used:
                raise ValueError(
                    f"{name}={given!r} contradicts the coordinates, which were computed with "
                    f"{name}={used!r}; leave {name} unset to use theirs"
                )
        pol = res.polygon
        V = as_vertices(vertices)
        if is_surface_point_list(corners) or pol.corner_points is not None:
            same_corners = pol.corner_points is not None and list(corners) == pol.corner_points
        else:
            same_corners = np.array_equal(as_corner_list(corners, len(V)), pol.corners)
        same = V.shape == pol.input_vertices.shape and np.array_equal(V, pol.input_vertices) and same_corners
        if same:
            F, _ = triangulate(faces)
            same = F.shape == pol.triangles.shape and np.array_equal(F, pol.triangles)
        if not same:
            pol = SurfacePolygon(V, faces, corners, tangent=res.tangent, exact=res.exact, workers=workers)
        return pol.center_of_mass(res.weights).xyz
    tangent = "project" if tangent is None else tangent
    exact = False if exact is None else bool(exact)
    return (
        SurfacePolygon(vertices, faces, corners, tangent=tangent, exact=exact, workers=workers)
        .center_of_mass(weights)
        .xyz
    )
