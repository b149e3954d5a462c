# SPDX-License-Identifier: GPL-3.0-or-later
"""Decals follow their handles live at any size (a depsgraph handler and a timer), and Update Decals.

A handle (:mod:`..outputs.decal_handle`) that moved re-places its decal through Place Decal's
:func:`.place_decal.apply`: its location snaps to the closest surface point, its X axis sets the
angle, its X and Y scale set width and height. A decal of up to ``LIVE_LIMIT`` vertices is placed
exactly at once. A larger one shows a preview while its handle moves (:mod:`..outputs.decal_preview`:
its exact UVs moved, turned and scaled, no geodesic on the UI thread); once the handle rests for
``RESTING_S`` seconds a timer starts the exact placement as a background job (:class:`..jobs.Job`,
core only), which also prepares its write (:mod:`.live_exact`: the arrays Place Decal would compute
from the mesh); when it is done the main thread copies them in, in one step and one undo step. A
file saved or rendered while a preview shows is made exact first (``save_pre`` / ``render_pre``).
The handler is never re-entered, so never more than one computation is in flight.
"""

import time

import bpy
import numpy as np
from bpy.app.handlers import persistent

from .. import geodesic_library, geometry_cache, jobs, names, preferences
from ..errors import UserError
from ..outputs import decal_handle, decal_preview, decal_records, mesh_decal, scene_objects
from . import live_exact, place_decal

#: decals holding more vertices than this show a preview while their handle moves (exact at rest)
LIVE_LIMIT = 3000
#: seconds without a move after which the exact decal replaces the preview
RESTING_S = 0.3
_state = {"busy": False}
_live = {"moved_at": 0.0, "job": None}  # the last preview's time; the exact job in flight
stats = {"updates": 0, "previews": 0, "exact_jobs": 0, "exact_writes": 0}


def _moved(e):
    got = e.get(decal_handle.APPLIED_PROP)
    if got is None:
        return True
    return not np.allclose(np.array(e.matrix_world).ravel(), np.asarray(list(got)), atol=1e-6)


def follow_arguments(e, workers) -> dict:
    """Place Decal's :func:`.place_decal.apply` arguments that make the decal follow handle ``e`` (its
    owner too, as ``obj``); UserError when the handle cannot drive a decal."""
    owner = decal_handle.owner_of(e)
    if owner is None:
        raise UserError(f"The decal's Control Empty '{e.name}' has lost its object; place the decal again")
    k = int(e.get(names.DECAL_ID_PROP, 0))
    st = decal_records.decal_record(owner.data, k)
    if st is None:
        raise UserError(f"'{owner.name}' has no placed decal {k} any more; place it again")
    m = np.array(e.matrix_world)
    width, height = float(np.linalg.norm(m[:3, 0])), float(np.linalg.norm(m[:3, 1]))
    if width <= 0 or height <= 0:
        raise UserError(f"Scale the Control Empty '{e.name}' to a positive size")
    x_axis = m[:3, 0] / width
    # the material already reads this decal's UV map and masks by name: only they are rewritten
    return dict(
        obj=owner,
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
        what=f"the Control Empty '{e.name}'",
        workers=workers,
        output=st.get("output", "MATERIAL"),
    )


def follow(context, e, workers):
    """Make the decal follow its handle ``e`` now (snap, angle, size), then snap the handle onto the
    surface; ``workers`` as core takes it. Raises UserError / core errors with nothing written on failure."""
    kw = follow_arguments(e, workers)
    owner = kw.pop("obj")
    place_decal.apply(context, owner, **kw)
    _followed(e, owner, int(kw["decal"]))


def _followed(e, owner, k) -> None:
    """Decal ``k`` of ``owner`` was written where handle ``e`` asked: snap the handle onto it."""
    decal_preview.forget(owner, k)
    decal_handle.set_matrix(e, decal_handle.placement_frame(decal_records.decal_record(owner.data, k)))
    e[decal_handle.STALE_PROP] = False
    e[decal_handle.ERROR_PROP] = ""
    e[decal_preview.PREVIEW_PROP] = []
    stats["updates"] += 1


