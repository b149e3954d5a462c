"""Seamless adjacent decals (the paper's section 8): several quads sharing sides, one UV map.

Edge linearity makes a surface coordinate vanish on every side not incident to its corner and vary
linearly (in the geodesic's arc length) along the two sides that are, so two polygons sharing a side
give the same texture coordinates on it as soon as they map the side's two corners to the same UV
points. :func:`layout_uv` maps quad j of a layout with ``columns`` cells per row to cell
(j mod columns, j div columns) of a regular grid in UV space, its corners in order to the cell's
bottom-left, bottom-right, top-right and top-left corners; a mesh vertex that is a corner of several
quads must land on the same UV point in all of them, or the layout is refused (a seam would follow).
Pure NumPy; no ``bpy``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..errors import PolygonError
from ..inputs import Progress, as_count, as_index_array, as_length
from ..mesh.tables import connected_components

CELL_CORNERS = np.array([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)])


@dataclass
class LayoutUV:
    """``uv`` (M, 2) per input vertex (NaN where no polygon covers it); ``owner`` (M,) the polygon
    whose coordinates gave the vertex its UV (-1: none; on a shared side, the first listed);
    ``cells`` (k, 2) each polygon's cell (column, row); ``cell`` the cell size in UV units;
    ``targets`` (k, 4, 2) the UV corners of each polygon; ``coordinates`` the k
    :class:`~core.SurfaceCoordinates`; ``shared_jump`` the largest UV difference, in cells, between
    two polygons at a vertex both cover (their shared sides)."""

    uv: np.ndarray
    owner: np.ndarray
    cells: np.ndarray
    cell: float
    targets: np.ndarray
    coordinates: list
    shared_jump: float


def layout_cells(k: int, columns: int) -> np.ndarray:
    """(k, 2) int: cell (column, row) of polygon j = (j mod columns, j div columns)."""
    j = np.arange(int(k))
    return np.stack([j % int(columns), j // int(columns)], 1)


def layout_targets(k: int, columns: int) -> tuple[np.ndarray, float]:
    """(k, 4, 2) UV corners of the k cells of a layout with ``columns`` cells per row, square cells
    fitting the unit square; and the cell size."""
    if int(columns) < 1:
        raise PolygonError(f"columns must be at least 1, got {columns}")
    cells = layout_cells(k, columns)
    rows = int(cells[:, 1].max()) + 1 if k else 1
    size = 1.0 / max(int(columns), rows)
    return (cells[:, None, :] + CELL_CORNERS[None]) * size, size


def check_shared_corners(polygons: np.ndarray, targets: np.ndarray, tol: float = 1e-12) -> None:
    """Every mesh vertex used as a corner by several polygons maps to one UV point, and no polygon
    reuses a vertex (PolygonError naming the vertex and the polygons otherwise)."""
    seen: dict[int, tuple[int, np.ndarray]] = {}
    for j, quad in enumerate(polygons):
        if len(set(int(v) for v in quad)) != len(quad):
            raise PolygonError(f"polygon {j} uses a vertex twice: {list(map(int, quad))}")
        for i, v in enumerate(quad):
            v = int(v)
            if v in seen:
                j0, uv0 = seen[v]
                if np.max(np.abs(uv0 - targets[j, i])) > tol:
                    raise PolygonError(
                        f"vertex {v} is a corner of polygons {j0} and {j} but lands on different cell "
                        "corners "
                        f"({uv0.tolist()} and {targets[j, i].tolist()}): list each quad's corners in the "
                        "order "
                        "bottom-left, bottom-right, top-right, top-left of its cell, cells row by row"
                    )
            else:
                seen[v] = (j, targets[j, i])


def layout_uv(
    vertices,
    faces,
    polygons: Sequence[Sequence[int]],
    columns: int,
    planar: str = "mean_value",
    tangent: str = "project",
    progress: Progress = None,
    workers: int | None = None,
) -> LayoutUV:
    """One UV map for a layout of quads sharing sides.

    vertices (M, 3); faces (T, 3) or polygons; ``polygons`` (k, 4) corner vertex indices, quad j in
    cell (j mod columns, j div columns), corners in the order bottom-left, bottom-right, top-right,
    top-left of the cell. Each quad's coordinates are :func:`~core.surface_coordinates`; a vertex's UV
    is sum_i b_i(p) t_i with t its quad's cell corners. Raises PolygonError for an inconsistent layout.
    """
    from ..pipeline import surface_coordinates

    polys = as_index_array(polygons, "polygons")
    columns = as_count(columns, "columns", 1)
    if polys.ndim != 2 or polys.shape[1] != 4 or len(polys) == 0:
        raise PolygonError(f"give the layout as quads (k, 4) of corner vertices, got shape {polys.shape}")
    targets, size = layout_targets(len(polys), columns)
    check_shared_corners(polys, targets)
    m = len(np.asarray(vertices))
    uv = np.full((m, 2), np.nan)
    owner = np.full(m, -1, np.int64)
    jump = 0.0
    results = []
    for j, quad in enumerate(polys):
        sub = (lambda f, j=j: progress((j + f) / len(polys))) if progress else None
        res = surface_coordinates(
            vertices, faces, quad, planar=planar, tangent=tangent, progress=sub, workers=workers
        )
        results.append(res)
        here = res.weights @ targets[j]
        seen = owner[res.vertices] >= 0
        if seen.any():
            jump = max(jump, float(np.max(np.abs(uv[res.vertices[seen]] - here[seen]))) / size)
        fresh = res.vertices[~seen]
        uv[fresh] = here[~seen]
        owner[fresh] = j
    return LayoutUV(uv, owner, layout_cells(len(polys), columns), size, targets, results, jump)


#: a vertex where two selected edges meet at less than 180 - 45 degrees is a corner of the layout
TURN_DEGREES = 45.0


def layout_from_edges(
    vertices, triangles, edges, turn_degrees: float = TURN_DEGREES
) -> tuple[np.ndarray, int]:
    """The quads of a layout marked by edge loops: a strip or grid of cells whose sides are runs of the
    given mesh ``edges`` (k, 2) (what a user selects in Edit Mode, e.g. with Alt-click loops).

    The cells are the pieces of the surface the edges cut out (faces joined across unselected edges)
    that are bounded by the edges alone, through exactly 4 corners; a corner is a vertex where 3 or more
    selected edges meet, or 2 meet at a turn of more than ``turn_degrees``. On a closed surface with a
    single cell, the smaller of the two pieces is the cell (on a surface with a border, the edges may run
    along it: a layout can cover the whole sheet). Cells sharing a side are neighbours in the
    grid; each cell's corners are taken counter-clockwise about the faces' normals, so the layout is
    not mirrored. vertices (M, 3); triangles (T, 3) (consistently wound). Returns (quads (k, 4) vertex
    indices, bottom-left, bottom-right, top-right, top-left of each cell, row by row; columns), ready
    for :func:`layout_uv`. Raises PolygonError naming what to fix for edges that do not bound such a grid.
    """
    V = np.asarray(vertices, dtype=np.float64)
    T = np.asarray(triangles, dtype=np.int64)
    turn = as_length(turn_degrees, "turn_degrees")
    if turn >= 180:
        raise PolygonError(f"turn_degrees must be a finite number in (0, 180) (got {turn:.6g})")
    E, deg = _selected_edges(edges, len(V))
    node = _layout_corners(V, E, deg, turn)
    cells = _cells(V, T, E, node)
    if not cells:
        raise PolygonError(
            "the selected edges bound no cell with 4 corners: select edge loops that cut the "
            "surface into quads (a corner is where 3 or more selected edges meet, or 2 at a turn)"
        )
    return _grid_order(cells)


def _selected_edges(edges, m: int) -> tuple[np.ndarray, np.ndarray]:
    """(the selected edges (k, 2) sorted and unique, selected edges per vertex (m,)), refused unless
    they can bound cells: at least 4, and closed (no vertex ends a run)."""
    E = np.unique(np.sort(as_index_array(edges, "edges").reshape(-1, 2), axis=1), axis=0)
    if len(E) < 4:
        raise PolygonError(
            f"select the layout's edge loops: {len(E)} edges are selected, a cell needs 4 sides"
        )
    deg = np.bincount(E.ravel(), minlength=m)
    ends = np.flatnonzero(deg == 1)
    if len(ends):
        raise PolygonError(
            f"the selected edges end at vertex {int(ends[0])}: select closed loops that bound the "
            "cells (each side a run of edges from corner to corner)"
        )
    return E, deg


def _cells(V: np.ndarray, T: np.ndarray, E: np.ndarray, node: np.ndarray) -> list:
    """The cells as counter-clockwise corner lists: the pieces of the surface (triangles joined
    across edges that are not in ``E``) bounded by selected edges alone in one simple loop through
    exactly 4 corners (``node`` (M,) bool); on a closed surface cut in two, the smaller piece."""
    m = len(V)
    key = lambda a, b: np.minimum(a, b) * m + np.maximum(a, b)  # noqa: E731
    da, db = T.ravel(), np.roll(T, -1, axis=1).ravel()  # directed edges a -> b of each triangle
    k = key(da, db)
    tri = np.repeat(np.arange(len(T)), 3)
    selected = np.isin(k, key(E[:, 0], E[:, 1]))
    order = np.argsort(k, kind="stable")
    ks, ts, ss = k[order], tri[order], selected[order]
    same = (ks[1:] == ks[:-1]) & ~ss[1:]
    lab = connected_components(len(T), np.c_[ts[:-1][same], ts[1:][same]])
    pieces = np.unique(lab)
    area = 0.5 * np.linalg.norm(np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]]), axis=1)
    cells, outside = [], 0
    for p in pieces:
        mine = lab[tri] == p
        kk, inv, count = np.unique(k[mine], return_inverse=True, return_counts=True)
        rim = count[inv] == 1
        if not selected[mine][rim].all() or not rim.any():
            outside += 1  # reaches the mesh's own border (or has no rim): not a cell
            continue
        cyc = _rim_loop(da[mine][rim].tolist(), db[mine][rim].tolist())
        if cyc is None:
            outside += 1  # several loops or a pinched rim: the outside of a grid
            continue
        corners = [v for v in cyc if node[v]]
        if len(corners) != 4:
            outside += 1
            continue
        cells.append((corners, float(area[lab == p].sum())))
    _, once = np.unique(k, return_counts=True)
    closed = not (once == 1).any()
    if outside == 0 and closed and len(cells) > 1:  # a closed surface cut in two: the larger piece is outside
        cells.pop(int(np.argmax([a for _, a in cells])))
    return [c for c, _ in cells]


def _layout_corners(V: np.ndarray, E: np.ndarray, deg: np.ndarray, turn: float) -> np.ndarray:
    """(M,) bool: the layout's corners, vertices where 3+ selected edges ``E`` (k, 2) meet, or 2 at a
    turn of more than ``turn`` degrees; ``deg`` (M,) selected edges per vertex."""
    m = len(V)
    node = deg >= 3
    two = np.flatnonzero(deg == 2)
    if len(two):
        other = np.full((m, 2), -1)
        cnt = np.zeros(m, np.int64)
        for a, b in ((E[:, 0], E[:, 1]), (E[:, 1], E[:, 0])):
            for x, y in zip(a.tolist(), b.tolist()):
                if deg[x] == 2:
                    other[x, cnt[x]] = y
                    cnt[x] += 1
        u1 = V[other[two, 0]] - V[two]
        u2 = V[other[two, 1]] - V[two]
        c = np.einsum("kd,kd->k", u1, u2) / np.maximum(
            np.linalg.norm(u1, axis=1) * np.linalg.norm(u2, axis=1), 1e-300
        )
        node[two[c > np.cos(np.pi - np.radians(turn))]] = True
    return node


def _rim_loop(starts: list, ends: list) -> list | None:
    """The vertices of a piece's rim, given as directed edges ``starts[i] -> ends[i]``, in order
    around it from the smallest; None when the rim is not one simple loop."""
    nxt = {}
    simple = True
    for a, b in zip(starts, ends):
        if a in nxt:
            simple = False
        nxt[a] = b
    cyc = [min(nxt)] if simple else []
    while simple:
        b = nxt[cyc[-1]]
        if b == cyc[0]:
            break
        cyc.append(b)
        if len(cyc) > len(nxt):
            simple = False
    return cyc if simple and len(cyc) == len(nxt) else None


def _grid_order(cells: list) -> tuple[np.ndarray, int]:
    """Cells given as counter-clockwise corner lists -> (quads (k, 4) BL, BR, TR, TL row by row, columns)."""
    side_of = _sides_of(cells)

    def neighbour(j, a, b):
        js = [x for x in side_of[frozenset((a, b))] if x != j]
        return js[0] if js else None

    def labelled(j, r):
        c = cells[j]
        return [c[(r + i) % 4] for i in range(4)]  # BL, BR, TR, TL

    j0, r0 = _corner_cell(cells, neighbour, labelled)
    pos = {j0: (0, 0)}
    rot = {j0: r0}
    todo = [j0]
    # (side as label indices, step, the neighbour's labels that must equal ours: {their index: our index})
    steps = (
        ((1, 2), (1, 0), {0: 1, 3: 2}),
        ((2, 3), (0, 1), {1: 2, 0: 3}),
        ((3, 0), (-1, 0), {1: 0, 2: 3}),
        ((0, 1), (0, -1), {3: 0, 2: 1}),
    )
    while todo:
        j = todo.pop()
        lab = labelled(j, rot[j])
        for (s0, s1), (dc, dr), match in steps:
            y = neighbour(j, lab[s0], lab[s1])
            if y is None:
                continue
            ry = [r for r in range(4) if all(labelled(y, r)[a] == lab[b] for a, b in match.items())]
            want = (pos[j][0] + dc, pos[j][1] + dr)
            if not ry:
                raise PolygonError(
                    f"cells next to the side between vertices {lab[s0]} and {lab[s1]} run in opposite "
                    "directions (the faces' normals disagree there); recalculate normals"
                )
            if y in pos:
                if pos[y] != want or rot[y] != ry[0]:
                    raise PolygonError(
                        "the selected cells do not form a grid (a cell is reached at two places); "
                        "select edge loops that make a strip or a grid of quads"
                    )
                continue
            pos[y], rot[y] = want, ry[0]
            todo.append(y)
    if len(pos) != len(cells):
        raise PolygonError(
            f"the selected edges bound {len(cells)} cells in several separate groups ({len(pos)} in the "
            "first); select one strip or grid"
        )
    order, cols = _row_by_row(pos, len(cells))
    quads = np.array([labelled(j, rot[j]) for j in order], dtype=np.int64)
    return quads, cols


def _sides_of(cells: list) -> dict:
    """{side (frozenset of its two corners): the cells bounded by it}, refused when a side bounds more
    than 2 cells."""
    side_of = {}
    for j, c in enumerate(cells):
        for s in range(4):
            side_of.setdefault(frozenset((c[s], c[(s + 1) % 4])), []).append(j)
    for pair, js in side_of.items():
        if len(js) > 2:
            raise PolygonError(
                f"the side between vertices {sorted(pair)} bounds {len(js)} cells: a layout is a strip "
                "or grid of quads, each side shared by at most 2"
            )
    return side_of


def _corner_cell(cells: list, neighbour, labelled) -> tuple[int, int]:
    """(cell, rotation of its labels) to start the grid from: a corner cell, its left and bottom
    sides on the layout's rim (preferring one with a right neighbour)."""
    best = None
    for j, c in enumerate(cells):
        for r in range(4):
            bl, br, tr, tl = labelled(j, r)
            if neighbour(j, tl, bl) is None and neighbour(j, bl, br) is None:
                score = (neighbour(j, br, tr) is None, min(c), r)
                if best is None or score < best[0]:
                    best = (score, j, r)
    if best is None:
        raise PolygonError(
            "the selected cells have no corner cell (they close up into a ring or a box); a layout "
            "is a strip or grid of quads with a rim"
        )
    return best[1], best[2]


def _row_by_row(pos: dict, k: int) -> tuple[np.ndarray, int]:
    """(the k cells in row-by-row order, columns) from each cell's (column, row) ``pos``; refused
    unless they fill a full grid."""
    cs = np.array([pos[j][0] for j in range(k)])
    rs = np.array([pos[j][1] for j in range(k)])
    cs, rs = cs - cs.min(), rs - rs.min()
    cols, rows = int(cs.max()) + 1, int(rs.max()) + 1
    if len(set(zip(cs.tolist(), rs.tolist()))) != k or cols * rows != k:
        raise PolygonError(
            f"the selected cells do not fill a {cols} x {rows} grid ({k} cells); select "
            "edge loops that make a full strip or grid of quads"
        )
    return np.lexsort((cs, rs)), cols
