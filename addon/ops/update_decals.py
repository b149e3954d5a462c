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
from ..outputs import decal_handle, decal_records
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
    )
    decal_handle.set_matrix(e, decal_handle.placement_frame(decal_records.decal_record(owner.data, k)))
    e[decal_handle.STALE_PROP] = False
    e[decal_handle.ERROR_PROP] = ""
    stats["updates"] += 1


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
        if not decal_handle.handles():
            cls.poll_message_set("Place a decal with Handle first: there is no decal handle in this file")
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
