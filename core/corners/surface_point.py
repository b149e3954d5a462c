"""Surface points: polygon corners anywhere on a triangle mesh, not only at its vertices.

A :class:`SurfacePoint` is a triangle index (into the triangulated faces, the order of
:func:`core.mesh.triangulation.triangulate` with the vertices) and barycentric weights of that triangle's
three vertices.
:func:`closest_points` snaps 3-D positions onto the surface. The geodesic solver only takes
vertices as sources, so :func:`insert_points` inserts the points into a **copy** of the mesh
(splitting the triangles, or the edge, they lie on); the caller's arrays are never written, and the
new vertices are numbered after the input's (results keep the input's vertex numbering).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..errors import CoincidentCornersError, MeshError, PolygonError
from ..inputs import as_length
from ..mesh.tables import MIN_ANGLE

#: barycentric weights may miss summing to 1 (or dip below 0) by this much (rounding)
BARY_TOL = 1e-9
#: a point whose split would make a triangle with an angle below this (radians) is moved onto the
#: edge (or vertex) it nearly touches: the exact solver refuses needles (MIN_ANGLE = 1e-5). The
#: move is at most ~1e-4 of the local edge length and is reported (``InsertedPoints.moved``).
SPLIT_MIN_ANGLE = 1e-4


@dataclass(frozen=True)
class SurfacePoint:
    """A point on a triangle mesh: ``face`` the triangle index, ``barycentric`` (3,) weights of its
    vertices (non-negative, summing to 1); ``xyz`` optional (3,) position (filled by the helpers
    that create points; informational)."""

    face: int
    barycentric: tuple
    xyz: tuple | None = field(default=None, compare=False)

    def __init__(self, face: int, barycentric, xyz=None):
        object.__setattr__(self, "face", int(face))
        object.__setattr__(
            self, "barycentric", tuple(float(b) for b in np.asarray(barycentric, float).ravel())
        )
        object.__setattr__(self, "xyz", None if xyz is None else tuple(float(x) for x in np.ravel(xyz)))

    def position(self, vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
        """(3,) the point's position on the mesh."""
        return np.asarray(self.barycentric) @ vertices[triangles[self.face]]


Corner = "int | SurfacePoint"


def is_surface_point_list(corners) -> bool:
    """Whether a corner list holds any :class:`SurfacePoint` (else it is vertex indices)."""
    try:
        return any(isinstance(c, SurfacePoint) for c in corners)
    except TypeError:
        return False


def _triangle_angles(P: np.ndarray) -> np.ndarray:
    """(k, 3, 3) triangles -> (k, 3) interior angles."""
    out = np.empty(P.shape[:2])
    for i in range(3):
        a = P[:, (i + 1) % 3] - P[:, i]
        b = P[:, (i + 2) % 3] - P[:, i]
        out[:, i] = np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), (a * b).sum(-1))
    return out


