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
from typing import Callable, Sequence

import numpy as np

from .errors import PolygonError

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
                        f"vertex {v} is a corner of polygons {j0} and {j} but lands on different cell corners "
                        f"({uv0.tolist()} and {targets[j, i].tolist()}): list each quad's corners in the order "
                        "bottom-left, bottom-right, top-right, top-left of its cell, cells row by row")
            else:
                seen[v] = (j, targets[j, i])


def layout_uv(vertices, faces, polygons: Sequence[Sequence[int]], columns: int, planar: str = "mean_value",
              tangent: str = "project", progress: Callable[[float], None] | None = None,
              workers: int | None = None) -> LayoutUV:
    """One UV map for a layout of quads sharing sides.

    vertices (M, 3); faces (T, 3) or polygons; ``polygons`` (k, 4) corner vertex indices, quad j in
    cell (j mod columns, j div columns), corners in the order bottom-left, bottom-right, top-right,
    top-left of the cell. Each quad's coordinates are :func:`~core.surface_coordinates`; a vertex's UV
    is sum_i b_i(p) t_i with t its quad's cell corners. Raises PolygonError for an inconsistent layout.
    """
    from .coordinates import surface_coordinates
    polys = np.asarray(polygons, dtype=np.int64)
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
        res = surface_coordinates(vertices, faces, quad, planar=planar, tangent=tangent, progress=sub,
                                  workers=workers)
        results.append(res)
        here = res.weights @ targets[j]
        seen = owner[res.vertices] >= 0
        if seen.any():
            jump = max(jump, float(np.max(np.abs(uv[res.vertices[seen]] - here[seen]))) / size)
        fresh = res.vertices[~seen]
        uv[fresh] = here[~seen]
        owner[fresh] = j
    return LayoutUV(uv, owner, layout_cells(len(polys), columns), size, targets, results, jump)
