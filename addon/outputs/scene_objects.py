# SPDX-License-Identifier: GPL-3.0-or-later
"""Helper objects the add-on adds to the scene: geodesic sides and correspondence markers.

Each is tagged with an ID property so re-running replaces it and never touches the user's objects.
"""

import bpy
import numpy as np

from .. import names, ownership

SIDES_KIND = "sides"
MARKERS_KIND = "markers"


def _helper_name(owner, kind):
    return f"{owner.name}{names.HELPER_SUFFIX}{kind}"


def _is(ref, obj):
    """``ref`` (an ID pointer, or a name in files from before pointers) designates ``obj``."""
    if isinstance(ref, bpy.types.ID):
        return ref == obj
    return isinstance(ref, str) and ref == obj.name


def find_helpers(owner, kind, partners=False):
    """Helpers of ``kind`` tied to ``owner`` (by ID pointer: renaming the owner keeps them tied; None:
    of every object); with ``partners``, also the other half of a marker pair whose partner is ``owner``."""
    out = []
    for o in bpy.data.objects:
        if o.get(names.HELPER_PROP) != kind:
            continue
        if (
            owner is None
            or _is(o.get(names.OWNER_PROP), owner)
            or (partners and _is(o.get(names.PARTNER_PROP), owner))
        ):
            out.append(o)
    return out


def in_scene(obj) -> bool:
    """Whether ``obj`` is still in a collection. A deleted object the pointer of a helper refers to is
    kept by Blender in the file (the pointer is a user), but it is in no collection any more."""
    return bool(obj.users_collection)


def orphans():
    """Helpers of any kind whose object is gone (deleted: in no collection, the pointer empty, or a name
    no object has)."""
    out = []
    for o in bpy.data.objects:
        if o.get(names.HELPER_PROP) is None:
            continue
        ref = o.get(names.OWNER_PROP)
        if isinstance(ref, str) and ref in bpy.data.objects:
            ref = bpy.data.objects[ref]
        if isinstance(ref, bpy.types.Object) and in_scene(ref):
            continue
        out.append(o)
    return out


def remove_orphans():
    """Delete the helpers whose object was deleted (see :func:`orphans`); returns their names."""
    return _remove_objects(orphans())


def remove_helpers(owner, kind, partners=False):
    """Delete ``owner``'s helpers of ``kind`` with their data and our materials; returns their names."""
    return _remove_objects(find_helpers(owner, kind, partners))


def _remove_objects(objs):
    removed = []
    for o in objs:
        data = o.data
        mats = list(getattr(data, "materials", []) or [])
        removed.append(o.name)
        bpy.data.objects.remove(o, do_unlink=True)
        if data is not None and data.users == 0:
            if isinstance(data, bpy.types.Curve):
                bpy.data.curves.remove(data)
            elif isinstance(data, bpy.types.Mesh):
                bpy.data.meshes.remove(data)
        for m in mats:
            if m is not None and ownership.created_by_us(m) and m.users == 0:
                bpy.data.materials.remove(m)
    return removed


def link_helper(context, obj, owner, partner=None):
    colls = owner.users_collection or (context.scene.collection,)
    colls[0].objects.link(obj)
    obj[names.OWNER_PROP] = owner
    if partner is not None:
        obj[names.PARTNER_PROP] = partner
    # follow the owner: geometry is in world space, so parent with the inverse of its matrix
    obj.parent = owner
    obj.matrix_parent_inverse = owner.matrix_world.inverted()


def _material(name, rgba):
    mat = bpy.data.materials.get(name)
    if mat is None or not ownership.created_by_us(mat):  # never recolour a user's material
        mat = bpy.data.materials.new(name)
        ownership.tag_created(mat)
    mat.diffuse_color = rgba
    try:
        bsdf = mat.node_tree.nodes.get("Principled BSDF") if mat.node_tree else None
        if bsdf is not None:
            bsdf.inputs["Base Color"].default_value = rgba
    except (AttributeError, KeyError):
        pass
    return mat


