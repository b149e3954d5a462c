# SPDX-License-Identifier: GPL-3.0-or-later
"""The decal handle: an image Empty that moves, turns and scales a placed decal with G, R, S.

Place Decal with *Handle* adds an Empty (showing the decal's image, sized width x height, its Z
along the surface normal) tied to the object. When the Empty moves, the decal follows on the
surface: its location snaps to the closest surface point, its X axis (projected onto the tangent
plane there) sets the angle, its X and Y scale set width and height. A depsgraph handler does it
when the handle moved since the last update — never re-entered, so never more than one
computation in flight — for decals of up to ``update_decals.LIVE_LIMIT`` vertices; larger ones are marked
out of date and wait for *Update Decals* (``object.surface_coords_update_decals``), because one
update costs several exact geodesic propagations.

Several decals per object: each handle drives one placed decal (its number in the ID property
``surface_coords_decal_id``), that decal's own UV map and masks; placing another decal with a handle
adds a second handle and leaves the first decal and its handle alone.

A decal follows exactly one handle: the object keeps a pointer to it (``surface_coords_decal_handles``,
which a copy of the handle alone does not change). A copy (Shift+D) becomes a plain Empty: its tags
are removed. A handle whose object was deleted (an orphan) drives nothing; Update Decals reports it and
Clear removes it.
"""

import bpy
import mathutils
import numpy as np

from .. import names
from . import scene_objects

KIND = "decal"
APPLIED_PROP = "surface_coords_applied"  # on the Empty: its world matrix when the decal last followed
STALE_PROP = "surface_coords_stale"  # on the Empty: moved, waiting for Update Decals
ERROR_PROP = "surface_coords_error"  # on the Empty: why the last update failed ("" when fine)


def frame(center, normal, x_axis, width, height):
    """4x4 world matrix: origin at the center, Z the normal, X the width axis (scaled by width), Y the
    height axis (scaled by height)."""
    n = np.asarray(normal, float)
    n = n / (np.linalg.norm(n) or 1.0)
    x = np.asarray(x_axis, float) - (np.dot(x_axis, n)) * n
    if np.linalg.norm(x) < 1e-9:
        x = np.cross(n, [0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.cross(n, [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(n, x)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x * width, y * height, n, center
    return m


def placement_frame(st):
    """The decal's frame from its stored placement (center, normal, width axis, size)."""
    n = np.array(st["normal"])
    ref = np.array(st["reference"])
    t1 = ref - ref.dot(n) * n
    t1 /= np.linalg.norm(t1) or 1.0
    rot = st["rotation"]
    x = np.cos(rot) * t1 + np.sin(rot) * np.cross(n, t1)
    return frame(np.array(st["center_xyz"]), n, x, st["width"], st["height"])


def set_matrix(empty, m):
    """Put the handle ``empty`` at the world matrix ``m`` (4, 4), as the decal last followed it."""
    empty.matrix_world = mathutils.Matrix(m.tolist())
    empty[APPLIED_PROP] = [float(v) for v in np.array(empty.matrix_world).ravel()]


def handles(owner=None):
    """The decal handles (of ``owner``, or all), copies and orphans included; not one the user deleted
    (Blender keeps it while the object's pointer to it is a user, in no collection)."""
    return [o for o in scene_objects.find_helpers(owner, KIND) if scene_objects.in_scene(o)]


def owner_of(e):
    """The mesh object handle ``e`` belongs to, or None when it was deleted (an orphan)."""
    owner = e.get(names.OWNER_PROP)
    ok = isinstance(owner, bpy.types.Object) and owner.type == "MESH" and scene_objects.in_scene(owner)
    return owner if ok else None


def _register(owner, k, e):
    reg = owner.get(names.DECAL_HANDLES_PROP)
    reg = {} if reg is None or not hasattr(reg, "to_dict") else reg.to_dict()
    if e is None:
        reg.pop(str(int(k)), None)
    else:
        reg[str(int(k))] = e
    owner[names.DECAL_HANDLES_PROP] = reg


def is_the_handle(e, owner) -> bool:
    """Whether ``e`` is the one handle that drives its decal on ``owner`` (not a copy of it)."""
    k = int(e.get(names.DECAL_ID_PROP, 0))
    reg = owner.get(names.DECAL_HANDLES_PROP)
    got = reg.get(str(k)) if reg is not None and hasattr(reg, "get") else None
    if isinstance(got, bpy.types.Object) and scene_objects.in_scene(got):
        return got == e
    # placed before the pointer was kept (or the handle it named was deleted): the first of the
    # decal's handles by name is the one, and is kept from now on
    first = min((h for h in handles(owner) if int(h.get(names.DECAL_ID_PROP, 0)) == k), key=lambda h: h.name)
    _register(owner, k, first)
    return first == e


#: the ID properties that make an Empty a decal handle (removed from a copy)
_TAGS = (
    names.HELPER_PROP,
    names.OWNER_PROP,
    names.DECAL_ID_PROP,
    APPLIED_PROP,
    STALE_PROP,
    ERROR_PROP,
    "surface_coords_preview",  # decal_preview.PREVIEW_PROP (that module imports this one)
)


def release(e) -> None:
    """Make ``e`` (a copy of a handle) a plain Empty: it keeps its look and place, drives nothing."""
    for key in _TAGS:
        if key in e:
            del e[key]


def release_copies() -> list:
    """Release every copy of a handle (see :func:`release`); returns their names."""
    out = []
    for e in handles():
        owner = owner_of(e)
        if owner is not None and not is_the_handle(e, owner):
            out.append(e.name)
            release(e)
    return out


def orphans() -> list:
    """The handles whose object was deleted."""
    return [e for e in handles() if owner_of(e) is None]


def remove_handle(obj, k) -> None:
    """Delete the handle of ``obj``'s decal ``k`` (if it has one)."""
    for e in handles(obj):
        if int(e.get(names.DECAL_ID_PROP, 0)) == int(k):
            bpy.data.objects.remove(e, do_unlink=True)
    if names.DECAL_HANDLES_PROP in obj:
        _register(obj, k, None)


def make_handle(context, obj, image, k, record):
    """(Re)create the handle of ``obj``'s decal ``k`` at its placement ``record`` (other decals' handles
    stay)."""
    remove_handle(obj, k)
    e = bpy.data.objects.new(obj.name + names.HELPER_SUFFIX + KIND + (f".{k}" if k else ""), None)
    if image is not None:
        e.empty_display_type = 'IMAGE'
        e.data = image
        e.empty_image_offset = (-0.5, -0.5)
        e.use_empty_image_alpha = True
        e.color[3] = 0.6
    else:
        e.empty_display_type = 'ARROWS'
    e.empty_display_size = 1.0
    e[names.HELPER_PROP] = KIND
    e[names.DECAL_ID_PROP] = int(k)
    scene_objects.link_helper(context, e, obj)
    _register(obj, k, e)
    set_matrix(e, placement_frame(record))
    e[STALE_PROP] = False
    e[ERROR_PROP] = ""
    return e
