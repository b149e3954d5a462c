# SPDX-License-Identifier: GPL-3.0-or-later
"""A placed decal's write as arrays computed from its geometry alone, without Blender data.

Place Decal's writers compute, from the mesh, arrays over all of it: the decal UVs per vertex, the UV
map per face corner (a material layer), the faces under the decal and the mesh's checksum (a mesh
decal). On a large mesh that, not the copy into the mesh, is most of a write. :func:`prepare`
computes the same arrays from a :class:`..meshdata.Geometry` read before, so that a background job
can (a live decal's exact update); the writers take them as ``ready`` and only copy them in.
"""

from dataclasses import dataclass

import numpy as np

from .. import meshdata
from ..errors import UserError
from . import decal_edge, mesh_decal, uv_map


@dataclass
class ReadyArrays:
    """What Place Decal's writers would compute from the mesh for one placed decal: ``uv`` (V, 2)
    float64 and ``has_uv`` (V,) bool per vertex (:func:`.decal_edge.decal_uvs`); for a material layer
    ``corner_uv`` (L, 2) float32, the UV map per face corner; for a mesh decal ``mesh``, its
    :func:`.mesh_decal.decal_arrays`, and ``checksum``, the mesh's :func:`.mesh_decal.mesh_checksum`
    (None: computed when written). None where the output has none. ``seen``: what a preview of a
    material layer starts from (:func:`.decal_preview.keep_written`): its face corners with decal UVs
    (K,), and the world positions (N, 3) and UVs (N, 2) of its inside vertices."""

    uv: np.ndarray
    has_uv: np.ndarray
    corner_uv: np.ndarray | None = None
    mesh: tuple | None = None
    checksum: str | None = None
    seen: tuple | None = None


def prepare(geom, res, flip: bool, as_mesh: bool, matrix) -> ReadyArrays:
    """The arrays of decal ``res`` (core's coordinates, outer ring included) on ``geom`` (its edges,
    and for a mesh decal (``as_mesh``) its faces' first corners, read on the main thread before), the
    target's world matrix ``matrix`` (4, 4). No bpy: runs in a job's thread. Raises UserError as the
    mesh decal's build does when the decal covers no whole face."""
    uv, has_uv = decal_edge.decal_uvs(
        geom.n_verts, geom.edges, res.vertices, res.weights, res.ring.vertices, res.ring.weights, flip=flip
    )
    if not as_mesh:
        corner_uv = uv_map.per_corner(uv, geom.corner_verts)
        idx = np.unique(np.asarray(res.vertices, np.int64))
        inside = (geom.vertices[idx], np.asarray(uv, np.float32)[idx].astype(np.float64))
        seen = (np.flatnonzero(has_uv[geom.corner_verts]), inside)
        return ReadyArrays(uv, has_uv, corner_uv=corner_uv, seen=seen)
    inside = np.zeros(geom.n_verts, bool)
    inside[res.vertices] = True
    faces = (geom.face_starts, geom.corner_verts)
    data = mesh_decal.decal_arrays(geom.vertices, geom.triangles, matrix, faces, uv, has_uv, inside)
    if data is None:
        raise UserError(mesh_decal.NO_WHOLE_FACE)
    # the mesh's own positions and corners, as the checksum reads them (a shape the viewport changes
    # is not the mesh's own: computed when written)
    checksum = None if geom.evaluated else meshdata.checksum(geom.local.astype(np.float32), geom.corner_verts)
    return ReadyArrays(uv, has_uv, mesh=data, checksum=checksum)
