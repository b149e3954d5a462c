# SPDX-License-Identifier: GPL-3.0-or-later
"""The decal handle: an image Empty that moves, turns and scales a placed decal with G, R, S.

Place Decal with *Handle* adds an Empty (showing the decal's image, sized width x height, its Z
along the surface normal) tied to the object. When the Empty moves, the decal follows on the
surface: its location snaps to the closest surface point, its X axis (projected onto the tangent
plane there) sets the angle, its X and Y scale set width and height. A depsgraph handler does it
when the handle moved since the last update — never re-entered, so never more than one
computation in flight — for decals of up to :data:`LIVE_LIMIT` vertices; larger ones are marked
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
import numpy as np
from bpy.app.handlers import persistent

from .. import geodesic_library, names
from ..ops import place_decal as placement
from ..selection import UserError
from . import scene_objects

KIND = "decal"
APPLIED_PROP = "surface_coords_applied"  # on the Empty: its world matrix when the decal last followed
STALE_PROP = "surface_coords_stale"  # on the Empty: moved, waiting for Update Decals
ERROR_PROP = "surface_coords_error"  # on the Empty: why the last update failed ("" when fine)
#: decals holding more vertices than this wait for Update Decals instead of following live
LIVE_LIMIT = 3000
_state = {"busy": False}
stats = {"updates": 0}


def _frame(center, normal, x_axis, width, height):
    """4x4 world matrix: origin at the centre, Z the normal, X the width axis (scaled by width), Y by height."""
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


def _placement_frame(st):
    """The decal's frame from its stored placement (centre, normal, width axis, size)."""
    n = np.array(st["normal"])
    ref = np.array(st["reference"])
    t1 = ref - ref.dot(n) * n
    t1 /= np.linalg.norm(t1) or 1.0
    rot = st["rotation"]
    x = np.cos(rot) * t1 + np.sin(rot) * np.cross(n, t1)
    return _frame(np.array(st["center_xyz"]), n, x, st["width"], st["height"])


def _set_matrix(empty, m):
    import mathutils

    empty.matrix_world = mathutils.Matrix(m.tolist())
    empty[APPLIED_PROP] = [float(v) for v in np.array(empty.matrix_world).ravel()]


def handles(owner=None):
    """The decal handles (of ``owner``, or all), copies and orphans included; not one the user deleted
    (Blender keeps it while the object's pointer to it is a user, in no collection)."""
    out = [o for o in bpy.data.objects if o.get(names.HELPER_PROP) == KIND and scene_objects.in_scene(o)]
    if owner is not None:
        out = [o for o in out if scene_objects._is(o.get(names.OWNER_PROP), owner)]
    return out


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
_TAGS = (names.HELPER_PROP, names.OWNER_PROP, names.DECAL_ID_PROP, APPLIED_PROP, STALE_PROP, ERROR_PROP)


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


def _remove_handle(obj, k):
    for e in handles(obj):
        if int(e.get(names.DECAL_ID_PROP, 0)) == int(k):
            bpy.data.objects.remove(e, do_unlink=True)
    if names.DECAL_HANDLES_PROP in obj:
        _register(obj, k, None)


def make_handle(context, obj, image, k=0):
    """(Re)create the handle of ``obj``'s decal ``k`` at its placement (other decals' handles stay)."""
    _remove_handle(obj, k)
    st = placement.decal_record(obj.data, k)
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
    scene_objects._link(context, e, obj)
    _register(obj, k, e)
    _set_matrix(e, _placement_frame(st))
    e[STALE_PROP] = False
    e[ERROR_PROP] = ""
    return e


def _moved(e):
    got = e.get(APPLIED_PROP)
    if got is None:
        return True
    return not np.allclose(np.array(e.matrix_world).ravel(), np.asarray(list(got)), atol=1e-6)


