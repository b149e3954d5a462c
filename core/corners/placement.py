"""Exact placement of geodesic polygons: corners shot from a centre along geodesics.

A corner is exp_c(r (cos a, sin a)): the straightest geodesic of length r leaving the centre c at
angle a in c's tangent plane (:class:`~core.exp_map.shooter.Shooter`, unfolded exactly triangle by
triangle), ending at a surface point -- no snapping to vertices.

* :func:`shoot_corners` -- given angles and lengths (a regular n-gon: equal lengths, equal steps);
* :func:`geodesic_rectangle` -- a width x height rectangle: the corners keep the planar rectangle's
  diagonal directions and their lengths are solved (Broyden from the planar Jacobian) so that the
  exact geodesic side lengths (pygeodesic, between the points inserted into a copy of the mesh)
  equal the request.

Angle 0 is ``reference`` (a direction in space, default +X, else +Y when +X is nearly normal to
the surface) projected onto the tangent plane at the centre; angles grow counter-clockwise about
the surface normal (the side the triangles face).
"""

from __future__ import annotations

import numpy as np

from ..errors import BeyondSurfaceError, PolygonError
from ..inputs import TURN, as_angle, as_length, as_vertices, reduce_angles
from ..inside.ball import MeshPieces, refuse_too_large
from ..mesh.triangulation import triangulate
from ..pipeline import SurfacePolygon
from ..region.extent import diameter_bound
from .frame import CenterFrame, FrameCache, center_key, local_edge_length, shoot_from
from .rectangle import grow_by_continuation
from .rectangle_solve import RectangleSolver
from .surface_point import SurfacePoint


def _triangles(vertices, faces):
    V = as_vertices(vertices)
    F, _ = triangulate(faces, V)
    return V, F


def shoot_corners(vertices, faces, center, angles, lengths, reference=None) -> list[SurfacePoint]:
    """Corners exp_c(lengths[k] (cos angles[k], sin angles[k])) as surface points of the input
    (triangle of :func:`~core.mesh.triangulation.triangulate`, barycentric, xyz). ``center`` a vertex
    index or a :class:`SurfacePoint`; angles in radians from ``reference`` (see the module), lengths
    in the mesh's unit. Raises :class:`PolygonError` where a geodesic reaches the mesh boundary."""
    return Placer(vertices, faces, frame_pad=1.0).shoot(center, angles, lengths, reference)


def geodesic_rectangle(
    vertices, faces, center, width: float, height: float, rotation: float = 0.0, reference=None
) -> list[SurfacePoint]:
    """The 4 corners (counter-clockwise from the (-w/2, -h/2) one) of a geodesic rectangle of
    exact side lengths ``width``, ``height``, ``width``, ``height`` around ``center`` (vertex index
    or :class:`SurfacePoint`), its width axis at ``rotation`` radians from ``reference``.

    The corners are shot from the centre along two geodesics through it (the diagonals, at angles
    rotation +- alpha and their opposites); the four distances along them and alpha are solved
    (Broyden, from the planar Jacobian) until the exact geodesic sides have the requested lengths
    (relative :data:`SIDE_RTOL`) and the two diagonals are equally long. In the plane that is the
    rectangle centred at the centre; on a curved surface the centre stays on both diagonals.
    Raises :class:`PolygonError` if that does not converge or a geodesic leaves
    the surface. (:class:`Placer` places many on one mesh, reusing what it can.)"""
    return Placer(vertices, faces, frame_pad=1.0).rectangle(center, width, height, rotation, reference)


