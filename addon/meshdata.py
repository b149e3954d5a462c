# SPDX-License-Identifier: GPL-3.0-or-later
"""Moving mesh data between Blender and NumPy (``foreach_get`` / ``foreach_set`` only)."""

import contextlib
import hashlib

import bpy
import numpy as np

from . import names
from .errors import UserError

VALUE_KEY = {
    "FLOAT": "value",
    "INT": "value",
    "BOOLEAN": "value",
    "INT8": "value",
    "FLOAT_VECTOR": "vector",
    "FLOAT_COLOR": "color",
    "BYTE_COLOR": "color",
    "FLOAT2": "vector",
    "INT32_2D": "value",
    "QUATERNION": "value",
}
WIDTH = {
    "FLOAT": 1,
    "INT": 1,
    "BOOLEAN": 1,
    "INT8": 1,
    "FLOAT_VECTOR": 3,
    "FLOAT_COLOR": 4,
    "BYTE_COLOR": 4,
    "FLOAT2": 2,
    "INT32_2D": 2,
    "QUATERNION": 4,
}
NP_DTYPE = {"INT": np.int32, "INT8": np.int32, "BOOLEAN": bool, "INT32_2D": np.int32}


@contextlib.contextmanager
def object_mode(obj):
    """Mesh attributes can only be written outside Edit Mode: leave it for the writes, then return."""
    was_edit = obj.mode == "EDIT"
    if was_edit:
        bpy.ops.object.mode_set(mode="OBJECT")
    try:
        yield
    finally:
        if was_edit:
            bpy.ops.object.mode_set(mode="EDIT")


class Geometry:
    """World-space vertices and loop triangles of a mesh object as the viewport shows it, read once.

    Shape keys and deforming modifiers are applied (the evaluated mesh: what the user sees). Modifiers
    that add or remove geometry are refused: coordinates live on the mesh's own vertices, so the shape
    seen must have exactly the mesh's topology.
    ``base``: the mesh's own vertex positions instead, without shape keys and modifiers.
    ``corner_verts`` (L,) int32: the mesh's face corners' vertices (read with the rest).
    """

    def __init__(self, obj, depsgraph=None, base=False):
        me = obj.data
        self.obj = obj
        self.n_verts = len(me.vertices)
        base_loops = loop_vertices(me)
        src, ev = me, None
        if not base and _shows_other_shape(obj):
            deps = depsgraph if depsgraph is not None else bpy.context.evaluated_depsgraph_get()
            ev = obj.evaluated_get(deps)
            src = ev.to_mesh()
        try:
            if src is not me and (
                len(src.vertices) != self.n_verts
                or len(src.loops) != len(base_loops)
                or not np.array_equal(loop_vertices(src), base_loops)
            ):
                mods = [m.name for m in obj.modifiers if m.show_viewport]
                raise TopologyError(
                    f"Apply or turn off the modifiers of '{obj.name}' that add or remove geometry "
                    f"({', '.join(repr(m) for m in mods) or 'modifiers'}): the viewport shows "
                    f"{len(src.vertices)} vertices, the mesh has {self.n_verts}"
                )
            co = np.empty(self.n_verts * 3, np.float32)
            src.vertices.foreach_get("co", co)
            self.local = co.reshape(-1, 3).astype(np.float64)
            src.calc_loop_triangles()
            tris = np.empty(len(src.loop_triangles) * 3, np.int32)
            src.loop_triangles.foreach_get("vertices", tris)
            self.triangles = tris.reshape(-1, 3).astype(np.int64)
        finally:
            if ev is not None:
                ev.to_mesh_clear()
        self.evaluated = src is not me
        m = np.array(obj.matrix_world, dtype=np.float64)
        self.vertices = self.local @ m[:3, :3].T + m[:3, 3]
        self.corner_verts = base_loops
        self._edges = None
        self._face_starts = None
        self._fingerprint = None
        self._size = None

    @property
    def edges(self):
        if self._edges is None:
            me = self.obj.data
            e = np.empty(len(me.edges) * 2, np.int32)
            a = me.attributes.get(".edge_verts")  # as loop_vertices: the fast path of the same array
            if a is not None and a.data_type == "INT32_2D" and len(a.data) * 2 == len(e):
                a.data.foreach_get("value", e)
            else:
                me.edges.foreach_get("vertices", e)
            self._edges = e.reshape(-1, 2).astype(np.int64)
        return self._edges

    @property
    def face_starts(self):
        """(P,) int64 each face's first corner, read from the mesh when first asked for (per face: slow
        on a large mesh, so kept with the geometry)."""
        if self._face_starts is None:
            me = self.obj.data
            start = np.empty(len(me.polygons), np.int32)
            me.polygons.foreach_get("loop_start", start)
            self._face_starts = start.astype(np.int64)
        return self._face_starts

    def fingerprint(self) -> str:
        """Checksum (hex) of the world-space geometry and connectivity (detects edits since a compute)."""
        if self._fingerprint is None:
            h = hashlib.blake2b(digest_size=12)
            h.update(np.ascontiguousarray(self.vertices, np.float32).tobytes())
            h.update(np.ascontiguousarray(self.triangles, np.int32).tobytes())
            self._fingerprint = h.hexdigest()
        return self._fingerprint

    def size(self) -> float:
        """The bounding box's diagonal (world units; 1 for no vertices), computed once."""
        if self._size is None:
            box = self.vertices.max(0) - self.vertices.min(0) if self.n_verts else np.zeros(3)
            self._size = float(np.linalg.norm(box)) or 1.0
        return self._size


class TopologyError(UserError):
    """The viewport shows a mesh with other topology than the object's own (generative modifiers)."""


def _shows_other_shape(obj) -> bool:
    """Whether the viewport shape can differ from the mesh's vertex positions (shape keys, modifiers)."""
    me = obj.data
    return bool(me.shape_keys is not None or any(m.show_viewport for m in obj.modifiers))


def checksum(*arrays) -> str:
    h = hashlib.blake2b(digest_size=12)
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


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


def positions(me) -> np.ndarray:
    """(M * 3,) float32 the mesh's own vertex positions, flat (local space), in one bulk copy of the
    position attribute where the build has it (the same bytes as ``vertices.foreach_get("co")``)."""
    co = np.empty(len(me.vertices) * 3, np.float32)
    a = me.attributes.get("position")
    if (
        a is not None
        and a.data_type == "FLOAT_VECTOR"
        and a.domain == "POINT"
        and len(a.data) == len(me.vertices)
    ):
        a.data.foreach_get("vector", co)
    else:
        me.vertices.foreach_get("co", co)
    return co


def loop_vertices(me) -> np.ndarray:
    lv = np.empty(len(me.loops), np.int32)
    # the ".corner_vert" attribute is the same array as MeshLoop.vertex_index, read in one bulk copy
    # instead of per-loop RNA access; fall back where a build does not expose it
    a = me.attributes.get(".corner_vert")
    if a is not None and a.data_type == "INT" and a.domain == "CORNER" and len(a.data) == len(lv):
        a.data.foreach_get("value", lv)
        return lv
    me.loops.foreach_get("vertex_index", lv)
    return lv


def coordinate_attribute_names(me):
    out = []
    for a in me.attributes:
        m = names.COORD_RE.match(a.name)
        if m:
            out.append((int(m.group(1)), a.name))
    return sorted(out)