def exact_work(context, e, workers):
    """The core part of following handle ``e``, to run off the main thread: ``work(progress)`` that
    snaps the handle onto the surface, places the decal and prepares its write
    (:func:`.live_exact.start`). Only the geometry is read here, on the main thread (kept while the
    mesh does not change: :mod:`..geometry_cache`)."""
    return live_exact.start(context, follow_arguments(e, workers))


def write_exact(context, e, done, workers) -> bool:
    """Write the decal of handle ``e`` that a job of :func:`exact_work` placed (its result ``done``):
    its arrays copied in when the mesh is still the one it worked on (:func:`.live_exact.write`),
    else Place Decal's whole write (which finds the job's placement in its cache when it fits).
    False, nothing written, when the mesh or the decal changed while the job ran: the handle still
    waits for its exact decal (the next rest computes it on the mesh as it is)."""
    kw = follow_arguments(e, workers)
    how = live_exact.write(context, kw, done)
    if how == "again":
        return False
    if how == "written":
        _followed(e, kw["obj"], int(kw["decal"]))
        live_exact.keep_for_preview(kw["obj"], int(kw["decal"]), done)
        stats["exact_writes"] += 1
    else:
        follow(context, e, workers)
    return True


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
    """Follow moved handles of small decals at once; show large ones' previews (exact at rest, see
    :func:`settle`); never re-entered."""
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
                preview(e, owner, st)
                continue
            try:
                follow(bpy.context, e, preferences.read(bpy.context).workers)
            except Exception as ex:  # keep the decal as it was; say why on the handle
                e[decal_handle.ERROR_PROP] = str(ex)
                e[decal_handle.APPLIED_PROP] = [float(v) for v in np.array(e.matrix_world).ravel()]
    finally:
        _state["busy"] = False


def _matrix_list(e) -> list:
    return [float(v) for v in np.array(e.matrix_world).ravel()]


def preview(e, owner, st) -> None:
    """Show the preview of handle ``e``'s decal if the handle moved since the last one, and wait for
    it to rest (the timer :func:`settle`)."""
    shown = e.get(decal_preview.PREVIEW_PROP)
    if shown and np.allclose(_matrix_list(e), list(shown), atol=1e-6):
        return  # the depsgraph update of our own write
    if decal_preview.show(owner, int(e.get(names.DECAL_ID_PROP, 0)), st, np.array(e.matrix_world)):
        stats["previews"] += 1
    e[decal_preview.PREVIEW_PROP] = _matrix_list(e)  # also when nothing could be drawn: exact at rest
    e[decal_handle.STALE_PROP] = True
    _live["moved_at"] = time.monotonic()
    if not bpy.app.timers.is_registered(settle):
        bpy.app.timers.register(settle, first_interval=RESTING_S)


def previewed() -> list:
    """The handles whose decal shows a preview (or waits for its exact update after a move)."""
    return [
        e
        for e in decal_handle.handles()
        if decal_handle.owner_of(e) is not None
        and e.get(decal_handle.STALE_PROP)
        and e.get(decal_preview.PREVIEW_PROP)
    ]


def settle():
    """Timer: once the handles rest, compute the exact decal of one previewed handle as a background
    job, and write it when the job is done; returns the seconds until the next call (None: stop)."""
    got = _live["job"]
    if got is not None:
        if not got["job"].done:
            return 0.05
        _live["job"] = None
        _finish(got)
    waiting = previewed()
    if not waiting:
        return None
    rest = RESTING_S - (time.monotonic() - _live["moved_at"])
    if rest > 0:
        return rest
    e = waiting[0]
    workers = preferences.read(bpy.context).workers
    try:
        work = exact_work(bpy.context, e, workers)
    except Exception as ex:  # the exact decal cannot be placed there: the decal stays as it was
        _failed(e, ex)
        return 0.0
    _live["job"] = {
        "job": jobs.Job(work).start(),
        "handle": e,
        "matrix": _matrix_list(e),
        "workers": workers,
        "geom": work.geom,
    }
    stats["exact_jobs"] += 1
    return 0.05


def exact_job():
    """The exact update's background job in flight (a :class:`..jobs.Job`), or None."""
    got = _live["job"]
    return None if got is None else got["job"]