def validate_surface_points(points: Sequence, vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Check every surface point of ``points`` (ints are vertex indices, left to the caller) and
    return (k, 3) their positions (NaN rows for vertex entries). Raises :class:`PolygonError` for a
    face out of range or barycentrics that are not finite, negative or do not sum to 1, and
    :class:`MeshError` for a point on a degenerate (zero-area or needle) triangle."""
    T = len(triangles)
    out = np.full((len(points), 3), np.nan)
    for i, p in enumerate(points):
        if not isinstance(p, SurfacePoint):
            continue
        if not 0 <= p.face < T:
            raise PolygonError(
                f"corner {i}: face {p.face} is out of range (the mesh has {T} triangles); "
                "give a triangle index of the triangulated mesh"
            )
        b = np.asarray(p.barycentric)
        if b.shape != (3,) or not np.isfinite(b).all():
            raise PolygonError(
                f"corner {i}: barycentric weights must be 3 finite numbers, got {p.barycentric}"
            )
        if (b < -BARY_TOL).any():
            raise PolygonError(
                f"corner {i}: barycentric weights {b.tolist()} are negative; the point is outside "
                f"face {p.face} (snap it with core.closest_points)"
            )
        if abs(b.sum() - 1) > BARY_TOL:
            raise PolygonError(f"corner {i}: barycentric weights {b.tolist()} sum to {b.sum():.12g}, not 1")
        tri = vertices[triangles[p.face]]
        if not np.isfinite(tri).all():
            raise MeshError(f"corner {i}: face {p.face} has vertices with NaN or infinite coordinates")
        ang = _triangle_angles(tri[None])[0]
        if ang.min() < MIN_ANGLE or not np.isfinite(ang).all():
            raise MeshError(
                f"corner {i} lies on face {p.face}, which is degenerate (zero area or a needle, on "
                f"vertices {triangles[p.face].tolist()}); use Mesh > Clean Up > Degenerate Dissolve, "
                "or place the corner elsewhere"
            )
        out[i] = b @ tri
    return out


@dataclass
class InsertedPoints:
    """A copy of a triangle mesh with points inserted as vertices.

    ``vertices`` (M + k', 3) the input's vertices then the new ones; ``faces`` (T', 3) triangles
    (triangle t < T is the input's triangle t or the first piece of it; later rows are pieces);
    ``origin`` (T',) the input triangle every triangle is part of; ``index`` (k,) the vertex of
    every requested point (an input vertex where the point is one); ``moved`` (k,) how far a point
    was moved onto the edge or vertex it nearly touched (0 for most; see :data:`SPLIT_MIN_ANGLE`).
    """

    vertices: np.ndarray
    faces: np.ndarray
    origin: np.ndarray
    index: np.ndarray
    moved: np.ndarray
    n_input_vertices: int

    def to_input_point(
        self, face: np.ndarray, xyz: np.ndarray, triangles: np.ndarray, input_vertices: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Points on triangles of this copy (face (r,), xyz (r, 3)) as (input triangle (r,),
        barycentric (r, 3)) of the input mesh (pieces are coplanar with their input triangle)."""
        f = self.origin[np.asarray(face, dtype=np.int64)]
        return f, barycentric_of(input_vertices[triangles[f]], xyz)


def barycentric_of(tri: np.ndarray, x: np.ndarray) -> np.ndarray:
    """(r, 3, 3) triangles, (r, 3) points -> (r, 3) barycentric weights of the points' projections
    onto the triangles' planes."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    e0, e1, w = b - a, c - a, x - a
    d00, d01, d11 = (e0 * e0).sum(1), (e0 * e1).sum(1), (e1 * e1).sum(1)
    d20, d21 = (w * e0).sum(1), (w * e1).sum(1)
    den = d00 * d11 - d01 * d01
    with np.errstate(divide="ignore", invalid="ignore"):
        v = (d11 * d20 - d01 * d21) / den
        u = (d00 * d21 - d01 * d20) / den
    return np.stack([1 - v - u, v, u], 1)


def insert_points(vertices: np.ndarray, triangles: np.ndarray, points: Sequence) -> InsertedPoints:
    """Insert ``points`` (vertex indices or :class:`SurfacePoint`) into a copy of the mesh.

    A point inside a triangle splits it into three; a point on an edge (or so near one that a piece
    would be a needle) splits the triangles on both sides of the edge into two each; a point at (or
    within :data:`SPLIT_MIN_ANGLE` of) a vertex is that vertex. Points are inserted one after the
    other, so several may share a triangle or an edge. Raises :class:`PolygonError` when two
    points are the same point.
    """
    V0 = np.asarray(vertices, dtype=np.float64)
    F0 = np.asarray(triangles, dtype=np.int64)
    pos = validate_surface_points(points, V0, F0)
    M = len(V0)
    mesh = _SplitMesh(V0, F0)
    index = np.full(len(points), -1, dtype=np.int64)
    moved = np.zeros(len(points))
    for i, p in enumerate(points):
        if not isinstance(p, SurfacePoint):
            index[i] = int(p)
            continue
        index[i], moved[i] = mesh.insert(p, pos[i])
    # two corners on one point
    u, cnt = np.unique(index, return_counts=True)
    if (cnt > 1).any():
        dup = u[cnt > 1][0]
        who = np.flatnonzero(index == dup).tolist()
        raise CoincidentCornersError(
            f"corners {who} are the same point of the surface"
            + (f" (vertex {int(dup)})" if dup < M else "")
            + "; every corner must be a distinct point"
        )
    Vn = np.concatenate([V0, np.array(mesh.newV).reshape(-1, 3)])
    Fn = mesh.faces_now()
    On = np.concatenate([mesh.origin, np.array(mesh.extra_o, dtype=np.int64)])
    return InsertedPoints(vertices=Vn, faces=Fn, origin=On, index=index, moved=moved, n_input_vertices=M)


class _SplitMesh:
    """The copy of a mesh that :func:`insert_points` splits, one point after the other: new
    vertices are numbered after the input's, new triangles after its triangles (``origin``: the
    input triangle each piece is part of)."""

    def __init__(self, V0: np.ndarray, F0: np.ndarray):
        self.V0, self.M = V0, len(V0)
        self.newV: list[np.ndarray] = []
        self.F = F0.copy()
        self.origin = np.arange(len(F0))
        self.pieces: dict[int, list[int]] = {}  # input triangle -> its current pieces (when split)
        self.extra_f: list[np.ndarray] = []
        self.extra_o: list[int] = []

    def vert(self, i: int) -> np.ndarray:
        return self.V0[i] if i < self.M else self.newV[i - self.M]

    def faces_now(self) -> np.ndarray:
        return np.concatenate([self.F] + ([np.array(self.extra_f)] if self.extra_f else []))

    def set_face(self, t: int, f) -> None:
        if t < len(self.F):
            self.F[t] = f
        else:
            self.extra_f[t - len(self.F)] = np.asarray(f)

    def add_face(self, f, o: int) -> int:
        self.extra_f.append(np.asarray(f, dtype=np.int64))
        self.extra_o.append(o)
        self.pieces.setdefault(o, [o]).append(len(self.F) + len(self.extra_f) - 1)
        return len(self.F) + len(self.extra_f) - 1

    def face(self, t: int) -> np.ndarray:
        return self.F[t] if t < len(self.F) else self.extra_f[t - len(self.F)]

    def new_vertex(self, x: np.ndarray) -> int:
        self.newV.append(x)
        return self.M + len(self.newV) - 1

    def insert(self, p: SurfacePoint, x: np.ndarray) -> tuple[int, float]:
        """Insert the point ``p`` at ``x`` (3,): (its vertex, how far it was moved onto an edge or a
        vertex)."""
        # the piece of the input triangle that holds x
        cand = self.pieces.get(p.face, [p.face])
        tris = np.array([[self.vert(j) for j in self.face(t)] for t in cand])
        bc = barycentric_of(tris, np.repeat(x[None], len(cand), 0))
        k = int(np.argmax(bc.min(1)))
        t = cand[k]
        f = self.face(t).copy()
        b = np.clip(bc[k], 0.0, None)
        b /= b.sum()
        P = np.array([self.vert(j) for j in f])
        # which split keeps every piece away from needles
        subs = np.array([[P[0], P[1], x], [P[1], P[2], x], [P[2], P[0], x]])
        ang = _triangle_angles(subs)
        if np.isfinite(ang).all() and ang.min() >= SPLIT_MIN_ANGLE:
            nv = self.new_vertex(x)
            self.set_face(t, [f[0], f[1], nv])
            self.add_face([f[1], f[2], nv], p.face)
            self.add_face([f[2], f[0], nv], p.face)
            return nv, 0.0
        got = self._split_edge(f, b, x)
        if got is not None:
            return got
        # at (or nearly at) a vertex
        j = int(f[int(np.argmax(b))])
        return j, float(np.linalg.norm(self.vert(j) - x))

    def _split_edge(self, f: np.ndarray, b: np.ndarray, x: np.ndarray) -> tuple[int, float] | None:
        """On (or nearly on) an edge of triangle ``f`` (barycentric ``b`` of ``x``): the edge opposite
        the smallest weight, split at the nearest point to ``x`` in every triangle on it; None when
        that would make a needle."""
        e = int(np.argmin(b))
        a_, b_ = f[(e + 1) % 3], f[(e + 2) % 3]
        A, B = self.vert(a_), self.vert(b_)
        s = float(np.clip(((x - A) @ (B - A)) / ((B - A) @ (B - A)), 0.0, 1.0))
        y = A + s * (B - A)
        allF = self.faces_now()
        on_edge = np.flatnonzero((allF == a_).any(1) & (allF == b_).any(1))
        # the pieces after splitting every triangle on that edge at y
        plan = []
        for tt in on_edge:
            g = allF[tt]
            r = int(np.flatnonzero((g != a_) & (g != b_))[0])
            g = np.roll(g, -((r + 1) % 3))  # (u, w, opposite) with {u, w} = {a_, b_}
            plan.append((int(tt), g))
        test = []
        for _, g in plan:
            U, W, O = self.vert(g[0]), self.vert(g[1]), self.vert(g[2])
            test += [[U, y, O], [y, W, O]]
        ang = _triangle_angles(np.array(test))
        if not (np.isfinite(ang).all() and ang.min() >= SPLIT_MIN_ANGLE):
            return None
        nv = self.new_vertex(y)
        for tt, g in plan:
            o = int(self.origin[tt]) if tt < len(self.F) else self.extra_o[tt - len(self.F)]
            self.set_face(tt, [g[0], nv, g[2]])
            self.add_face([nv, g[1], g[2]], o)
        return nv, float(np.linalg.norm(y - x))


@dataclass
class ClosestPoints:
    """Closest surface points of query positions: ``face`` (k,), ``barycentric`` (k, 3), ``xyz``
    (k, 3), ``distance`` (k,) (mesh length unit). ``points()`` gives them as :class:`SurfacePoint`."""

    face: np.ndarray
    barycentric: np.ndarray
    xyz: np.ndarray
    distance: np.ndarray

    def points(self) -> list[SurfacePoint]:
        return [SurfacePoint(f, b, x) for f, b, x in zip(self.face, self.barycentric, self.xyz)]


def _closest_on_triangles(p: np.ndarray, A: np.ndarray, B: np.ndarray, C: np.ndarray):
    """Closest point of p (3,) on every triangle (A, B, C each (t, 3)): (t, 3) barycentric, (t,)
    squared distance (Ericson, Real-Time Collision Detection 5.1.5, vectorised)."""
    ab, ac, ap = B - A, C - A, p - A
    d1, d2 = (ab * ap).sum(1), (ac * ap).sum(1)
    bp = p - B
    d3, d4 = (ab * bp).sum(1), (ac * bp).sum(1)
    cp = p - C
    d5, d6 = (ab * cp).sum(1), (ac * cp).sum(1)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    t = len(A)
    bary = np.zeros((t, 3))
    done = np.zeros(t, dtype=bool)

    def put(mask, w):
        nonlocal done
        m = mask & ~done
        bary[m] = w[m] if np.ndim(w) == 2 else w
        done |= m

    with np.errstate(divide="ignore", invalid="ignore"):
        put((d1 <= 0) & (d2 <= 0), np.array([1.0, 0, 0]))
        put((d3 >= 0) & (d4 <= d3), np.array([0, 1.0, 0]))
        v = d1 / (d1 - d3)
        put((vc <= 0) & (d1 >= 0) & (d3 <= 0), np.stack([1 - v, v, 0 * v], 1))
        put((d6 >= 0) & (d5 <= d6), np.array([0, 0, 1.0]))
        w = d2 / (d2 - d6)
        put((vb <= 0) & (d2 >= 0) & (d6 <= 0), np.stack([1 - w, 0 * w, w], 1))
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        put((va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0), np.stack([0 * w, 1 - w, w], 1))
        den = 1.0 / (va + vb + vc)
        v, w = vb * den, vc * den
        put(np.ones(t, dtype=bool), np.stack([1 - v - w, v, w], 1))
    q = bary[:, :1] * A + bary[:, 1:2] * B + bary[:, 2:] * C
    d2 = ((q - p) ** 2).sum(1)
    return bary, np.where(np.isfinite(d2), d2, np.inf)


def closest_points(vertices, triangles, positions, max_distance: float | None = None) -> ClosestPoints:
    """The closest point on the mesh of every position (k, 3) (exact point-triangle distance over
    every non-degenerate triangle; O(k T), meant for a few positions such as a cursor or corners).

    ``max_distance``: raise :class:`PolygonError` for a position farther than that from the surface.
    """
    V = np.asarray(vertices, dtype=np.float64)
    F = np.asarray(triangles, dtype=np.int64)
    X = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    if not np.isfinite(X).all():
        k = int(np.flatnonzero(~np.isfinite(X).all(1))[0])
        raise PolygonError(f"positions must be finite numbers (position {k} is {tuple(X[k].tolist())})")
    if max_distance is not None:
        max_distance = as_length(max_distance, "max_distance", allow_zero=True)
    if len(F) == 0:
        raise MeshError("the mesh has no faces to snap onto")
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    n = np.cross(B - A, C - A)
    area = np.linalg.norm(n, axis=1)
    scale = float(np.nanmax(np.ptp(V, axis=0))) or 1.0
    good = np.isfinite(area) & (area > 1e-24 * scale * scale)
    tid = np.flatnonzero(good)
    if len(tid) == 0:
        raise MeshError("every face of the mesh is degenerate; nothing to snap onto")
    A, B, C = A[tid], B[tid], C[tid]
    out_f = np.zeros(len(X), dtype=np.int64)
    out_b = np.zeros((len(X), 3))
    out_d = np.zeros(len(X))
    for i, p in enumerate(X):
        bary, d2 = _closest_on_triangles(p, A, B, C)
        k = int(np.argmin(d2))
        out_f[i], out_b[i], out_d[i] = tid[k], bary[k], np.sqrt(d2[k])
    xyz = np.einsum("kj,kjd->kd", out_b, V[F[out_f]])
    if max_distance is not None and (out_d > max_distance).any():
        k = int(np.argmax(out_d))
        raise PolygonError(
            f"position {X[k].tolist()} is {out_d[k]:.6g} from the surface, farther than "
            f"{max_distance:g}; move it onto (or near) the mesh"
        )
    return ClosestPoints(face=out_f, barycentric=out_b, xyz=xyz, distance=out_d)
