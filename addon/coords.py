# SPDX-License-Identifier: GPL-3.0-or-later
"""Glue between the mesh and :mod:`core`: resolve the polygon, compute or reuse coordinates, store them."""
import numpy as np

from .. import core
from . import meshdata, names, selection
from .selection import UserError


class Coordinates:
    """Coordinates of one polygon on one mesh (dense per-vertex arrays ready to write)."""

    def __init__(self, corners, vertices, weights, planar, tangent, sides, fingerprint, n_verts):
        self.corners = np.asarray(corners, np.int64)
        self.vertices = np.asarray(vertices, np.int64)
        self.weights = np.asarray(weights, np.float64)
        self.planar = planar
        self.tangent = tangent
        self.sides = sides
        self.fingerprint = fingerprint
        self.n_verts = n_verts

    @property
    def n(self):
        return len(self.corners)

    def inside_mask(self):
        m = np.zeros(self.n_verts, bool)
        m[self.vertices] = True
        return m

    def dense(self, i):
        out = np.zeros(self.n_verts, np.float64)
        out[self.vertices] = self.weights[:, i]
        return out


def stored_or_error(obj):
    """The polygon stored on ``obj`` (Object Mode), or a UserError saying how to make one."""
    corners = selection.stored_polygon(obj.data)
    if corners is None:
        raise UserError(f"'{obj.name}' has no polygon yet: " + selection.HOW_TO_SELECT)
    return corners


def compute(geom, corners, planar, tangent, progress=None, exact=False, workers=1):
    res = core.surface_coordinates(geom.vertices, geom.triangles, corners, planar=planar, tangent=tangent,
                                   progress=progress, exact=exact, workers=workers)
    sides = [np.asarray(s, np.float64).reshape(-1, 3) for s in res.sides]
    return Coordinates(res.corners, res.vertices, res.weights, planar, tangent, sides,
                       geom.fingerprint(), geom.n_verts)


def state(me):
    st = me.get(names.STATE_PROP)
    if st is None or not hasattr(st, "get"):
        return None
    return st


def load(obj, geom, corners):
    """The stored coordinates, if they were computed for these corners on this very geometry."""
    me = obj.data
    st = state(me)
    if st is None or st.get("fingerprint") != geom.fingerprint() or st.get("corners") != len(corners):
        return None
    if list(st.get("corner_list", [])) != [int(c) for c in corners]:
        return None
    stored = selection.stored_polygon(me)
    if stored is None or not np.array_equal(stored, corners):
        return None
    inside = meshdata.read_attribute(me, names.INSIDE_ATTR)
    if inside is None or inside[1] != "BOOLEAN" or inside[2] != "POINT":
        return None
    vi = np.flatnonzero(inside[0].ravel())
    cols = []
    for i in range(len(corners)):
        got = meshdata.read_attribute(me, names.coord_attr(i))
        if got is None or got[1] != "FLOAT" or got[2] != "POINT":
            return None
        cols.append(got[0].ravel()[vi].astype(np.float64))
    sides = None
    flat, lens = st.get("sides"), st.get("side_lengths")
    if flat is not None and lens is not None:
        flat = np.asarray(list(flat), np.float64).reshape(-1, 3)
        sides = np.split(flat, np.cumsum(list(lens))[:-1])
    return Coordinates(corners, vi, np.stack(cols, 1), st.get("planar"), st.get("tangent"), sides,
                       geom.fingerprint(), geom.n_verts)


def ensure(obj, geom, corners, planar, tangent, progress=None):
    """Reuse the stored coordinates when valid for (corners, planar, tangent), else compute."""
    got = load(obj, geom, corners)
    if got is not None and (planar is None or got.planar == planar) and (tangent is None or got.tangent == tangent):
        return got, False
    st = state(obj.data)
    planar = planar or (st.get("planar") if st else None) or "mean_value"
    tangent = tangent or (st.get("tangent") if st else None) or "project"
    return compute(geom, corners, planar, tangent, progress), True


def write(obj, coords):
    """Store corners, coordinates, inside flags and the state on the mesh (Object Mode only)."""
    me = obj.data
    meshdata.write_point_attribute(me, names.CORNER_ATTR, "INT",
                                   selection.corner_attribute_values(coords.n_verts, coords.corners))
    for i in range(coords.n):
        meshdata.write_point_attribute(me, names.coord_attr(i), "FLOAT", coords.dense(i))
    for k, name in meshdata.coordinate_attribute_names(me):
        if k >= coords.n:
            meshdata.remove_attribute(me, name)
    meshdata.write_point_attribute(me, names.INSIDE_ATTR, "BOOLEAN", coords.inside_mask())
    st = {
        "corners": coords.n,
        "corner_list": [int(c) for c in coords.corners],
        "planar": coords.planar,
        "tangent": coords.tangent,
        "inside": int(len(coords.vertices)),
        "fingerprint": int(coords.fingerprint),
    }
    if coords.sides:
        st["sides"] = np.concatenate(coords.sides).ravel().tolist()
        st["side_lengths"] = [int(len(s)) for s in coords.sides]
    me[names.STATE_PROP] = st


def store_corners(obj, corners):
    me = obj.data
    meshdata.write_point_attribute(me, names.CORNER_ATTR, "INT",
                                   selection.corner_attribute_values(len(me.vertices), corners))
