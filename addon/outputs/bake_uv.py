# SPDX-License-Identifier: GPL-3.0-or-later
"""Whether a UV map can carry a bake: its islands inside the unit square, none lying on another.

Pure NumPy (no ``bpy``): the UV triangles are rasterised at texel centres of a coarse grid and every
texel centre covered by more than one triangle counts as an overlap (mirrored or stacked islands, which
a bake would write twice, one over the other). Shared edges never count: a texel centre is inside a
triangle only strictly, with a small inward tolerance.
"""

import numpy as np

GRID = 256  # texels per side of the test grid
MAX_TESTS = 4_000_000  # (texel, triangle) pairs per pass: memory stays bounded on big meshes
INSIDE_EPS = 1e-6  # barycentric tolerance (inward): a texel centre on a shared edge is in neither triangle


def coverage(uv_tris: np.ndarray, grid: int = GRID) -> np.ndarray:
    """How many UV triangles cover each texel centre of a ``grid`` x ``grid`` raster of the unit square.

    ``uv_tris``: (T, 3, 2) float, the triangles' UV corners. Returns (grid, grid) int32, row = V."""
    tris = np.asarray(uv_tris, np.float64).reshape(-1, 3, 2)
    count = np.zeros(grid * grid, np.int32)
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])
    keep = np.abs(det) > 1e-14  # a degenerate UV triangle covers no area
    tris, a, det = tris[keep], a[keep], det[keep]
    lo = np.clip(np.floor(tris.min(axis=1) * grid - 0.5), 0, grid - 1).astype(np.int64)
    hi = np.clip(np.ceil(tris.max(axis=1) * grid - 0.5), 0, grid - 1).astype(np.int64)
    wx, wy = hi[:, 0] - lo[:, 0] + 1, hi[:, 1] - lo[:, 1] + 1
    sizes = wx * wy
    start = 0
    while start < len(tris):
        # a batch of triangles whose boxes hold at most MAX_TESTS texels (at least one triangle)
        stop = start + max(1, int(np.searchsorted(np.cumsum(sizes[start:]), MAX_TESTS)))
        idx = np.repeat(np.arange(start, stop), sizes[start:stop])
        first = np.repeat(np.cumsum(sizes[start:stop]) - sizes[start:stop], sizes[start:stop])
        k = np.arange(len(idx)) - first
        ix = lo[idx, 0] + k % wx[idx]
        iy = lo[idx, 1] + k // wx[idx]
        px, py = (ix + 0.5) / grid, (iy + 0.5) / grid
        t = tris[idx]
        d = det[idx]
        # barycentric coordinates of the texel centre (sign-normalised by the triangle's orientation)
        l1 = ((px - a[idx, 0]) * (t[:, 2, 1] - a[idx, 1]) - (t[:, 2, 0] - a[idx, 0]) * (py - a[idx, 1])) / d
        l2 = ((t[:, 1, 0] - a[idx, 0]) * (py - a[idx, 1]) - (px - a[idx, 0]) * (t[:, 1, 1] - a[idx, 1])) / d
        inside = (l1 > INSIDE_EPS) & (l2 > INSIDE_EPS) & (1.0 - l1 - l2 > INSIDE_EPS)
        np.add.at(count, iy[inside] * grid + ix[inside], 1)
        start = stop
    return count.reshape(grid, grid)


def problem(uv_tris: np.ndarray, grid: int = GRID, tolerance: float = 0.002) -> str:
    """Why a UV map cannot carry a bake ('' when it can): no area, islands outside the unit square, or
    overlapping islands (more than ``tolerance`` of the covered texels covered twice).

    ``uv_tris``: (T, 3, 2) float UV corners of the mesh's triangles."""
    tris = np.asarray(uv_tris, np.float64).reshape(-1, 3, 2)
    if len(tris) == 0 or not np.isfinite(tris).all():
        return "it has no finite UV coordinates"
    area = 0.5 * np.abs(
        (tris[:, 1, 0] - tris[:, 0, 0]) * (tris[:, 2, 1] - tris[:, 0, 1])
        - (tris[:, 2, 0] - tris[:, 0, 0]) * (tris[:, 1, 1] - tris[:, 0, 1])
    )
    total = float(area.sum())
    if total < 1e-9:
        return "its faces have no area in UV space"
    out = (tris.min(axis=(1, 2)) < -1e-6) | (tris.max(axis=(1, 2)) > 1 + 1e-6)
    if area[out].sum() > tolerance * total:
        return "some islands lie outside the 0..1 UV square"
    cov = coverage(tris, grid)
    covered = np.count_nonzero(cov)
    if covered and np.count_nonzero(cov > 1) > tolerance * covered:
        return "some of its islands overlap"
    return ""