def follow(context, e):
    """Make the decal follow its handle ``e`` now (snap, angle, size), then snap the handle onto the
    surface. Raises UserError / core errors with nothing written on failure."""
    owner = owner_of(e)
    if owner is None:
        raise UserError(f"The decal handle '{e.name}' has lost its object; place the decal again")
    k = int(e.get(names.DECAL_ID_PROP, 0))
    st = placement.decal_record(owner.data, k)
    if st is None:
        raise UserError(f"'{owner.name}' has no placed decal {k} any more; place it again")
    m = np.array(e.matrix_world)
    width, height = float(np.linalg.norm(m[:3, 0])), float(np.linalg.norm(m[:3, 1]))
    if width <= 0 or height <= 0:
        raise UserError(f"Scale the handle '{e.name}' to a positive size")
    x_axis = m[:3, 0] / width
    # the material already reads this decal's UV map and masks by name: only they are rewritten
    placement.apply(
        context,
        owner,
        location=m[:3, 3],
        shape=st["shape"],
        sides=st["sides"],
        width=width,
        height=height,
        rotation=0.0,
        offset=(0.0, 0.0),
        reference=x_axis,
        exact=st.get("exact", False),
        flip=st.get("flip", False),
        image=bpy.data.images.get(st.get("image", "")),
        use_material=st.get("material", False),
        set_active=False,
        decal=k,
        rebuild_material=False,
        what=f"the handle '{e.name}'",
    )
    _set_matrix(e, _placement_frame(placement.decal_record(owner.data, k)))
    e[STALE_PROP] = False
    e[ERROR_PROP] = ""
    stats["updates"] += 1


@persistent
def on_depsgraph_update(scene, depsgraph=None):
    """Follow moved handles of small decals; mark large ones out of date (never re-entered)."""
    if _state["busy"]:
        return
    hs = handles()
    if not hs:
        return
    _state["busy"] = True
    try:
        release_copies()  # a copy (Shift+D) never drives the decal
        for e in hs:
            owner = owner_of(e)
            if owner is None or e.get(names.HELPER_PROP) != KIND or not _moved(e):
                continue  # an orphan drives nothing (Update Decals reports it), a copy was released
            st = placement.decal_record(owner.data, int(e.get(names.DECAL_ID_PROP, 0)))
            if st is None or owner.mode != "OBJECT":
                continue
            if st.get("inside", 0) > LIVE_LIMIT:
                if not e.get(STALE_PROP):
                    e[STALE_PROP] = True
                continue
            try:
                follow(bpy.context, e)
            except Exception as ex:  # keep the decal as it was; say why on the handle
                e[ERROR_PROP] = str(ex)
                e[APPLIED_PROP] = [float(v) for v in np.array(e.matrix_world).ravel()]
    finally:
        _state["busy"] = False


class OBJECT_OT_surface_coords_update_decals(bpy.types.Operator):
    bl_description = (
        "Make every decal follow its moved handle now (large decals wait for this instead of following live)"
    )
    bl_idname = "object.surface_coords_update_decals"
    bl_label = "Update Decals"
    bl_options = {'REGISTER', 'UNDO'}

    needs_geodesics = True

    @classmethod
    def poll(cls, context):
        if not geodesic_library.poll(cls):
            return False
        if not handles():
            cls.poll_message_set("Place a decal with Handle first: there is no decal handle in this file")
            return False
        return True

    def execute(self, context):
        _state["busy"] = True
        failed = []
        try:
            copies = release_copies()
            lost = [e.name for e in orphans()]
            # a handle whose last live update failed is not followed by its decal: try it again
            todo = [
                e
                for e in handles()
                if owner_of(e) is not None and (_moved(e) or e.get(STALE_PROP) or e.get(ERROR_PROP))
            ]
            for e in todo:
                try:
                    follow(context, e)
                except Exception as ex:
                    failed.append(f"'{e.name}': {ex}")
        finally:
            _state["busy"] = False
        notes = (
            [
                f"{_names(lost)} lost {'its' if len(lost) == 1 else 'their'} object (deleted) and drive"
                f"{'s' if len(lost) == 1 else ''} nothing: Clear removes them, or delete them"
            ]
            if lost
            else []
        )
        if copies:
            notes.append(
                f"{_names(copies)}: a copy of a handle, now a plain Empty (a decal follows one handle)"
            )
        done = len(todo) - len(failed)
        if failed and not done:
            self.report({'ERROR'}, "; ".join(failed + notes))
            return {'CANCELLED'}
        text = f"{done} decal(s) updated" if todo else "Every decal already follows its handle"
        if failed or notes:
            # what could be updated was: the rest is a warning, not a failure of the whole run
            self.report({'WARNING'}, "; ".join([text] + [f"not updated {f}" for f in failed] + notes))
        else:
            self.report({'INFO'}, text)
        return {'FINISHED'}


def _names(items) -> str:
    shown = ", ".join(f"'{n}'" for n in items[:4])
    return shown + (f" and {len(items) - 4} more" if len(items) > 4 else "")


def register_extra():
    if on_depsgraph_update not in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.append(on_depsgraph_update)


def unregister_extra():
    if on_depsgraph_update in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(on_depsgraph_update)


classes = (OBJECT_OT_surface_coords_update_decals,)
