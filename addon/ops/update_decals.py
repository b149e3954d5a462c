# SPDX-License-Identifier: GPL-3.0-or-later
"""Decals follow their handles: live for small decals (a depsgraph handler), and Update Decals.

A handle (:mod:`..outputs.decal_handle`) that moved re-places its decal through Place Decal's
:func:`.place_decal.apply`: its location snaps to the closest surface point, its X axis sets the
angle, its X and Y scale set width and height. The handler is never re-entered, so never more than one
computation is in flight.
"""

import bpy
import numpy as np
from bpy.app.handlers import persistent

from .. import geodesic_library, names, preferences
from ..errors import UserError
from ..outputs import decal_handle, decal_records, mesh_decal, scene_objects
from . import place_decal

#: decals holding more vertices than this wait for Update Decals instead of following live
LIVE_LIMIT = 3000
_state = {"busy": False}
stats = {"updates": 0}


def _moved(e):
    got = e.get(decal_handle.APPLIED_PROP)
    if got is None:
        return True
    return not np.allclose(np.array(e.matrix_world).ravel(), np.asarray(list(got)), atol=1e-6)


def follow(context, e, workers):
    """Make the decal follow its handle ``e`` now (snap, angle, size), then snap the handle onto the
    surface; ``workers`` as core takes it. Raises UserError / core errors with nothing written on failure."""
    owner = decal_handle.owner_of(e)
    if owner is None:
        raise UserError(f"The decal handle '{e.name}' has lost its object; place the decal again")
    k = int(e.get(names.DECAL_ID_PROP, 0))
    st = decal_records.decal_record(owner.data, k)
    if st is None:
        raise UserError(f"'{owner.name}' has no placed decal {k} any more; place it again")
    m = np.array(e.matrix_world)
    width, height = float(np.linalg.norm(m[:3, 0])), float(np.linalg.norm(m[:3, 1]))
    if width <= 0 or height <= 0:
        raise UserError(f"Scale the handle '{e.name}' to a positive size")
    x_axis = m[:3, 0] / width
    # the material already reads this decal's UV map and masks by name: only they are rewritten
    place_decal.apply(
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
        workers=workers,
        output=st.get("output", "MATERIAL"),
    )
    decal_handle.set_matrix(e, decal_handle.placement_frame(decal_records.decal_record(owner.data, k)))
    e[decal_handle.STALE_PROP] = False
    e[decal_handle.ERROR_PROP] = ""
    stats["updates"] += 1


def stale_mesh_decals() -> list:
    """(object, decal number) of every mesh decal to cut again: its object's mesh was edited since it
    was placed (its own geometry changed), or its decal object is gone."""
    out = []
    for obj in bpy.data.objects:
        if obj.type != "MESH" or not scene_objects.in_scene(obj) or names.DECALS_PROP not in obj.data:
            continue
        recs = {k: r for k, r in decal_records.decals_of(obj.data).items() if r.get("output") == "MESH"}
        if not recs:
            continue
        now = mesh_decal.mesh_checksum(obj.data)
        for k, r in sorted(recs.items()):
            if r.get("local_fingerprint") != now or mesh_decal.find(obj, k) is None:
                out.append((obj, k))
    return out


def recut(context, obj, k, workers):
    """Place mesh decal ``k`` of ``obj`` again from its record, where it was on the object (its world
    location and direction moved with the object since), and rebuild its decal object."""
    st = decal_records.decal_record(obj.data, k)
    then = np.asarray(st.get("matrix", np.eye(4).ravel()), np.float64).reshape(4, 4)
    move = np.array(obj.matrix_world, dtype=np.float64) @ np.linalg.inv(then)
    place_decal.apply(
        context,
        obj,
        location=move[:3, :3] @ np.asarray(st["location"], np.float64) + move[:3, 3],
        shape=st["shape"],
        sides=st["sides"],
        width=st["width"],
        height=st["height"],
        rotation=st["rotation"],
        offset=st.get("offset", (0.0, 0.0)),
        reference=move[:3, :3] @ np.asarray(st["reference"], np.float64),
        exact=st.get("exact", False),
        flip=st.get("flip", False),
        image=bpy.data.images.get(st.get("image", "")),
        use_material=False,
        set_active=False,
        decal=k,
        rebuild_material=False,
        what=f"decal {k} of '{obj.name}'",
        workers=workers,
        output="MESH",
    )


@persistent
def on_depsgraph_update(scene, depsgraph=None):
    """Follow moved handles of small decals; mark large ones out of date (never re-entered)."""
    if _state["busy"]:
        return
    hs = decal_handle.handles()
    if not hs:
        return
    _state["busy"] = True
    try:
        decal_handle.release_copies()  # a copy (Shift+D) never drives the decal
        for e in hs:
            owner = decal_handle.owner_of(e)
            if owner is None or e.get(names.HELPER_PROP) != decal_handle.KIND or not _moved(e):
                continue  # an orphan drives nothing (Update Decals reports it), a copy was released
            st = decal_records.decal_record(owner.data, int(e.get(names.DECAL_ID_PROP, 0)))
            if st is None or owner.mode != "OBJECT":
                continue
            if st.get("inside", 0) > LIVE_LIMIT:
                if not e.get(decal_handle.STALE_PROP):
                    e[decal_handle.STALE_PROP] = True
                continue
            try:
                follow(bpy.context, e, preferences.read(bpy.context).workers)
            except Exception as ex:  # keep the decal as it was; say why on the handle
                e[decal_handle.ERROR_PROP] = str(ex)
                e[decal_handle.APPLIED_PROP] = [float(v) for v in np.array(e.matrix_world).ravel()]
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
        if not decal_handle.handles() and not any(names.DECALS_PROP in me for me in bpy.data.meshes):
            cls.poll_message_set(
                "Place a decal with Handle first, or a mesh decal: there is none in this file to update"
            )
            return False
        return True

    def execute(self, context):
        workers = preferences.read(context).workers
        _state["busy"] = True
        failed = []
        try:
            copies = decal_handle.release_copies()
            lost = [e.name for e in decal_handle.orphans()]
            # a handle whose last live update failed is not followed by its decal: try it again
            todo = [
                e
                for e in decal_handle.handles()
                if decal_handle.owner_of(e) is not None
                and (_moved(e) or e.get(decal_handle.STALE_PROP) or e.get(decal_handle.ERROR_PROP))
            ]
            for e in todo:
                try:
                    follow(context, e, workers)
                except Exception as ex:
                    failed.append(f"'{e.name}': {ex}")
            followed = {(decal_handle.owner_of(e), int(e.get(names.DECAL_ID_PROP, 0))) for e in todo}
            for obj, k in stale_mesh_decals():
                if (obj, k) in followed:
                    continue  # its handle just placed it again
                todo.append((obj, k))
                try:
                    recut(context, obj, k, workers)
                except Exception as ex:
                    failed.append(f"decal {k} of '{obj.name}': {ex}")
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
        text = f"{done} decal(s) updated" if todo else "Every decal already follows its handle and its mesh"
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
