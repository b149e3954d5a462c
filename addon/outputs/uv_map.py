# SPDX-License-Identifier: GPL-3.0-or-later
"""The UV maps the add-on owns (decals, the seamless layout): one writer for all of them.

A caller claims the map's name first (``ownership.claim``, before anything is computed, so a user's
layer of that name is refused with nothing written), then writes it here in Object Mode.
"""

import numpy as np

from .. import meshdata, ownership


def spread_neighbours(uv, known, edges):
    """Give unknown vertices next to known ones the mean UV of those neighbors (smooth decal border)."""
    e = edges[known[edges[:, 0]] != known[edges[:, 1]]]
    if len(e) == 0:
        return uv
    src = np.where(known[e[:, 0]], e[:, 0], e[:, 1])
    dst = np.where(known[e[:, 0]], e[:, 1], e[:, 0])
    acc = np.zeros_like(uv)
    cnt = np.zeros(len(uv))
    np.add.at(acc, dst, uv[src])
    np.add.at(cnt, dst, 1.0)
    hit = cnt > 0
    uv = uv.copy()
    uv[hit] = acc[hit] / cnt[hit, None]
    return uv


def per_corner(uv: np.ndarray, corner_verts: np.ndarray) -> np.ndarray:
    """(L, 2) float32 the per-vertex texture coordinates ``uv`` (V, 2) at each face corner, whose
    vertices are ``corner_verts`` (L,): what a UV map holds, in its own precision."""
    return np.asarray(uv, np.float32)[corner_verts]


def write_owned_uv(me, name: str, uv: np.ndarray, set_active: bool, *also: str, corner_uv=None) -> list:
    """Write the per-vertex texture coordinates ``uv`` (V, 2) as the UV map ``name`` of ``me`` (claimed
    before), recording it and the layers ``also`` written with it as ours; make it the active UV map
    when ``set_active``. ``corner_uv``: :func:`per_corner` of ``uv`` computed beforehand, or None.
    Returns the notes for the operator's report."""
    ownership.record(me, name, *also)
    # gathered per face corner in the layer's own precision (a large mesh has several corners per vertex)
    if corner_uv is None:
        corner_uv = per_corner(uv, meshdata.loop_vertices(me))
    layer = meshdata.write_uv_map(me, name, corner_uv)
    if not set_active:
        return []
    prev = ownership.activate_uv(me, layer)
    if prev and prev != name:
        return [f"'{name}' is now the active UV map (was '{prev}'; Clear gives it back)"]
    return []
