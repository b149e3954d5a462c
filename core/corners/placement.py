"""Exact placement of geodesic polygons: corners shot from a centre along geodesics.

A corner is exp_c(r (cos a, sin a)): the straightest geodesic of length r leaving the centre c at
angle a in c's tangent plane (:class:`~core.exp_map.log_map.Shooter`, unfolded exactly triangle by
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

from dataclasses import dataclass

import numpy as np

from ..distances.geodesic import distance_jobs
from ..errors import BeyondSurfaceError, MeshError, PolygonError
from ..exp_map.log_map import Shooter
from ..inputs import TURN, as_angle, as_length, as_vertices, reduce_angles
from ..inside.ball import refuse_too_large
from ..mesh.tables import CornerTable, Region, connected_components, extract_region, face_edges, faces_near
from ..mesh.triangulation import triangulate
from ..region.extent import diameter_bound
from ..region.local import edge_scale, region_around
from .surface_point import SurfacePoint, barycentric_of, insert_points, validate_surface_points

#: relative tolerance on the rectangle's side lengths
SIDE_RTOL = 1e-10
#: accepted when the iteration stalls above SIDE_RTOL: a corner within 1e-4 rad of an edge is moved
#: onto it when inserted (:data:`~core.corners.surface_point.SPLIT_MIN_ANGLE`), which perturbs the measured
#: sides by up to ~1e-8 relative
SIDE_RTOL_STALLED = 1e-7
MAX_ITER = 40


@dataclass
class _Frame:
    region: object
    src: int
    ct: object
    shooter: Shooter
    origin: np.ndarray  # region face -> input triangle
    V: np.ndarray
    F: np.ndarray
    normal: np.ndarray
    t1: np.ndarray
    t2: np.ndarray
    h: float
    longest: np.ndarray | None = None  # see _face_bounds
    last_directions: np.ndarray | None = None  # (k, 3) the last shot's directions at its ends
    nearest: np.ndarray | None = None


def _center_frame(V, F, center, reach: float, reference=None) -> _Frame:
    """The region within ``reach`` of the centre (a vertex or a :class:`SurfacePoint`, inserted
    into a copy), its corner table and the tangent frame at the centre."""
    if isinstance(center, SurfacePoint):
        x = validate_surface_points([center], V, F)[0]  # errors name the input's face
        got = _region_in_cut(V, F, center, x, reach)
        if got is None:
            # the whole mesh with the centre inserted (a copy): what the cut could not settle, and
            # a genuine defect, reported with the input's vertex numbers
            ins = insert_points(V, F, [center])
            Vw, Fw, c, origin = ins.vertices, ins.faces, int(ins.index[0]), ins.origin
            region, src, ct = region_around(Vw, Fw, c, reach, n_input=len(V))
            origin = origin[region.face_global]
        else:
            region, src, ct, origin = got
    else:
        c = int(center)
        if not 0 <= c < len(V):
            raise PolygonError(f"centre vertex {c} is out of range (the mesh has {len(V)} vertices)")
        if not (F == c).any():
            raise PolygonError(f"centre vertex {c} belongs to no face; pick a vertex of the surface")
        region, src, ct = region_around(V, F, c, reach)
        origin = region.face_global
    return _frame_of(region, src, ct, origin, V, F, reference)


def _frame_of(region, src: int, ct, origin: np.ndarray, V, F, reference) -> _Frame:
    """The frame of a centre's region (its local vertex ``src``): the normal there, the tangent
    directions of angle 0 and 90 degrees (from ``reference``), the shooter."""
    n = ct.normals()[src]
    ref = np.array([1.0, 0.0, 0.0]) if reference is None else np.asarray(reference, dtype=np.float64).ravel()
    if ref.shape != (3,) or not np.isfinite(ref).all():
        raise PolygonError(f"the reference direction must be 3 finite numbers, got {reference!r}")
    t1 = ref - (ref @ n) * n
    if np.linalg.norm(t1) < 0.1 * max(np.linalg.norm(ref), 1e-300):
        if (
            reference is not None
            and np.linalg.norm(ref) > 0
            and np.linalg.norm(t1) > 1e-9 * np.linalg.norm(ref)
        ):
            pass  # the caller's direction, nearly normal but usable
        else:
            alt = np.array([0.0, 1.0, 0.0])
            t1 = alt - (alt @ n) * n
    t1 /= np.linalg.norm(t1)
    h = edge_scale(region.vertices, region.faces)
    return _Frame(
        region=region,
        src=src,
        ct=ct,
        shooter=Shooter(region.vertices, region.faces),
        origin=origin,
        V=V,
        F=F,
        normal=n,
        t1=t1,
        t2=np.cross(n, t1),
        h=h,
    )


def _frame_within(fr0: _Frame, reach0: float, center: SurfacePoint, x: np.ndarray, reach: float, reference):
    """The frame of a centre that lies inside another centre's region ``fr0`` (cut for ``reach0``),
    reach ``reach`` within it: the new centre inserted into a copy of that region, which holds every
    face within ``reach`` of it (the ball about the new centre lies in the old one), instead of a new
    cut from the mesh (an offset or a moved handle: a few centimetres of a decal's size away). The
    old centre stays a vertex of it, inside a flat face: the surface is the same. None when the
    ball does not fit or the point's triangle is not in the region."""
    R = fr0.region
    if np.linalg.norm(x - R.vertices[fr0.src]) + reach > reach0:
        return None
    cand = np.flatnonzero(fr0.origin == center.face)
    if len(cand) == 0:
        return None
    bc = barycentric_of(R.vertices[R.faces[cand]], np.repeat(x[None], len(cand), 0))
    j = int(np.argmax(bc.min(1)))
    ins = insert_points(R.vertices, R.faces, [SurfacePoint(int(cand[j]), _clean(bc[[j]])[0])])
    region = Region(
        ins.vertices,
        ins.faces,
        np.r_[R.to_global, np.full(len(ins.vertices) - len(R.vertices), -1)],
        R.face_global[ins.origin],
    )
    src = int(ins.index[0])
    return _frame_of(
        region,
        src,
        CornerTable(region.vertices, region.faces),
        fr0.origin[ins.origin],
        fr0.V,
        fr0.F,
        reference,
    )


def _region_in_cut(V, F, center: SurfacePoint, x: np.ndarray, reach: float):
    """The centre's region (:func:`~core.region.local.region_around`) computed on a copy of a cut around
    the centre, with the centre inserted there, instead of on a copy of the whole mesh: (region, its
    centre, corner table, region face -> input triangle), or None when the cut cannot stand in for
    the mesh (the region reaches the cut's rim, where cutting made bow-ties the mesh does not have,
    or the region is refused: then the whole mesh says why, with its own vertex numbers)."""
    e = V[F[center.face]] - np.roll(V[F[center.face]], 1, axis=0)
    pad = 4.0 * float(np.sqrt((e**2).sum(1)).max())
    mask = faces_near(V, F, x[None], np.array([1.25 * reach + pad]))
    mask[center.face] = True
    sub = extract_region(V, F, mask)
    lut = np.full(len(F), -1, dtype=np.int64)
    lut[sub.face_global] = np.arange(len(sub.faces))
    ins = insert_points(sub.vertices, sub.faces, [SurfacePoint(lut[center.face], center.barycentric)])
    try:
        region, src, ct = region_around(ins.vertices, ins.faces, int(ins.index[0]), reach)
    except MeshError:
        return None
    # the cut's rim: its vertices with a face of the mesh outside the cut
    rim = np.zeros(len(V), dtype=bool)
    rim[F[~mask].ravel()] = True
    g = region.to_global
    g = g[g < len(sub.vertices)]  # input vertices (the inserted centre is not on the rim)
    if rim[sub.to_global[g]].any():
        return None
    return region, src, ct, sub.face_global[ins.origin][region.face_global]


def _directions(fr: _Frame, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(k,) tangent angles -> (corner (k,), phi (k,)) of the centre's ring: the wedge the direction
    projects into, the angle inside it interpolated linearly (exact where the ring is flat, as
    around a point inside a face or on an edge)."""
    ct, s = fr.ct, fr.src
    ring = ct.by_vertex[ct.vertex_start[s] : ct.vertex_start[s + 1]]
    P = fr.region.vertices
    ang = lambda e: np.arctan2(e @ fr.t2, e @ fr.t1)  # noqa: E731
    aa = ang(P[ct.a[ring]] - P[s])
    ab = ang(P[ct.b[ring]] - P[s])
    span = np.mod(ab - aa, 2 * np.pi)
    rel = np.mod(np.asarray(angles)[:, None] - aa[None], 2 * np.pi)  # (k, ring)
    inw = rel <= span[None] * (1 + 1e-12)
    if not inw.any(1).all():
        k = int(np.flatnonzero(~inw.any(1))[0])
        raise PolygonError(
            f"the surface ends at the centre in the direction {np.degrees(angles[k]):.1f} deg "
            "(the centre is on the mesh boundary); move the centre inside the surface"
        )
    j = np.argmax(inw, axis=1)
    corner = ring[j]
    frac = rel[np.arange(len(j)), j] / np.where(span[j] > 0, span[j], 1.0)
    return corner, np.clip(frac, 0, 1) * ct.angle[corner]


def _shoot(fr: _Frame, angles: np.ndarray, lengths: np.ndarray):
    """Endpoints of the geodesics as (input points, region-local points)."""
    corner, phi = _directions(fr, angles)
    end, ok, fr.last_directions, _ = fr.shooter.shoot(corner, phi, lengths, fr.ct)
    if not ok.all():
        k = int(np.flatnonzero(~ok)[0])
        raise PolygonError(
            f"the geodesic from the centre at {np.degrees(angles[k]):.1f} deg leaves the surface "
            f"(reaches its boundary) before length {lengths[k]:g}; make the polygon smaller or "
            "move it away from the boundary"
        )
    rf = fr.shooter.last_faces.copy()
    R = fr.region
    b_loc = _clean(barycentric_of(R.vertices[R.faces[rf]], end))
    f_in = fr.origin[rf]
    b_in = _clean(barycentric_of(fr.V[fr.F[f_in]], end))
    pts = [SurfacePoint(f, b, x) for f, b, x in zip(f_in, b_in, end)]
    loc = [SurfacePoint(f, b, x) for f, b, x in zip(rf, b_loc, end)]
    return pts, loc, end


def _clean(b: np.ndarray) -> np.ndarray:
    b = np.clip(b, 0.0, None)
    return b / b.sum(1, keepdims=True)


def _local_h(V: np.ndarray, F: np.ndarray, center) -> float:
    """Median edge length of the triangles at the centre."""
    if isinstance(center, SurfacePoint):
        if not 0 <= center.face < len(F):
            raise PolygonError(f"centre face {center.face} is out of range (the mesh has {len(F)} triangles)")
        t = F[[center.face]]
    else:
        c = int(center)
        if not 0 <= c < len(V):
            raise PolygonError(f"centre vertex {c} is out of range (the mesh has {len(V)} vertices)")
        t = F[(F == c).any(1)]
        if len(t) == 0:
            raise PolygonError(f"centre vertex {c} belongs to no face; pick a vertex of the surface")
    return edge_scale(V, t)


def _triangles(vertices, faces):
    V = as_vertices(vertices)
    F, _ = triangulate(faces, V)
    return V, F


def shoot_corners(vertices, faces, center, angles, lengths, reference=None) -> list[SurfacePoint]:
    """Corners exp_c(lengths[k] (cos angles[k], sin angles[k])) as surface points of the input
    (triangle of :func:`~core.mesh.triangulation.triangulate`, barycentric, xyz). ``center`` a vertex index or a
    :class:`SurfacePoint`; angles in radians from ``reference`` (see the module), lengths in the
    mesh's unit. Raises :class:`PolygonError` where a geodesic reaches the mesh boundary."""
    return Placer(vertices, faces, frame_pad=1.0).shoot(center, angles, lengths, reference)


#: angle step (radians) of the finite difference for d x_k / d theta_k (the exp map is smooth in
#: the angle between the rays' vertex crossings; 1e-7 rad moves a corner 1e-7 of its distance)
ANGLE_STEP = 1e-7


def _first_variation(tangents: dict, dr: np.ndarray, dth: np.ndarray, sign: np.ndarray) -> np.ndarray | None:
    """(5, 5) Jacobian of the rectangle's residual (4 sides - targets, r0 + r2 - r1 - r3) in
    (r0..r3, alpha), from the first variation of length: side k between corners k and j = k+1
    changes by -u_kj . dx_k - u_jk . dx_j (u: unit directions of the side at its ends, ``tangents``
    from :func:`_side_lengths`); dx_k = dr[k] d r_k + dth[k] sign[k] d alpha. None where a tangent
    is missing or not finite (Broyden's update is used then)."""
    J = np.zeros((5, 5))
    for k in range(4):
        j = (k + 1) % 4
        ukj, ujk = tangents.get((k, j)), tangents.get((j, k))
        if ukj is None or ujk is None or not (np.isfinite(ukj).all() and np.isfinite(ujk).all()):
            return None
        J[k, k] = -ukj @ dr[k]
        J[k, j] = -ujk @ dr[j]
        J[k, 4] = -(ukj @ dth[k]) * sign[k] - (ujk @ dth[j]) * sign[j]
    J[4, :4] = [1.0, -1.0, 1.0, -1.0]
    return J if np.isfinite(J).all() else None


def _end_tangents(job, d: np.ndarray, s: int, nb: list, at: np.ndarray, tangents: dict) -> None:
    """The unit directions of the shortest paths from corner s to its neighbours ``nb``, at both
    ends (see :func:`_side_lengths`): at the neighbour, the first segment towards s in the
    distance field ``d`` (m,) of the job's mesh; at s, the direction in which the path shot back
    from the neighbour arrives, reversed."""
    from ..exp_map.log_map import first_segments

    V, F, src = job[0], job[1], int(job[2][0])
    ct = CornerTable(V, F)
    at = np.asarray(at, dtype=np.int64)
    if not np.isfinite(d[at]).all():
        return
    cand = first_segments(ct, d[:, None], at)
    c, ph = cand.corner[:, 0], cand.phi[:, 0]
    u = np.cos(ph)[:, None] * ct.e1[c] + np.sin(ph)[:, None] * ct.e2[c]
    end, ok, back, _ = Shooter(V, F).shoot(c, ph, d[at], ct)
    for j, t in enumerate(nb):
        tangents[(t, s)] = u[j]
        if ok[j]:
            tangents[(s, t)] = -back[j]


def _face_bounds(fr: _Frame) -> tuple[np.ndarray, np.ndarray]:
    """(t,) the longest edge of every triangle of the centre's region, and (t,) the distance from
    the centre to its nearest vertex less that edge (no point of the triangle is nearer); kept."""
    if fr.longest is None:
        P = fr.region.vertices[fr.region.faces]
        fr.longest = np.sqrt(((P - np.roll(P, 1, axis=1)) ** 2).sum(-1)).max(1)
        dc = np.linalg.norm(fr.region.vertices - fr.region.vertices[fr.src], axis=1)
        fr.nearest = dc[fr.region.faces].min(1) - fr.longest
    return fr.longest, fr.nearest


def _side_lengths(
    fr: _Frame,
    loc: list[SurfacePoint],
    end: np.ndarray,
    guess: np.ndarray,
    margin: float = 0.03,
    workers: int | None = 1,
    first: bool = True,
    moved: np.ndarray | None = None,
    tangents: dict | None = None,
) -> np.ndarray:
    """Exact geodesic distance from corner k to corner k+1, for an even number of corners: one
    bounded propagation from every other corner reaches both its neighbours (the points inserted
    into a copy of a small region holding every path of length <= the bound between them). The
    propagations are independent: with ``workers`` they run at once on the worker pool
    (:func:`~core.distances.geodesic.distance_jobs`; the same distances as run here).

    ``guess`` (n,) estimated side lengths: the propagations stop ``margin`` (relative; plus two
    edges on the ``first`` measurement, where the guess is an estimate, not a measured length)
    beyond them and are extended for a side that is not reached. Every side found within its bound is
    exact (its shortest path lies in the bound's ellipse, which the region holds); the margin only
    sets how much is propagated.

    ``moved`` (n,), if given, receives how far each corner was moved when inserted (a corner that
    nearly touches an edge is put on it, :data:`~core.corners.surface_point.SPLIT_MIN_ANGLE`): the sides
    are exact between the inserted points, so side k is within moved[k] + moved[k+1] of the
    distance between the corners as given.

    ``tangents``, if given, receives {(k, j): u} for both ends of every side: u (3,) the unit
    direction at corner k of the shortest path to its neighbour j (first variation: moving corner
    k by dx changes the side by -u . dx). At the far end it comes from the distance field (the
    first segment, :func:`~core.exp_map.log_map.first_segments`), at the source by shooting back along it."""
    R = fr.region
    n = len(loc)
    out = np.full(n, np.nan)
    guess = np.asarray(guess, dtype=np.float64)
    B = (1.0 + margin) * guess + (2 * fr.h if first else 0.0)  # per side k (k -> k+1)
    longest, nearest = _face_bounds(fr)
    c = R.vertices[fr.src]
    reach = float(np.linalg.norm(end - c, axis=1).max())
    pending = list(range(0, n, 2))
    for _ in range(8):
        # every ellipsoid below lies in the ball of radius B / 2 about its side's midpoint, so within
        # reach + B / 2 of the centre: only the faces that reach into that ball are looked at
        cf = np.flatnonzero(nearest <= reach + 0.5 * float(B.max()))
        cv, Fc = np.unique(R.faces[cf], return_inverse=True)
        Fc = Fc.reshape(-1, 3)
        X = R.vertices[cv]
        le = longest[cf]
        dist_to = [np.linalg.norm(X - end[k], axis=1) for k in range(n)]
        jobs, wanted, nbs = [], [], []
        for s in pending:
            sides = [s, (s - 1) % n]  # side s: s -> s+1; side s-1: s-1 -> s
            nb = [(s + 1) % n, (s - 1) % n]
            # a path of length <= B from x_s to x_t lies in the ellipsoid |y - x_s| + |y - x_t| <= B,
            # whose points are within b = sqrt(B^2 - |x_s x_t|^2) / 2 of the line x_s x_t (the sum is
            # smallest, 2 sqrt(|x_s x_t|^2 / 4 + rho^2), abreast of the midpoint); a face holding such
            # a point y has its vertices within its longest edge of y: both bounds keep every face
            # the path may cross, and the second one keeps a strip, not an ellipse, along a long side
            near = np.zeros(len(cf), dtype=bool)
            for k, t in zip(sides, nb):
                e = dist_to[s] + dist_to[t]
                chord = end[t] - end[s]
                lc = float(np.linalg.norm(chord))
                rho = np.linalg.norm(np.cross(X - end[s], chord / max(lc, 1e-300)), axis=1)
                b = 0.5 * np.sqrt(max(B[k] ** 2 - lc**2, 0.0))
                near |= (e[Fc].min(1) <= B[k] + 2 * le) & (rho[Fc].min(1) <= b + le)
            fmask = np.zeros(len(R.faces), dtype=bool)
            fmask[cf[near]] = True
            fmask[[loc[s].face] + [loc[t].face for t in nb]] = True
            sub = extract_region(R.vertices, R.faces, fmask)
            lut = np.full(len(R.faces), -1)
            lut[sub.face_global] = np.arange(len(sub.faces))
            pts = [SurfacePoint(lut[loc[q].face], loc[q].barycentric) for q in [s] + nb]
            ins = insert_points(sub.vertices, sub.faces, pts)
            if moved is not None:
                for q, mv in zip([s] + nb, ins.moved):
                    moved[q] = max(moved[q], float(mv))
            used = np.unique(ins.faces)
            re = np.full(len(ins.vertices), -1)
            re[used] = np.arange(len(used))
            jobs.append(
                (
                    ins.vertices[used],
                    re[ins.faces],
                    [int(re[ins.index[0]])],
                    float(max(B[k] for k in sides)) + 2 * fr.h,
                )
            )
            wanted.append((sides, re[ins.index[1:3]]))
            nbs.append(nb)
        retry = []
        fields = distance_jobs(jobs, workers)
        for s, (sides, at), d, nb, job in zip(pending, wanted, fields, nbs, jobs):
            if tangents is not None:
                _end_tangents(job, d[:, 0], s, nb, at, tangents)
            ok = True
            for g, k in zip(d[at, 0], sides):
                if np.isfinite(g) and g <= B[k]:
                    out[k] = g
                else:  # not reached: three times the slack (at least 2 edges) again
                    B[k] = guess[k] + max(3 * (B[k] - guess[k]), 2 * fr.h)
                    ok = False
            if not ok:
                retry.append(s)
        pending = retry
        if not pending:
            return out
    raise PolygonError(
        "could not measure a side of the polygon (its corners are not connected "
        "within the surface around the centre); make it smaller"
    )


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


def _center_key(center, reference) -> tuple:
    c = (
        (int(center.face),) + tuple(center.barycentric)
        if isinstance(center, SurfacePoint)
        else (int(center),)
    )
    r = (
        None
        if reference is None
        else tuple(float(x) for x in np.asarray(reference, dtype=np.float64).ravel())
    )
    return c, r


def _round_down(x: float, digits: int = 3) -> float:
    """``x`` > 0 rounded down to ``digits`` significant digits (a size that was found, never above)."""
    e = np.floor(np.log10(x)) - (digits - 1)
    return float(np.floor(x / 10.0**e) * 10.0**e)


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

    FRAMES = 4

    def __init__(self, vertices, faces, frame_pad: float = 1.15, workers: int | None = 1):
        self.V, self.F = _triangles(vertices, faces)
        #: worker processes for the side measurements (:func:`~core.distances.geodesic.distance_jobs`: 1 runs
        #: here, None all cores)
        self.workers = workers
        #: a centre's region that turned out too small (a growing decal) is cut again this much
        #: larger than asked, so that the next steps find it big enough
        self.frame_pad = float(frame_pad)
        self._frames: list = []  # [(key, reach, frame)], most recent last
        self._last = None  # the last rectangle solve (see :meth:`rectangle`)
        self._pieces = None  # vertex -> connected piece, and piece -> extent bound
        self._extents: dict = {}
        self._before_last = None  # the one before (a slider drag is extrapolated from both)
        #: what the last call did: "iterations" (side measurements), "warm" (started from the last
        #: solution), "frames_reused"
        self.info: dict = {}

    def frame(self, center, reach: float, reference=None) -> _Frame:
        """The centre's region holding geodesics of length ``reach`` and its frame (kept)."""
        key = _center_key(center, reference)
        grows = False
        for i, (k, r, fr) in enumerate(self._frames):
            if k == key and r >= reach:
                self._frames.append(self._frames.pop(i))
                self.info["frames_reused"] = self.info.get("frames_reused", 0) + 1
                return fr
            grows |= k == key
        if grows:  # the decal grows here (a size slider): cut more than asked, for the next steps
            reach *= self.frame_pad
        fr = None
        if isinstance(center, SurfacePoint):
            x = validate_surface_points([center], self.V, self.F)[0]
            for _, r, fr0 in reversed(self._frames):
                fr = _frame_within(fr0, r, center, x, reach, reference)
                if fr is not None:
                    self.info["frames_within"] = self.info.get("frames_within", 0) + 1
                    break
        if fr is None:
            if isinstance(center, SurfacePoint) and not grows:
                reach *= self.frame_pad  # a decal's centre moves (offset, handle): keep room for it
            fr = _center_frame(self.V, self.F, center, reach, reference)
        self._frames.append((key, reach, fr))
        del self._frames[: -self.FRAMES]
        return fr

    def extent(self, center) -> float:
        """An upper bound on the geodesic distance between any two points of the connected piece of
        the mesh holding ``center`` (a vertex or a :class:`SurfacePoint`), from its edges
        (:func:`~core.region.extent.diameter_bound`; kept per piece). No side of a polygon placed there is
        longer."""
        v = int(self.F[center.face][0]) if isinstance(center, SurfacePoint) else int(center)
        if self._pieces is None:
            self._pieces = connected_components(len(self.V), face_edges(self.F))
        piece = int(self._pieces[v])
        if piece not in self._extents:
            self._extents[piece] = diameter_bound(self.V, self.F, v)
        return self._extents[piece]

    def _refuse_beyond(self, center, size: float, what: str) -> None:
        """Refuse, before any propagation, a size no polygon on the centre's piece can have."""
        _local_h(self.V, self.F, center)  # range checks of the centre first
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
        fr = self.frame(center, 1.05 * float(L.max()) + 4 * _local_h(V, F, center), reference)
        return _shoot(fr, a, L)[0]

    def rectangle(
        self, center, width: float, height: float, rotation: float = 0.0, reference=None
    ) -> list[SurfacePoint]:
        """:func:`geodesic_rectangle` on this mesh (warm-started from the last rectangle placed
        near the same centre)."""
        w, hgt = as_length(width, "width"), as_length(height, "height")
        rotation = as_angle(rotation, "rotation")
        self._refuse_beyond(center, max(w, hgt), f"a {w:g} x {hgt:g} rectangle")
        # its sides are shortest geodesics between its corners: the ball it needs has that diameter
        v = int(self.F[center.face][0]) if isinstance(center, SurfacePoint) else int(center)
        refuse_too_large(self.V, self.F, np.array([v]), D=max(w, hgt), what=f"a {w:g} x {hgt:g} rectangle")
        self.info = {"warm": False, "iterations": 0}
        last = self._last
        if last is not None and _center_key(center, reference)[1] == last["reference"]:
            h0 = _local_h(self.V, self.F, center)
            here = (
                center.position(self.V, self.F) if isinstance(center, SurfacePoint) else self.V[int(center)]
            )
            if np.linalg.norm(here - last["xyz"]) <= max(w, hgt, last["width"], last["height"]) + 4 * h0:
                try:
                    return self._solve(center, w, hgt, float(rotation), reference, last)
                except PolygonError:
                    pass  # a warm start that fails says nothing: solve cold
        try:
            return self._solve(center, w, hgt, float(rotation), reference, None)
        except PolygonError as ex:
            return self._grow(center, w, hgt, float(rotation), reference, ex)

    #: most solves a continuation (:meth:`_grow`) may take before it gives up
    GROW_SOLVES = 12

    def _grow(self, center, w, hgt, rot, reference, failed: PolygonError):
        """Where the solve from the planar guess fails (a surface that curves strongly at the
        decal's scale: the planar guess is tens of percent off and Broyden wanders), find the
        rectangle by continuation in size: solve a smaller one, then grow it to the requested size
        in steps, each started from the last solution. If it cannot be grown all the way, the
        error says up to which size a rectangle was found here."""
        solves, s = 0, None
        for s0 in (0.5, 0.25):
            solves += 1
            try:
                self._solve(center, s0 * w, s0 * hgt, rot, reference, None)
                s = s0
                break
            except PolygonError:
                continue
        if s is None:
            raise failed
        step = 1.3
        while solves < self.GROW_SOLVES:
            nxt = min(1.0, s * step)
            solves += 1
            try:
                pts = self._solve(center, nxt * w, nxt * hgt, rot, reference, self._last)
            except PolygonError:
                if step < 1.05:
                    break
                step = float(np.sqrt(step))
                continue
            s = nxt
            if s >= 1.0:
                self.info["continued"] = True
                return pts
        fw, fh = _round_down(s * w), _round_down(s * hgt)
        raise PolygonError(
            f"a {w:g} x {hgt:g} rectangle with exact geodesic sides was not found around this centre: "
            f"one was found up to {fw:g} x {fh:g} ({100 * s:.0f}% of the size) and not beyond, the "
            f"surface curves too much here (or ends) for a larger one; make the decal at most "
            f"{fw:g} x {fh:g} or move it (the full size: {failed})"
        )

    def _solve(self, center, w, hgt, rot, reference, warm):
        V, F = self.V, self.F
        sign = np.array([1, -1, 1, -1])  # corner k at rot + base_k + sign_k * alpha
        base = np.array([np.pi, 0.0, 0.0, np.pi])

        def angles(alpha):
            return rot + base + sign * alpha

        target = np.array([w, hgt, w, hgt])

        def residual_planar(x):
            r, al = x[:4], x[4]
            a = angles(al)
            p = r[:, None] * np.stack([np.cos(a), np.sin(a)], 1)
            d = np.linalg.norm(np.roll(p, -1, 0) - p, axis=1)
            return np.r_[d - target, r[0] + r[2] - r[1] - r[3]]

        def planar_jacobian(x):
            J = np.zeros((5, 5))
            f0 = residual_planar(x)
            eps = 1e-7 * max(x[:4].max(), 1e-300)
            for k in range(5):
                dx = np.zeros(5)
                dx[k] = eps if k < 4 else 1e-7
                J[:, k] = (residual_planar(x + dx) - f0) / dx[k]
            return J

        x = np.r_[np.full(4, np.hypot(w, hgt) / 2), np.arctan2(hgt, w)]
        h0 = _local_h(V, F, center)
        reach = r0 = x[:4].max()
        if warm is not None:
            # start where the last solve ended (its Jacobian too); a change of size moves the
            # solution by about J^-1 (the change of the targets): one Newton step, no measurement
            J = warm["J"].copy()
            x = self._extrapolated(center, w, hgt, rot, reference)
            if x is None:
                x = warm["x"].copy()
                dt = np.r_[target - warm["target"], 0.0]
                try:
                    x = x + np.linalg.solve(J, dt)
                except np.linalg.LinAlgError:
                    pass
            x[4] = np.clip(x[4], 1e-3, np.pi / 2 - 1e-3)
            if not (np.isfinite(x).all() and (x[:4] > 0).all()):
                raise PolygonError("warm start left the admissible range")
            self.info["warm"] = True
        else:
            J = planar_jacobian(x)
        fr = self.frame(center, 2.6 * reach + 4 * h0, reference)
        res_prev = step = None
        best, stall = (np.inf, None, None), 0
        res = np.full(5, np.nan)
        d_prev, miss = None, np.inf
        for it in range(MAX_ITER):
            r = x[:4]
            if r.max() > 1.3 * reach:  # the corners went farther: a larger region
                reach = r.max()
                fr = self.frame(center, 2.6 * reach + 4 * h0, reference)
            ang_k = angles(x[4])
            pts, loc, end = _shoot(fr, ang_k, r)
            dr = fr.last_directions.copy()  # d x_k / d r_k
            c_eps, p_eps = _directions(fr, ang_k + ANGLE_STEP)
            dth = (fr.shooter.shoot(c_eps, p_eps, r, fr.ct)[0] - end) / ANGLE_STEP  # d x_k / d theta_k
            moved = np.zeros(4)
            tangents: dict = {}
            # no side is longer than the way through the centre: a bound that always holds
            r1 = np.roll(r, -1)
            est = np.sqrt(np.maximum(r * r + r1 * r1 - 2 * r * r1 * np.cos(np.roll(ang_k, -1) - ang_k), 0.0))
            if d_prev is None:
                d = _side_lengths(
                    fr,
                    loc,
                    end,
                    np.maximum(est, target),
                    workers=self.workers,
                    moved=moved,
                    tangents=tangents,
                )
            else:
                # near the solution a step changes the sides by about the last miss: propagate only a
                # little beyond the last lengths (smaller ellipses; a side not reached is extended)
                d = _side_lengths(
                    fr,
                    loc,
                    end,
                    np.maximum(d_prev, target),
                    margin=min(0.03, max(0.002, 4 * miss)),
                    workers=self.workers,
                    first=False,
                    moved=moved,
                    tangents=tangents,
                )
            d_prev = d
            self.info["iterations"] = it + 1
            res = np.r_[d - target, r[0] + r[2] - r[1] - r[3]]
            side_miss = float(np.abs(res[:4] / target).max())
            miss = max(side_miss, abs(res[4]) / target.max())
            # a corner that nearly touches an edge is measured on it (moved <= ~1e-4 of an edge):
            # while it stays that close, no step changes what is measured across the edge, and the
            # sides are as exact as the corners can be inserted (a rectangle on a Blender grid at
            # round sizes puts its corners on the grid lines, up to float32 rounding)
            snap = float(((moved + np.roll(moved, -1)) / target).max())
            self.info.setdefault("misses", []).append(miss)  # how each measurement missed, for diagnosis
            if miss <= SIDE_RTOL or (
                0 < snap and side_miss <= SIDE_RTOL + snap and abs(res[4]) / target.max() <= SIDE_RTOL
            ):
                return self._done(pts, x, J, target, w, hgt, center, reference, rot)
            if miss < best[0]:
                best, stall = (miss, pts, x.copy()), 0
            else:
                stall += 1
                if stall >= 4 and best[0] <= SIDE_RTOL_STALLED:
                    return self._done(best[1], best[2], J, target, w, hgt, center, reference, rot)
                if stall >= 6:  # no progress: it does not exist (fail fast)
                    break
            if r.max() > 4 * r0:  # the corners run away from the centre
                break
            if it >= 8 and best[0] > 1e-2:  # feasible rectangles are within 1e-3 by now (Broyden)
                break
            Ja = _first_variation(tangents, dr, dth, sign)
            if Ja is not None:  # the sides' exact derivatives here: Newton
                J = Ja
            elif res_prev is not None:  # else Broyden's good update of the Jacobian
                J = J + np.outer(res - res_prev - J @ step, step) / max(step @ step, 1e-300)
            try:
                step = np.linalg.solve(J, -res)
            except np.linalg.LinAlgError:
                J = planar_jacobian(x)
                step = np.linalg.solve(J, -res)
            # keep the corners on their rays and the opening inside (0, pi/2)
            lim = np.r_[0.5 * r, 0.25]
            step = step * min(1.0, float((lim / np.maximum(np.abs(step), 1e-300)).min()))
            x = x + step
            x[4] = np.clip(x[4], 1e-3, np.pi / 2 - 1e-3)
            res_prev = res
        if best[0] <= SIDE_RTOL_STALLED:
            return self._done(best[1], best[2], J, target, w, hgt, center, reference, rot)
        raise PolygonError(
            f"a {w:g} x {hgt:g} rectangle with exact geodesic sides does not exist around "
            f"this centre (the side lengths did not converge; worst miss {np.abs(res).max():.3g}); "
            "the decal is too large for the curvature here, make it smaller"
        )

    def _params(self, center, w, hgt, rot) -> np.ndarray:
        """A placement's parameters as one vector in length units: size, rotation (times the size,
        so that a turn moves the corners about that much) and the centre's position."""
        xyz = center.position(self.V, self.F) if isinstance(center, SurfacePoint) else self.V[int(center)]
        return np.r_[w, hgt, rot * np.hypot(w, hgt) / 2, np.asarray(xyz, dtype=np.float64)]

    def _extrapolated(self, center, w, hgt, rot, reference):
        """The solution predicted from the last two solves when this request continues their change
        (a slider drag: width, height, rotation or offset moving one way): linear in the step, so
        the first measurement misses by the change's second order only. None when it does not."""
        a, b = self._before_last, self._last
        if (
            a is None
            or b is None
            or a["reference"] != b["reference"]
            or _center_key(center, reference)[1] != b["reference"]
        ):
            return None
        d1 = b["p"] - a["p"]
        d2 = self._params(center, w, hgt, rot) - b["p"]
        n1, n2 = np.linalg.norm(d1), np.linalg.norm(d2)
        if n1 == 0 or n2 == 0 or d1 @ d2 < 0.999 * n1 * n2:
            return None
        t = n2 / n1
        if t > 3:  # far beyond what was seen: not a prediction
            return None
        x = b["x"] + t * (b["x"] - a["x"])
        return x if np.isfinite(x).all() and (x[:4] > 0).all() else None

    def _done(self, pts, x, J, target, w, hgt, center, reference, rot):
        xyz = center.position(self.V, self.F) if isinstance(center, SurfacePoint) else self.V[int(center)]
        self._before_last = self._last
        self._last = {
            "x": x.copy(),
            "J": J.copy(),
            "target": target.copy(),
            "width": w,
            "height": hgt,
            "xyz": np.asarray(xyz, dtype=np.float64),
            "reference": _center_key(center, reference)[1],
            "p": self._params(center, w, hgt, rot),
        }
        return pts
