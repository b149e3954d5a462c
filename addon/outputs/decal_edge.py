# SPDX-License-Identifier: GPL-3.0-or-later
"""Decal UVs up to the pixel-sharp edge: per-vertex texture coordinates on the
polygon's inside and on the ring of vertices just outside it (``core``'s ``outer_ring``), so they
continue across the sides inside the faces that straddle them; the decal material clips per pixel at
the target polygon (:func:`materials.polygon_clip`) and shows the decal only on faces whose vertices
all carry decal UVs (the BOOLEAN point attribute ``surface_coord_decal_uv`` this writes beside the UV
map)."""

import numpy as np

from ... import core
from .uv_map import spread_neighbours


def decal_uvs(
    n_verts, edges, vertices, weights, ring_vertices, ring_weights, rotation=0.0, flip=False, scale=1.0
):
    """(uv (M, 2), has_uv (M,) bool): ``core.decal_uv`` on the inside rows ``vertices`` / ``weights`` and
    the ring's; the vertices next to those get their neighbours' mean (tidy in the UV editor; the
    material does not show them)."""
    rv = np.zeros(0, np.int64) if ring_vertices is None else np.asarray(ring_vertices, np.int64)
    n = np.shape(weights)[1]
    rw = np.zeros((0, n)) if ring_weights is None else np.asarray(ring_weights, np.float64).reshape(-1, n)
    v = np.r_[np.asarray(vertices, np.int64), rv]
    w = np.concatenate([np.asarray(weights, np.float64).reshape(-1, n), rw])
    uv = np.full((n_verts, 2), -1.0)
    if len(v):
        uv[v] = core.decal_uv(w, None, rotation=rotation, flip=flip, scale=scale)
    has = np.zeros(n_verts, bool)
    has[v] = True
    return spread_neighbours(uv, has, edges), has
