"""Snapshots of everything of the user's that our operators must leave alone (runs inside the worker).

``user_data()`` records vertex positions, every attribute with its domain, type and values, UV maps and
the active / render one, colour attributes and the active / default one, materials and their slots
(with links), images, objects (type, data, parent, transform, selectability), curves, ID properties,
the mode and selection. Two snapshots compare equal when nothing changed.
"""

import hashlib
import os
import sys
import tempfile

import bpy
import numpy as np
import sc_blender as B


def _h(arr):
    return hashlib.blake2b(np.ascontiguousarray(arr).tobytes(), digest_size=10).hexdigest()


def _attr_values(a):
    w = {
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
        "FLOAT4X4": 16,
        "STRING": 0,
    }.get(a.data_type, 0)
    if w == 0:
        return None
    key = {"FLOAT_VECTOR": "vector", "FLOAT_COLOR": "color", "BYTE_COLOR": "color", "FLOAT2": "vector"}.get(
        a.data_type, "value"
    )
    dt = {"INT": np.int32, "BOOLEAN": bool, "INT8": np.int32, "INT32_2D": np.int32}.get(
        a.data_type, np.float32
    )
    buf = np.empty(len(a.data) * w, dt)
    try:
        a.data.foreach_get(key, buf)
    except (TypeError, AttributeError, RuntimeError):
        return None
    return _h(buf)


def _props(idb):
    return sorted(idb.keys())


def _node_tree(mat):
    nt = mat.node_tree
    if nt is None:
        return None
    nodes = sorted((n.name, n.bl_idname) for n in nt.nodes)
    links = sorted(
        (l.from_node.name, l.from_socket.identifier, l.to_node.name, l.to_socket.identifier) for l in nt.links
    )
    return nodes, links


def user_data(ignore=None, internal=True):
    """Snapshot of the blend data; ``ignore(kind, name)`` may drop items we are allowed to create;
    ``internal=False`` leaves out Blender's internal layers (".select_vert"...: selection a test makes)."""
    ignore = ignore or (lambda kind, name: False)
    if not internal:
        user_ignore = ignore
        ignore = lambda kind, name: (kind == "attribute" and name.startswith(".")) or user_ignore(kind, name)  # noqa: E731
    ctx = bpy.context
    snap = {
        "mode": ctx.mode,
        "active": ctx.view_layer.objects.active.name if ctx.view_layer.objects.active else None,
        "selected": sorted(o.name for o in ctx.selected_objects),
    }
    ob = ctx.active_object
    if ob is not None and ob.mode == "EDIT":
        ob.update_from_editmode()
    snap["objects"] = {
        o.name: dict(
            type=o.type,
            data=o.data.name if o.data else None,
            parent=o.parent.name if o.parent else None,
            matrix=np.round(np.array(o.matrix_world), 6).tolist(),
            hide_select=o.hide_select,
            slots=[(s.link, s.material.name if s.material else None) for s in o.material_slots],
            props=_props(o),
        )
        for o in bpy.data.objects
        if not ignore("object", o.name)
    }
    meshes = {}
    for me in bpy.data.meshes:
        if ignore("mesh", me.name):
            continue
        co = np.empty(len(me.vertices) * 3, np.float32)
        me.vertices.foreach_get("co", co)
        lv = np.empty(len(me.loops), np.int32)
        me.loops.foreach_get("vertex_index", lv)
        attrs = {
            a.name: (a.domain, a.data_type, _attr_values(a))
            for a in me.attributes
            if not ignore("attribute", a.name)
        }
        uv_active = me.uv_layers.active.name if me.uv_layers.active else None
        ca = me.color_attributes
        meshes[me.name] = dict(
            co=_h(co),
            loops=_h(lv),
            n=(len(me.vertices), len(me.edges), len(me.polygons)),
            attrs=attrs,
            uv=[u.name for u in me.uv_layers if not ignore("attribute", u.name)],
            uv_active=None if uv_active and ignore("attribute", uv_active) else uv_active,
            uv_render=[u.name for u in me.uv_layers if u.active_render],
            color_active=ca.active_color.name if ca.active_color else None,
            color_names=[getattr(ca, p, None) for p in ("active_color_name", "default_color_name")],
            materials=[m.name if m else None for m in me.materials],
            shape_keys=None
            if me.shape_keys is None
            else [
                (k.name, _h(np.array([p.co[:] for p in k.data], np.float32)))
                for k in me.shape_keys.key_blocks
            ],
            props={
                k: (
                    v.to_dict()
                    if hasattr(v, "to_dict")
                    else (list(v) if hasattr(v, "__len__") and not isinstance(v, str) else v)
                )
                for k, v in me.items()
                if not ignore("prop", k)
            },
        )
    snap["meshes"] = meshes
    snap["materials"] = {
        m.name: dict(node_tree=_node_tree(m), color=tuple(np.round(m.diffuse_color, 6)), props=_props(m))
        for m in bpy.data.materials
        if not ignore("material", m.name)
    }
    snap["images"] = {
        i.name: dict(size=tuple(i.size), source=i.source, filepath=i.filepath)
        for i in bpy.data.images
        if not ignore("image", i.name)
    }
    snap["curves"] = sorted(c.name for c in bpy.data.curves if not ignore("curve", c.name))
    return snap


def diff(a, b, path=""):
    """Human-readable differences between two snapshots ([] when equal)."""
    out = []
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b), key=str):
            if k not in a:
                out.append(f"{path}/{k}: added {b[k]!r}"[:300])
            elif k not in b:
                out.append(f"{path}/{k}: removed {a[k]!r}"[:300])
            else:
                out += diff(a[k], b[k], f"{path}/{k}")
    elif a != b:
        out.append(f"{path}: {a!r} -> {b!r}"[:300])
    return out


def assert_same(before, after):
    d = diff(before, after)
    assert not d, "the user's data changed:\n  " + "\n  ".join(d)


def capture_reports(fn):
    """Call ``fn`` and return (its result or the exception, text Blender printed: the operator reports)."""
    sys.stdout.flush()
    sys.stderr.flush()
    fd, path = tempfile.mkstemp()
    saved = os.dup(1)
    os.dup2(fd, 1)
    try:
        try:
            res = fn()
        except Exception as ex:  # noqa: BLE001 - returned to the caller
            res = ex
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
        os.close(fd)
    with open(path) as fh:
        text = fh.read()
    os.remove(path)
    return res, text


def quad(ob, r=0.6):
    return [B.nearest_vertex(ob, p) for p in ((-r, -r, 0), (r, -r, 0), (r, r, 0), (-r, r, 0))]
