"""The polygon's sides as traced curves on the mesh, and the vertices they enclose.

A side is the exact geodesic from corner i to corner i+1 (pygeodesic's MMP path on the thin strip
around it that the geodesic cannot leave, :func:`side_strip`). Traced through the mesh, each path is a
sequence of
mesh vertices it passes and edges it crosses. Removing those from the vertex graph leaves the
vertices off the curve in pieces; the pieces that reach the region's rim are outside, the others
are enclosed (Jordan: the sides of an injective polygon bound a disc).

This is a construction of the inside that shares nothing with the log map (no tangent frames, no
first segments, no winding numbers): :func:`~core.inside.classify.classify_inside` selects with it and
checks the gradient polygons' winding against it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..distances.geodesic import path_jobs
from ..errors import MeshError, PolygonError
from ..mesh.tables import Region, connected_components, extract_region, face_edges, index_mask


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


def side_strip(
    region: Region, dist: np.ndarray, corners: np.ndarray, lengths: np.ndarray, i: int
) -> tuple[Region, int, int]:
    """The piece of ``region`` a geodesic from corner i to corner i+1 cannot leave, and the two
    corners' indices in it: the faces with a vertex v where d_i(v) + d_{i+1}(v) <= L_i + 2 e, e the
    face's longest edge (a face the geodesic crosses at x has such a vertex: d(v) <= d(x) + |v - x|
    for both distances), connected to corner i."""
    n = len(corners)
    j = (i + 1) % n
    F, X = region.faces, region.vertices
    e = np.sqrt(((X[F] - X[np.roll(F, 1, axis=1)]) ** 2).sum(-1)).max(1)
    s = dist[:, i] + dist[:, j]
    keep = s[F].min(1) <= lengths[i] + 2 * e * (1 + 1e-9)
    sub = extract_region(X, F, keep)
    local = np.full(len(X), -1)
    local[sub.to_global] = np.arange(len(sub.to_global))
    lab = connected_components(len(sub.vertices), face_edges(sub.faces))
    start = int(local[corners[i]])
    piece = lab[sub.faces[:, 0]] == lab[start]
    if not piece.all():
        sub = extract_region(X, F, index_mask(len(F), sub.face_global[piece]))
        local[:] = -1
        local[sub.to_global] = np.arange(len(sub.to_global))
    return sub, int(local[corners[i]]), int(local[corners[j]])


def locate_path(points: np.ndarray, vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The mesh element of every point of a path on a (small) triangle mesh.

    ``points`` (k, 3) a geodesic polyline (MMP paths bend only at vertices and cross edges
    elsewhere, so every point is on an edge). Returns (a, b) (k,): the vertex a point is at
    (b = -1), or the edge (a, b) it crosses: the nearest of all the mesh's edges (the first in
    sorted order among equally near ones). Raises :class:`MeshError` for a point on no edge.

    Only the edges near a point are measured (:func:`near_edges`): an edge within the tolerance of
    a point has an end within half the longest edge (plus the tolerance) of it, so the nearest
    edge is among them whenever the point is on one, and a point none of them holds is on none."""
    E = _unique_edges(faces, len(vertices))
    span2 = np.maximum(((vertices[E[:, 1]] - vertices[E[:, 0]]) ** 2).sum(1), 1e-300)
    scale = max(float(np.abs(points).max(initial=0.0)), 1e-300)
    reach = 0.5 * float(np.sqrt(span2.max(initial=0.0))) + 2e-6 * scale
    p, e = near_edges(points, vertices, E, reach)
    d2, t = _edge_distances2(points[p], vertices[E[e, 0]], vertices[E[e, 1]], span2[e])
    # per point, the nearest candidate, ties to the lowest edge index (as an argmin over all edges)
    order = np.lexsort((e, d2, p))
    first = order[np.r_[True, p[order][1:] != p[order][:-1]]] if len(order) else order
    if len(first) < len(points) or (np.sqrt(d2[first]) > 1e-6 * scale).any():
        raise MeshError("a traced side left the faces it was traced on")
    edge, t = e[first], t[first]
    span = np.sqrt(span2[edge])
    tol = 1e-9 * span
    at_a, at_b = t * span <= tol, (1 - t) * span <= tol
    a = np.where(at_b, E[edge, 1], E[edge, 0])
    b = np.where(at_a | at_b, -1, E[edge, 1])
    return a, b