def _finish(got) -> None:
    """Write the exact decal of a finished job, unless its handle moved or its mesh changed meanwhile
    (the next rest computes it again)."""
    e = got["handle"]
    try:
        if decal_handle.owner_of(e) is None or not np.allclose(_matrix_list(e), got["matrix"], atol=1e-6):
            return
    except ReferenceError:
        return  # the handle was deleted meanwhile
    _state["busy"] = True
    try:
        if got["job"].error is not None:
            if live_exact.stale(decal_handle.owner_of(e), got["geom"]):
                return  # failed on a mesh edited since: the next rest computes it again
            raise got["job"].error
        if write_exact(bpy.context, e, got["job"].result, got["workers"]):
            _undo_push()
    except Exception as ex:
        _failed(e, ex)
    finally:
        _state["busy"] = False


def _failed(e, ex) -> None:
    """The exact update of handle ``e`` failed: its decal gets its last exact UVs back, the handle
    says why (Update Decals tries again)."""
    owner = decal_handle.owner_of(e)
    k = int(e.get(names.DECAL_ID_PROP, 0))
    st = decal_records.decal_record(owner.data, k) if owner is not None else None
    if st is not None:
        decal_preview.restore(owner, k, st)
    e[decal_handle.ERROR_PROP] = str(ex)
    e[decal_preview.PREVIEW_PROP] = []


def _undo_push() -> None:
    try:
        bpy.ops.ed.undo_push(message="Decal follows its Control Empty")
    except RuntimeError:
        pass  # no undo stack to push to (headless, or a context without a window)


def make_exact(wait_s: float = 600.0) -> None:
    """Every previewed decal exact now (on the main thread), the job in flight waited for first."""
    got = _live["job"]
    if got is not None:
        got["job"].wait(wait_s)
        if got["job"].done:
            _live["job"] = None
            _finish(got)
    _state["busy"] = True
    try:
        for e in previewed():
            try:
                follow(bpy.context, e, preferences.read(bpy.context).workers)
            except Exception as ex:
                _failed(e, ex)
    finally:
        _state["busy"] = False


@persistent
def on_undo(*_args):
    """undo_post / redo_post: a step back to a preview waits for the handle's rest again."""
    if previewed() and not bpy.app.timers.is_registered(settle):
        _live["moved_at"] = time.monotonic()
        bpy.app.timers.register(settle, first_interval=RESTING_S)


@persistent
def on_save_or_render(*_args):
    """save_pre / render_pre: never let a preview be what a file or a render gets."""
    if previewed() or _live["job"] is not None:
        make_exact()


class OBJECT_OT_surface_coords_update_decals(bpy.types.Operator):
    bl_description = (
        "Make every decal follow its moved Control Empty exactly now "
        "(a large decal shows a preview until its Control Empty rests)"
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
                "Place a decal with Control Empty first, or a mesh decal: this file has none to update"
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
                f"{_names(copies)}: a copy of a Control Empty, now a plain Empty (a decal follows one)"
            )
        done = len(todo) - len(failed)
        if failed and not done:
            self.report({'ERROR'}, "; ".join(failed + notes))
            return {'CANCELLED'}
        text = f"{done} decal(s) updated" if todo else "Every decal already follows its Empty and its mesh"
        if failed or notes:
            # what could be updated was: the rest is a warning, not a failure of the whole run
            self.report({'WARNING'}, "; ".join([text] + [f"not updated {f}" for f in failed] + notes))
        else:
            self.report({'INFO'}, text)
        return {'FINISHED'}


def _names(items) -> str:
    shown = ", ".join(f"'{n}'" for n in items[:4])
    return shown + (f" and {len(items) - 4} more" if len(items) > 4 else "")


def _handler_lists():
    h = bpy.app.handlers
    return (
        (h.depsgraph_update_post, on_depsgraph_update),
        (h.save_pre, on_save_or_render),
        (h.render_pre, on_save_or_render),
        (h.undo_post, on_undo),
        (h.redo_post, on_undo),
    )


def register_extra():
    for where, fn in _handler_lists():
        if fn not in where:
            where.append(fn)


def unregister_extra():
    for where, fn in _handler_lists():
        if fn in where:
            where.remove(fn)
    if bpy.app.timers.is_registered(settle):
        bpy.app.timers.unregister(settle)
    geometry_cache.forget()


classes = (OBJECT_OT_surface_coords_update_decals,)
