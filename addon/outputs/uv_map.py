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


def write_owned_uv(me, name: str, uv: np.ndarray, set_active: bool, *also: str) -> list:
    """Write the per-vertex texture coordinates ``uv`` (V, 2) as the UV map ``name`` of ``me`` (claimed
    before), recording it and the layers ``also`` written with it as ours; make it the active UV map
    when ``set_active``. Returns the notes for the operator's report."""
    ownership.record(me, name, *also)
    # gathered per face corner in the layer's own precision (a large mesh has several corners per vertex)
    layer = meshdata.write_uv_map(me, name, np.asarray(uv, np.float32)[meshdata.loop_vertices(me)])
    if not set_active:
        return []
    prev = ownership.activate_uv(me, layer)
    if prev and prev != name:
        return [f"'{name}' is now the active UV map (was '{prev}'; Clear gives it back)"]
    return []
