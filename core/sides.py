"""The polygon's sides as traced curves on the mesh, and the vertices they enclose.

A side is the exact geodesic from corner i to corner i+1 (pygeodesic's MMP path on a thin strip
around it that the geodesic cannot leave). Traced through the mesh, each path is a sequence of
mesh vertices it passes and edges it crosses. Removing those from the vertex graph leaves the
vertices off the curve in pieces; the pieces that reach the region's rim are outside, the others
are enclosed (Jordan: the sides of an injective polygon bound a disc).

This is a construction of the inside that shares nothing with the log map (no tangent frames, no
first segments, no winding numbers): :func:`~core.inside.classify_inside` selects with it and
checks the gradient polygons' winding against it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import MeshError, PolygonError
from .geodesic import GeodesicSolver
from .mesh import Region, connected_components, extract_region, face_edges, index_mask

#: strip around side i that holds its geodesic: d_i + d_{i+1} <= L_i + STRIP_EDGES * h
STRIP_EDGES = 4.0


class OpenSides(PolygonError):
    """The traced sides do not bound a region on the mesh they were traced on (its rim cuts the
    polygon, or they cross themselves): a larger region may close them."""


@dataclass
class TracedSide:
    """One side's exact geodesic: ``points`` (k, 3) from corner i to corner i+1; per point the
    region-local mesh element it lies on: ``a`` (k,) a vertex, and ``b`` (k,) the other end of the
    edge it crosses, or -1 where the point is the vertex ``a`` itself."""

    points: np.ndarray
    a: np.ndarray
    b: np.ndarray


@dataclass
class Enclosure:
    """What the traced sides enclose on a region: (m,) bool masks of its vertices ``inside``
    (enclosed, off the curve), ``on_curve`` (a side passes through them) and ``outside`` (reach
    the region's rim without crossing a side)."""

    inside: np.ndarray
    on_curve: np.ndarray
    outside: np.ndarray
    #: (m,) bool: off the curve, but walled in by vertices it passes through, so its side is not
    #: known from the curve (an exterior wedge pinched off at a corner, or an inside one vertex wide)
    cut_off: np.ndarray


def side_strip(region: Region, dist: np.ndarray, corners: np.ndarray, lengths: np.ndarray, h: float,
               i: int) -> tuple[Region, int, int]:
    """The piece of ``region`` a geodesic from corner i to corner i+1 cannot leave: the faces with
    a vertex where d_i + d_{i+1} <= L_i + margin, connected to corner i. Returns it and the two
    corners' indices in it."""
    n = len(corners)
    j = (i + 1) % n
    ok = dist[:, i] + dist[:, j] <= lengths[i] + STRIP_EDGES * h
    sub = extract_region(region.vertices, region.faces, ok[region.faces].any(1))
    local = np.full(len(region.vertices), -1)
    local[sub.to_global] = np.arange(len(sub.to_global))
    lab = connected_components(len(sub.vertices), face_edges(sub.faces))
    s = int(local[corners[i]])
    keep = lab[sub.faces[:, 0]] == lab[s]
    if not keep.all():
        sub = extract_region(region.vertices, region.faces, index_mask(len(region.faces), sub.face_global[keep]))
        local[:] = -1
        local[sub.to_global] = np.arange(len(sub.to_global))
    return sub, int(local[corners[i]]), int(local[corners[j]])


def _vertex_faces(faces: np.ndarray, m: int) -> tuple[np.ndarray, np.ndarray]:
    """CSR of the faces around every vertex: faces ``order[start[v]:start[v + 1]]`` contain v."""
    flat = faces.ravel()
    order = np.argsort(flat, kind="stable") // 3
    start = np.r_[0, np.cumsum(np.bincount(flat, minlength=m))]
    return order, start


def locate_path(points: np.ndarray, vertices: np.ndarray, faces: np.ndarray, source: int) -> tuple[np.ndarray, np.ndarray]:
    """The mesh element of every point of a path on a triangle mesh, walking from ``source``.

    ``points`` (k, 3) a geodesic polyline starting at vertex ``source`` whose consecutive points
    share a face (MMP paths bend only at vertices and cross edges elsewhere). Returns (a, b) (k,):
    the vertex a point is at (b = -1), or the edge (a, b) it crosses."""
    order, start = _vertex_faces(faces, len(vertices))
    k = len(points)
    a, b = np.full(k, -1), np.full(k, -1)
    a[0] = source
    scale = np.abs(points).max() if k else 1.0
    if k and np.abs(points[0] - vertices[source]).max() > 1e-9 * max(scale, 1e-300):
        raise MeshError("a traced side does not start at its corner")   # pragma: no cover
    for p in range(1, k):
        near = order[start[a[p - 1]]:start[a[p - 1] + 1]]
        if b[p - 1] >= 0:                      # an edge: the faces on both sides of it
            near = near[(faces[near] == b[p - 1]).any(1)]
        cand = faces[near]
        q = points[p]
        # every vertex and edge of the candidate faces; the point is on the nearest one
        ends = np.concatenate([cand[:, [0, 1]], cand[:, [1, 2]], cand[:, [2, 0]]])
        A, B = vertices[ends[:, 0]], vertices[ends[:, 1]]
        ab = B - A
        t = np.clip(((q - A) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-300), 0.0, 1.0)
        dist = np.sqrt(((A + t[:, None] * ab - q) ** 2).sum(1))
        e = int(np.argmin(dist))
        if dist[e] > 1e-6 * max(scale, 1e-300):
            raise MeshError("a traced side left the faces around its last point")   # pragma: no cover
        span = np.sqrt((ab[e] ** 2).sum())
        tol = 1e-9 * max(span, 1e-300)
        if t[e] * span <= tol:
            a[p] = ends[e, 0]
        elif (1 - t[e]) * span <= tol:
            a[p] = ends[e, 1]
        else:
            a[p], b[p] = ends[e]
    return a, b


def trace_sides(region: Region, dist: np.ndarray, corners: np.ndarray, lengths: np.ndarray,
                h: float) -> list[TracedSide]:
    """The n sides of the polygon with region-local ``corners`` (n,), exact distances ``dist``
    (m, n) and side lengths ``lengths`` (n,) (L_i = d(v_i, v_{i+1})), traced on their strips."""
    out = []
    for i in range(len(corners)):
        sub, s, t = side_strip(region, dist, corners, lengths, h, i)
        _, pts = GeodesicSolver(sub.vertices, sub.faces).path(s, t)
        sa, sb = locate_path(pts, sub.vertices, sub.faces, s)
        a = sub.to_global[sa]
        b = np.where(sb >= 0, sub.to_global[np.maximum(sb, 0)], -1)
        out.append(TracedSide(points=pts, a=a, b=b))
    return out


def enclosed(region: Region, sides: list[TracedSide], outside_seed: np.ndarray) -> Enclosure:
    """The region's vertices the traced ``sides`` enclose.

    Along a mesh edge whose ends are off the curve, the two ends are on the same side of it exactly
    when the curve crosses the edge an even number of times (geodesics cross edges transversally:
    a path along an edge passes through its ends). So the vertices off the curve split into pieces
    joined by evenly crossed edges, and an oddly crossed edge joins two pieces on opposite sides:
    every piece gets its side from ``outside_seed`` (m,) bool, vertices known to be outside (the
    region's rim beyond the polygon), through that two-colouring. Pieces no seed reaches are
    ``cut_off`` (the curve passes through vertices all around them). A colouring that contradicts
    itself (seeds on both sides) raises :class:`OpenSides`."""
    m = len(region.vertices)
    on = np.zeros(m, dtype=bool)
    keys = [np.zeros(0, np.int64)]
    for s in sides:
        on[s.a[s.b < 0]] = True
        e = s.b >= 0
        keys.append(np.minimum(s.a[e], s.b[e]) * m + np.maximum(s.a[e], s.b[e]))
    ck, cc = np.unique(np.concatenate(keys), return_counts=True)
    und = np.unique(np.sort(face_edges(region.faces), axis=1), axis=0)
    und = und[~on[und[:, 0]] & ~on[und[:, 1]]]
    odd = np.isin(und[:, 0] * m + und[:, 1], ck[cc % 2 == 1])
    piece = connected_components(m, und[~odd])
    # two-colour the pieces across the oddly crossed edges (few pieces: a plain search)
    pairs = np.unique(np.sort(np.stack([piece[und[odd, 0]], piece[und[odd, 1]]], 1), axis=1), axis=0)
    if (pairs[:, 0] == pairs[:, 1]).any():
        raise OpenSides("the polygon's traced sides do not close (an edge is crossed an odd number of times "
                        "between two vertices on the same side)")
    nbrs: dict[int, list[int]] = {}
    for u, v in pairs.tolist():
        nbrs.setdefault(u, []).append(v)
        nbrs.setdefault(v, []).append(u)
    colour: dict[int, int] = {int(k): 0 for k in np.unique(piece[outside_seed & ~on])}
    todo = list(colour)
    while todo:
        u = todo.pop()
        for v in nbrs.get(u, ()):
            if v not in colour:
                colour[v] = 1 - colour[u]
                todo.append(v)
            elif colour[v] == colour[u]:
                raise OpenSides("the polygon's geodesic sides do not bound a region of the surface (which side "
                                "of them a vertex is on depends on the way to it): they cross each other or wind "
                                "around a part; pick corners closer together, in order around the polygon")
    side = np.full(m, -1)
    if colour:
        ks = np.fromiter(colour.keys(), dtype=np.int64)
        lut = np.full(m, -1)
        lut[ks] = np.fromiter(colour.values(), dtype=np.int64)
        side = lut[piece]
    side[on] = -2
    return Enclosure(inside=side == 1, on_curve=on, outside=side == 0, cut_off=side == -1)


def distance_to_sides(points: np.ndarray, sides: list[TracedSide]) -> np.ndarray:
    """(k,) distance in space from each of ``points`` (k, 3) to the nearest traced side."""
    out = np.full(len(points), np.inf)
    if len(points) == 0:
        return out
    for s in sides:
        A, B = s.points[:-1], s.points[1:]
        ab = B - A
        for lo in range(0, len(points), 256):
            q = points[lo:lo + 256, None, :]
            t = np.clip(((q - A) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300), 0.0, 1.0)
            d = np.sqrt(((A + t[..., None] * ab - q) ** 2).sum(-1)).min(1, initial=np.inf)
            out[lo:lo + 256] = np.minimum(out[lo:lo + 256], d)
    return out
