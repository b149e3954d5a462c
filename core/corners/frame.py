"""The centre of a placed polygon: its region, its tangent frame, and the geodesics shot from it.

A :class:`CenterFrame` holds the region within reach of the centre (a vertex, or a
:class:`~core.corners.surface_point.SurfacePoint` inserted into a copy of the mesh), its corner
table, the unit normal and the tangent directions of angle 0 and 90 degrees there, and a
:class:`~core.exp_map.shooter.Shooter` on the region. Angle 0 is ``reference`` (default +X, else +Y
when +X is nearly normal to the surface) projected onto the tangent plane; angles grow
counter-clockwise about the normal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import MeshError, PolygonError
from ..exp_map.shooter import Shooter
from ..mesh.tables import CornerTable, Region, extract_region, faces_near
from ..region.local import edge_scale, region_around
from .surface_point import SurfacePoint, barycentric_of, insert_points, validate_surface_points


@dataclass
class CenterFrame:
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


def center_frame(V, F, center, reach: float, reference=None) -> CenterFrame:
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
    return frame_of(region, src, ct, origin, V, F, reference)


def frame_of(region, src: int, ct, origin: np.ndarray, V, F, reference) -> CenterFrame:
    """The frame of a centre's region (its local vertex ``src``): the normal there, the tangent
    directions of angle 0 and 90 degrees (from ``reference``), the shooter."""
    n = ct.normal_at(src)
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
    return CenterFrame(
        region=region,
        src=src,
        ct=ct,
        shooter=Shooter(region.vertices, region.faces, ct),
        origin=origin,
        V=V,
        F=F,
        normal=n,
        t1=t1,
        t2=np.cross(n, t1),
        h=h,
    )


def frame_within(
    fr0: CenterFrame, reach0: float, center: SurfacePoint, x: np.ndarray, reach: float, reference
):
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
    return frame_of(
        region,
        src,
        CornerTable.after_split(fr0.ct, region.vertices, region.faces),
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


def directions(fr: CenterFrame, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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


def shoot_from(fr: CenterFrame, angles: np.ndarray, lengths: np.ndarray):
    """Endpoints of the geodesics as (input points, region-local points)."""
    corner, phi = directions(fr, angles)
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


def local_edge_length(V: np.ndarray, F: np.ndarray, center) -> float:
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


def center_key(center, reference) -> tuple:
    """A centre (vertex or surface point) and reference direction as a hashable key."""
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


class FrameCache:
    """The regions and frames of the last few centres placed on one mesh (most recent last)."""

    FRAMES = 4

    def __init__(self, V: np.ndarray, F: np.ndarray, frame_pad: float = 1.15):
        self.V, self.F = V, F
        #: a centre's region that turned out too small (a growing decal) is cut again this much
        #: larger than asked, so that the next steps find it big enough
        self.frame_pad = float(frame_pad)
        self._frames: list = []  # [(key, reach, frame)], most recent last

    def get(self, center, reach: float, reference, info: dict) -> CenterFrame:
        """The centre's region holding geodesics of length ``reach`` and its frame (kept); counts
        ``frames_reused`` and ``frames_within`` in ``info``."""
        key = center_key(center, reference)
        grows = False
        for i, (k, r, fr) in enumerate(self._frames):
            if k == key and r >= reach:
                self._frames.append(self._frames.pop(i))
                info["frames_reused"] = info.get("frames_reused", 0) + 1
                return fr
            grows |= k == key
        if grows:  # the decal grows here (a size slider): cut more than asked, for the next steps
            reach *= self.frame_pad
        fr = None
        if isinstance(center, SurfacePoint):
            x = validate_surface_points([center], self.V, self.F)[0]
            for _, r, fr0 in reversed(self._frames):
                fr = frame_within(fr0, r, center, x, reach, reference)
                if fr is not None:
                    info["frames_within"] = info.get("frames_within", 0) + 1
                    break
        if fr is None:
            if isinstance(center, SurfacePoint) and not grows:
                reach *= self.frame_pad  # a decal's centre moves (offset, handle): keep room for it
            fr = center_frame(self.V, self.F, center, reach, reference)
        self._frames.append((key, reach, fr))
        del self._frames[: -self.FRAMES]
        return fr