def _unique_edges(faces: np.ndarray, m: int) -> np.ndarray:
    """(e, 2) the undirected edges (a < b) of ``faces`` on ``m`` vertices, each once, sorted."""
    ee = face_edges(faces)
    key = np.unique(np.minimum(ee[:, 0], ee[:, 1]) * m + np.maximum(ee[:, 0], ee[:, 1]))
    return np.stack([key // m, key % m], 1)


def _edge_distances2(q: np.ndarray, A: np.ndarray, B: np.ndarray, span2: np.ndarray):
    """(squared distance from the points ``q`` (..., 3) to the segments A B (..., 3), the clamped
    parameter of the nearest point on each), ``span2`` the segments' squared lengths."""
    AB = B - A
    t = np.clip(((q - A) * AB).sum(-1) / span2, 0.0, 1.0)
    return ((A + t[..., None] * AB - q) ** 2).sum(-1), t


def near_edges(points: np.ndarray, vertices: np.ndarray, edges: np.ndarray, reach: float):
    """(point, edge) index pairs (two (q,) arrays): every edge of ``edges`` (e, 2) with an end
    within ``reach`` of a point of ``points`` (k, 3) (and possibly more: the ends in the grid cells
    of side ``reach`` around the point's), each pair once."""
    if len(points) == 0 or len(edges) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    lo = np.minimum(vertices.min(0), points.min(0))
    cell = max(reach, 1e-300)
    n = np.floor((np.maximum(vertices.max(0), points.max(0)) - lo) / cell).astype(np.int64) + 3

    def key(ijk):
        return (ijk[..., 0] * n[1] + ijk[..., 1]) * n[2] + ijk[..., 2]

    vk = key(np.floor((vertices - lo) / cell).astype(np.int64) + 1)
    by_cell = np.argsort(vk, kind="stable")
    sk = vk[by_cell]
    off = np.stack(np.meshgrid([-1, 0, 1], [-1, 0, 1], [-1, 0, 1], indexing="ij"), -1).reshape(-1, 3)
    pk = key(np.floor((points - lo) / cell).astype(np.int64)[:, None, :] + 1 + off).ravel()  # (k*27,)
    start, stop = np.searchsorted(sk, pk, "left"), np.searchsorted(sk, pk, "right")
    cnt = stop - start
    pt = np.repeat(np.arange(len(points)), 27)
    pv = np.repeat(pt, cnt)
    vv = by_cell[np.repeat(start - np.cumsum(cnt) + cnt, cnt) + np.arange(cnt.sum())]
    # the edges at each found vertex (both ends)
    ends = np.r_[edges[:, 0], edges[:, 1]]
    ids = np.r_[np.arange(len(edges)), np.arange(len(edges))]
    by_end = np.argsort(ends, kind="stable")
    first = np.searchsorted(ends[by_end], np.arange(len(vertices) + 1))
    deg = first[vv + 1] - first[vv]
    pp = np.repeat(pv, deg)
    ee = ids[by_end[np.repeat(first[vv] - np.cumsum(deg) + deg, deg) + np.arange(deg.sum())]]
    pair = np.unique(pp * len(edges) + ee)
    return pair // len(edges), pair % len(edges)


def trace_sides(
    region: Region, dist: np.ndarray, corners: np.ndarray, lengths: np.ndarray, workers: int | None = 1
) -> list[TracedSide]:
    """The n sides of the polygon with region-local ``corners`` (n,), exact distances ``dist``
    (m, n) and side lengths ``lengths`` (n,) (L_i = d(v_i, v_{i+1})), traced on their strips
    (on the running worker pool with ``workers`` != 1: :func:`~core.distances.geodesic.path_jobs`)."""
    strips = [side_strip(region, dist, corners, lengths, i) for i in range(len(corners))]
    paths = path_jobs([(sub.vertices, sub.faces, s, t) for sub, s, t in strips], workers=workers)
    out = []
    for (sub, _, _), (_, pts) in zip(strips, paths):
        sa, sb = locate_path(pts, sub.vertices, sub.faces)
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
    und = _unique_edges(region.faces, m)
    und = und[~on[und[:, 0]] & ~on[und[:, 1]]]
    odd = np.isin(und[:, 0] * m + und[:, 1], ck[cc % 2 == 1])
    piece = connected_components(m, und[~odd])
    # two-colour the pieces across the oddly crossed edges (few pieces: a plain search)
    pairs = np.unique(np.sort(np.stack([piece[und[odd, 0]], piece[und[odd, 1]]], 1), axis=1), axis=0)
    if (pairs[:, 0] == pairs[:, 1]).any():
        raise OpenSides(
            "the polygon's traced sides do not close (an edge is crossed an odd number of times "
            "between two vertices on the same side)"
        )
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
                raise OpenSides(
                    "the polygon's geodesic sides do not bound a region of the surface (which side "
                    "of them a vertex is on depends on the way to it): they cross each other or wind "
                    "around a part; pick corners closer together, in order around the polygon"
                )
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
            q = points[lo : lo + 256, None, :]
            t = np.clip(((q - A) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300), 0.0, 1.0)
            d = np.sqrt(((A + t[..., None] * ab - q) ** 2).sum(-1)).min(1, initial=np.inf)
            out[lo : lo + 256] = np.minimum(out[lo : lo + 256], d)
    return out
