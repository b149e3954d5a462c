# SPDX-License-Identifier: GPL-3.0-or-later
"""Moving mesh data between Blender and NumPy (``foreach_get`` / ``foreach_set`` only)."""
import zlib

import numpy as np

from . import names

VALUE_KEY = {
    "FLOAT": "value", "INT": "value", "BOOLEAN": "value", "INT8": "value",
    "FLOAT_VECTOR": "vector", "FLOAT_COLOR": "color", "BYTE_COLOR": "color",
    "FLOAT2": "vector", "INT32_2D": "value", "QUATERNION": "value",
}
WIDTH = {
    "FLOAT": 1, "INT": 1, "BOOLEAN": 1, "INT8": 1, "FLOAT_VECTOR": 3, "FLOAT_COLOR": 4,
    "BYTE_COLOR": 4, "FLOAT2": 2, "INT32_2D": 2, "QUATERNION": 4,
}
NP_DTYPE = {"INT": np.int32, "INT8": np.int32, "BOOLEAN": bool, "INT32_2D": np.int32}


class Geometry:
    """World-space vertices and loop triangles of a mesh object, read once."""

    def __init__(self, obj):
        me = obj.data
        self.obj = obj
        self.n_verts = len(me.vertices)
        co = np.empty(self.n_verts * 3, np.float32)
        me.vertices.foreach_get("co", co)
        m = np.array(obj.matrix_world, dtype=np.float64)
        self.local = co.reshape(-1, 3).astype(np.float64)
        self.vertices = self.local @ m[:3, :3].T + m[:3, 3]
        me.calc_loop_triangles()
        tris = np.empty(len(me.loop_triangles) * 3, np.int32)
        me.loop_triangles.foreach_get("vertices", tris)
        self.triangles = tris.reshape(-1, 3).astype(np.int64)
        self._edges = None

    @property
    def edges(self):
        if self._edges is None:
            me = self.obj.data
            e = np.empty(len(me.edges) * 2, np.int32)
            me.edges.foreach_get("vertices", e)
            self._edges = e.reshape(-1, 2).astype(np.int64)
        return self._edges

    def fingerprint(self) -> int:
        """Checksum of the world-space geometry and connectivity (detects edits since a compute)."""
        h = zlib.crc32(np.ascontiguousarray(self.vertices, np.float32).tobytes())
        h = zlib.crc32(np.ascontiguousarray(self.triangles, np.int32).tobytes(), h)
        return h & 0x7FFFFFFF

    def size(self) -> float:
        if self.n_verts == 0:
            return 1.0
        return float(np.linalg.norm(self.vertices.max(0) - self.vertices.min(0))) or 1.0


def vertex_flags(me, key: str, collection: str = "vertices") -> np.ndarray:
    coll = getattr(me, collection)
    a = np.empty(len(coll), bool)
    coll.foreach_get(key, a)
    return a


def read_attribute(me, name: str):
    """(values (len, width) float64 or int, data_type, domain) of an attribute, or None."""
    a = me.attributes.get(name)
    if a is None:
        return None
    dt = a.data_type
    if dt not in VALUE_KEY:
        return None
    w = WIDTH[dt]
    buf = np.empty(len(a.data) * w, NP_DTYPE.get(dt, np.float32))
    a.data.foreach_get(VALUE_KEY[dt], buf)
    return buf.reshape(-1, w), dt, a.domain


def point_values(me, name: str):
    """Attribute ``name`` as per-vertex values (len(vertices), width) float64 + its data type.

    Face-corner attributes are averaged over each vertex's corners; other domains are refused.
    """
    got = read_attribute(me, name)
    if got is None:
        return None
    vals, dt, domain = got
    vals = vals.astype(np.float64)
    if domain == "POINT":
        return vals, dt
    if domain == "CORNER":
        lv = np.empty(len(me.loops), np.int32)
        me.loops.foreach_get("vertex_index", lv)
        out = np.zeros((len(me.vertices), vals.shape[1]))
        cnt = np.zeros(len(me.vertices))
        np.add.at(out, lv, vals)
        np.add.at(cnt, lv, 1.0)
        out /= np.maximum(cnt, 1.0)[:, None]
        return out, dt
    return None


def write_point_attribute(me, name: str, data_type: str, values) -> None:
    """Create (or replace, if its type or domain differs) POINT attribute ``name`` and fill it."""
    a = me.attributes.get(name)
    if a is not None and (a.data_type != data_type or a.domain != "POINT"):
        me.attributes.remove(a)
        a = None
    if a is None:
        if data_type in ("FLOAT_COLOR", "BYTE_COLOR"):
            a = me.color_attributes.new(name, data_type, "POINT")
        else:
            a = me.attributes.new(name, data_type, "POINT")
    arr = np.ascontiguousarray(values, NP_DTYPE.get(data_type, np.float32)).ravel()
    a = me.attributes[name]
    a.data.foreach_set(VALUE_KEY[data_type], arr)


def write_uv_map(me, name: str, uv_per_loop: np.ndarray):
    uv = me.uv_layers.get(name)
    if uv is None:
        uv = me.uv_layers.new(name=name, do_init=False)
    uv = me.uv_layers[name]
    uv.uv.foreach_set("vector", np.ascontiguousarray(uv_per_loop, np.float32).ravel())
    return uv


def loop_vertices(me) -> np.ndarray:
    lv = np.empty(len(me.loops), np.int32)
    me.loops.foreach_get("vertex_index", lv)
    return lv


def remove_attribute(me, name: str) -> bool:
    a = me.attributes.get(name)
    if a is None:
        return False
    me.attributes.remove(a)
    return True


def coordinate_attribute_names(me):
    out = []
    for a in me.attributes:
        m = names.COORD_RE.match(a.name)
        if m:
            out.append((int(m.group(1)), a.name))
    return sorted(out)