def draw_sides(context, owner, sides, radius):
    """A poly-curve object with one spline per geodesic side (world-space points)."""
    remove_helpers(owner, SIDES_KIND)
    cu = bpy.data.curves.new(_helper_name(owner, SIDES_KIND), "CURVE")
    cu.dimensions = "3D"
    cu.bevel_depth = radius
    cu.bevel_resolution = 2
    for pts in sides:
        pts = np.asarray(pts, np.float64).reshape(-1, 3)
        if len(pts) < 2:
            continue
        sp = cu.splines.new("POLY")
        sp.points.add(len(pts) - 1)
        co = np.ones((len(pts), 4), np.float32)
        co[:, :3] = pts
        sp.points.foreach_set("co", co.ravel())
    cu.materials.append(_material(names.SIDES_MATERIAL, (0.02, 0.02, 0.02, 1.0)))
    ob = bpy.data.objects.new(_helper_name(owner, SIDES_KIND), cu)
    ob[names.HELPER_PROP] = SIDES_KIND
    link_helper(context, ob, owner)
    return ob


def _icosphere():
    t = (1.0 + 5**0.5) / 2
    v = np.array(
        [
            (-1, t, 0),
            (1, t, 0),
            (-1, -t, 0),
            (1, -t, 0),
            (0, -1, t),
            (0, 1, t),
            (0, -1, -t),
            (0, 1, -t),
            (t, 0, -1),
            (t, 0, 1),
            (-t, 0, -1),
            (-t, 0, 1),
        ],
        np.float64,
    )
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    f = np.array(
        [
            (0, 11, 5),
            (0, 5, 1),
            (0, 1, 7),
            (0, 7, 10),
            (0, 10, 11),
            (1, 5, 9),
            (5, 11, 4),
            (11, 10, 2),
            (10, 7, 6),
            (7, 1, 8),
            (3, 9, 4),
            (3, 4, 2),
            (3, 2, 6),
            (3, 6, 8),
            (3, 8, 9),
            (4, 9, 5),
            (2, 4, 11),
            (6, 2, 10),
            (8, 6, 7),
            (9, 8, 1),
        ],
        np.int64,
    )
    return v, f


def marker_palette(k):
    import colorsys

    return np.array([colorsys.hsv_to_rgb((i * 0.618034) % 1.0, 0.85, 0.95) + (1.0,) for i in range(k)])


def add_markers(context, owner, points, colors, radius, label, partner=None):
    """One mesh object holding a small sphere at each world-space point, coloured per point."""
    remove_helpers(owner, MARKERS_KIND)
    points = np.asarray(points, np.float64).reshape(-1, 3)
    if len(points) == 0:
        return None
    sv, sf = _icosphere()
    k = len(points)
    verts = (sv[None] * radius + points[:, None]).reshape(-1, 3)
    faces = (sf[None] + (np.arange(k) * len(sv))[:, None, None]).reshape(-1, 3)
    me = bpy.data.meshes.new(_helper_name(owner, MARKERS_KIND))
    me.vertices.add(len(verts))
    me.vertices.foreach_set("co", verts.astype(np.float32).ravel())
    me.loops.add(len(faces) * 3)
    me.loops.foreach_set("vertex_index", faces.astype(np.int32).ravel())
    me.polygons.add(len(faces))
    me.polygons.foreach_set("loop_start", (np.arange(len(faces)) * 3).astype(np.int32))
    me.update(calc_edges=True)
    me.validate()
    col = me.color_attributes.new("MarkerColor", "FLOAT_COLOR", "POINT")
    col.data.foreach_set("color", np.repeat(np.asarray(colors, np.float32), len(sv), axis=0).ravel())
    me.color_attributes.active_color = me.color_attributes["MarkerColor"]
    ob = bpy.data.objects.new(_helper_name(owner, MARKERS_KIND), me)
    ob[names.HELPER_PROP] = MARKERS_KIND
    ob["surface_coords_label"] = label
    link_helper(context, ob, owner, partner)
    return ob
