"""Cheap upper bounds on distances along a surface, for refusing sizes that cannot fit before any
geodesic is propagated.

Every shortest path between two vertices is at most as long as any path along the edges, and a
point of a triangle is within the triangle's longest edge of each of its vertices (in the flat
triangle). So on a connected piece whose vertices are all within e edges of one vertex v, each
edge at most l long, no two surface points are farther apart along the surface than 2 l (e + 1).
"""

from __future__ import annotations

import numpy as np


def hop_distances(n_vertices: int, edges: np.ndarray, source: int) -> np.ndarray:
    """(M,) the fewest edges from vertex ``source`` to every vertex (-1 where unreachable), by a
    breadth-first search over the (E, 2) ``edges`` taken both ways; one vectorised step per level."""
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    src = np.concatenate([e[:, 0], e[:, 1]])
    dst = np.concatenate([e[:, 1], e[:, 0]])
    order = np.argsort(src, kind="stable")
    nbr = dst[order]
    start = np.searchsorted(src[order], np.arange(n_vertices + 1))
    hops = np.full(n_vertices, -1, dtype=np.int64)
    hops[source] = 0
    frontier = np.array([source], dtype=np.int64)
    level = 0
    while len(frontier):
        lo, cnt = start[frontier], start[frontier + 1] - start[frontier]
        first = np.cumsum(cnt) - cnt
        idx = np.repeat(lo - first, cnt) + np.arange(int(cnt.sum()))
        nb = np.unique(nbr[idx])
        nb = nb[hops[nb] < 0]
        level += 1
        hops[nb] = level
        frontier = nb
    return hops


def diameter_bound(vertices: np.ndarray, triangles: np.ndarray, vertex: int) -> float:
    """An upper bound (the mesh's length unit) on the geodesic distance between any two points of
    the connected piece of the surface (T, 3) ``triangles`` that holds ``vertex``: 2 l (e + 1) (see
    the module). ``inf`` when the piece's edge lengths are not all finite (no bound then)."""
    V = np.asarray(vertices, dtype=np.float64)
    F = np.asarray(triangles, dtype=np.int64)
    edges = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    hops = hop_distances(len(V), edges, int(vertex))
    on = edges[hops[edges[:, 0]] >= 0]
    if len(on) == 0:
        return float("inf")
    longest = float(np.sqrt(((V[on[:, 0]] - V[on[:, 1]]) ** 2).sum(1)).max())
    if not np.isfinite(longest):
        return float("inf")
    return 2.0 * longest * (int(hops.max()) + 1)