class Placer:
    """Exact placements (:func:`shoot_corners`, :func:`geodesic_rectangle`) repeated on one mesh, as a
    redo panel or a decal handle asks for them: the mesh is triangulated and checked once, the
    centre's region and tangent frame are kept (a few centres), and a rectangle's solve starts from
    the last solution (its Jacobian too; a size change is predicted by one Newton step from it).
    Results are the same exact placements, to the same tolerance (:data:`SIDE_RTOL`): only the
    starting point of the iteration changes, and a warm start that fails is retried cold.

    vertices (M, 3), faces as :func:`~core.mesh.triangulation.triangulate` takes them. The caller must
    not change the arrays afterwards (make a new Placer for a new mesh).
    """

    def __init__(self, vertices, faces, frame_pad: float = 1.15, workers: int | None = 1):
        self.V, self.F = _triangles(vertices, faces)
        #: worker processes for the side measurements (:func:`~core.distances.geodesic.distance_jobs`: 1 runs
        #: here, None all cores)
        self.workers = workers
        self.frames = FrameCache(self.V, self.F, frame_pad)
        self.solver = RectangleSolver(self)  # the rectangle solves, and the last two kept
        #: what the geodesic-ball refusal reads of the mesh (its connected pieces too), kept for its polygons
        self.mesh_pieces = MeshPieces()
        self._extents: dict = {}
        self._fits: dict = {}  # piece -> the largest rectangle size refuse_too_large passed there
        #: what the last call did: "iterations" (side measurements), "warm" (started from the last
        #: solution), "fused" (its last measurement was the coordinates' own), "fuse_tried" (one was
        #: built to measure it, accepted or not), "frames_reused"
        self.info: dict = {}

    def frame(self, center, reach: float, reference=None) -> CenterFrame:
        """The centre's region holding geodesics of length ``reach`` and its frame (kept)."""
        return self.frames.get(center, reach, reference, self.info)

    def extent(self, center) -> float:
        """An upper bound on the geodesic distance between any two points of the connected piece of
        the mesh holding ``center`` (a vertex or a :class:`SurfacePoint`), from its edges
        (:func:`~core.region.extent.diameter_bound`; kept per piece). No side of a polygon placed there is
        longer."""
        v = int(self.F[center.face][0]) if isinstance(center, SurfacePoint) else int(center)
        piece = self._piece(v)
        if piece not in self._extents:
            self._extents[piece] = diameter_bound(self.V, self.F, v)
        return self._extents[piece]

    def _piece(self, v: int) -> int:
        """The connected piece of the mesh holding vertex ``v`` (the labels :attr:`mesh_pieces` keeps)."""
        return int(self.mesh_pieces.of(self.V, self.F).labels[v])

    def _refuse_unfit(self, v: int, size: float, what: str) -> None:
        """:func:`~core.inside.ball.refuse_too_large` for a polygon of geodesic diameter at least
        ``size`` on vertex ``v``'s piece, remembered per piece: the test only gets stricter with the
        size, so a size that passed there passes smaller. The first time on a piece it is tried at
        the piece's extent bound (:meth:`extent`, which no polygon there exceeds): when that passes
        (a sheet), so does every size, and a redo step that grows the decal costs no whole-mesh pass."""
        piece = self._piece(v)
        if size <= self._fits.get(piece, 0.0):
            return
        if piece not in self._fits and self.extent(v) > size:
            try:
                refuse_too_large(self.V, self.F, np.array([v]), D=self.extent(v), pieces=self.mesh_pieces)
                self._fits[piece] = self.extent(v)
                return
            except PolygonError:
                pass  # some sizes do not fit here: test this one
        refuse_too_large(self.V, self.F, np.array([v]), D=size, what=what, pieces=self.mesh_pieces)
        self._fits[piece] = max(size, self._fits.get(piece, 0.0))

    def _refuse_beyond(self, center, size: float, what: str) -> None:
        """Refuse, before any propagation, a size no polygon on the centre's piece can have."""
        local_edge_length(self.V, self.F, center)  # range checks of the centre first
        bound = self.extent(center)
        if size > bound:
            raise BeyondSurfaceError(
                f"{what} cannot fit on this surface: no two of its points are more than "
                f"{bound:.4g} apart along it (a bound from its edges), so every side and "
                f"length must be at most that; make it smaller than {bound:.4g}",
                bound,
            )

    def shoot(self, center, angles, lengths, reference=None) -> list[SurfacePoint]:
        """:func:`shoot_corners` on this mesh."""
        V, F = self.V, self.F
        a = np.asarray(angles, dtype=np.float64).ravel()
        L = np.asarray(lengths, dtype=np.float64).ravel() * np.ones(len(a))
        if not np.isfinite(a).all():
            raise PolygonError(
                f"angles must be finite numbers of radians (got {float(a[~np.isfinite(a)][0]):.6g})"
            )
        if not np.isfinite(L).all() or (L <= 0).any():
            raise PolygonError(
                f"lengths must be finite numbers > 0 (got {float(L[~(np.isfinite(L) & (L > 0))][0]):.6g})"
            )
        a = np.where(np.abs(a) > TURN, reduce_angles(a), a)  # the same directions
        self._refuse_beyond(center, float(L.max()), f"a geodesic of length {float(L.max()):g}")
        fr = self.frame(center, 1.05 * float(L.max()) + 4 * local_edge_length(V, F, center), reference)
        return shoot_from(fr, a, L)[0]

    def rectangle(
        self, center, width: float, height: float, rotation: float = 0.0, reference=None
    ) -> list[SurfacePoint]:
        """:func:`geodesic_rectangle` on this mesh (warm-started from the last rectangle placed
        near the same centre)."""
        return self._rectangle(center, width, height, rotation, reference, None)[0]

    def rectangle_polygon(
        self,
        center,
        width: float,
        height: float,
        rotation: float = 0.0,
        reference=None,
        **polygon,
    ) -> SurfacePolygon:
        """The :class:`~core.pipeline.SurfacePolygon` of :meth:`rectangle`'s corners (its
        ``corner_points``), built with ``polygon`` (``exact``, ``ring_depth``, ``tangent``) on this
        mesh and :attr:`workers`. The same corners and coordinates as :meth:`rectangle` then
        :class:`~core.pipeline.SurfacePolygon`, for less: once the next Newton step is predicted to
        land within the tolerance, the corner propagations the coordinates need measure the sides
        (pol.corner_distances, both ways round, judged as the side propagations are), so the last
        round of side propagations is skipped; corners whose sides miss there are measured and
        solved on as before."""
        pts, pol = self._rectangle(center, width, height, rotation, reference, polygon)
        return pol if pol is not None else self.polygon(pts, **polygon)

    def polygon(self, corners, **polygon) -> SurfacePolygon:
        """The :class:`~core.pipeline.SurfacePolygon` of ``corners`` on this mesh."""
        return SurfacePolygon(
            self.V, self.F, corners, workers=self.workers, pieces=self.mesh_pieces, **polygon
        )

    def _rectangle(self, center, width, height, rotation, reference, polygon):
        """(corners, their SurfacePolygon built with ``polygon`` or None) of :meth:`rectangle`."""
        w, hgt = as_length(width, "width"), as_length(height, "height")
        rotation = as_angle(rotation, "rotation")
        self._refuse_beyond(center, max(w, hgt), f"a {w:g} x {hgt:g} rectangle")
        # its sides are shortest geodesics between its corners: the ball it needs has that diameter
        v = int(self.F[center.face][0]) if isinstance(center, SurfacePoint) else int(center)
        self._refuse_unfit(v, max(w, hgt), f"a {w:g} x {hgt:g} rectangle")
        self.info = {"warm": False, "iterations": 0, "fused": False, "fuse_tried": False}
        last = self.solver.last
        if last is not None and center_key(center, reference)[1] == last["reference"]:
            h0 = local_edge_length(self.V, self.F, center)
            here = (
                center.position(self.V, self.F) if isinstance(center, SurfacePoint) else self.V[int(center)]
            )
            if np.linalg.norm(here - last["xyz"]) <= max(w, hgt, last["width"], last["height"]) + 4 * h0:
                try:
                    return self._solve(center, w, hgt, float(rotation), reference, last, polygon)
                except PolygonError:
                    pass  # a warm start that fails says nothing: solve cold
        try:
            return self._solve(center, w, hgt, float(rotation), reference, None, polygon)
        except PolygonError as ex:
            return self._grow(center, w, hgt, float(rotation), reference, ex)

    #: most solves a continuation (:meth:`_grow`) may take before it gives up
    GROW_SOLVES = 12

    def _grow(self, center, w, hgt, rot, reference, failed: PolygonError):
        """(corners, None): the rectangle by continuation in size
        (:func:`~core.corners.rectangle.grow_by_continuation`)."""

        def solve_at(scale: float, warm: bool):
            warm_from = self.solver.last if warm else None
            return self._solve(center, scale * w, scale * hgt, rot, reference, warm_from)[0]

        pts = grow_by_continuation(solve_at, w, hgt, failed, self.GROW_SOLVES)
        self.info["continued"] = True
        return pts, None

    def _solve(self, center, w, hgt, rot, reference, warm, polygon=None):
        """:meth:`~core.corners.rectangle_solve.RectangleSolver.solve` (corners, SurfacePolygon or
        None) on this mesh."""
        return self.solver.solve(center, w, hgt, rot, reference, warm, polygon)
