# SPDX-License-Identifier: GPL-3.0-or-later
"""What every operator shares: the base class (poll, errors, undo) with its modal job, and report helpers.

The operators' ``bl_idname``s and class names are a stable scripting interface: keep them.
"""

import traceback

import bmesh
import bpy
from bpy.props import BoolProperty, EnumProperty

from ... import core
from ...core.distances import pool
from .. import arguments, coords, geodesic_library, jobs, meshdata, names, preferences, selection
from ..errors import UserError

#: options of a property a run must not remember (each run starts from its default or the preferences)
SKIP = {'SKIP_SAVE'}
#: options of a property only scripts give (kept out of the redo panel and of search)
SCRIPT_ONLY = {'SKIP_SAVE', 'HIDDEN'}


class Progress:
    """Status-bar progress (only where there is a window to show it)."""

    def __init__(self, context):
        self.wm = context.window_manager if context.window is not None else None
        self.started = False

    def __call__(self, fraction):
        if self.wm is None:
            return
        if not self.started:
            self.wm.progress_begin(0.0, 1.0)
            self.started = True
        self.wm.progress_update(min(max(float(fraction), 0.0), 1.0))

    def end(self):
        if self.started:
            self.wm.progress_end()
            self.started = False


def has_window(context) -> bool:
    """Whether a user interface can show a modal job (not headless, not a script without a window)."""
    return not bpy.app.background and context.window is not None


# events a running job lets through to the viewport (looking around is fine; editing is not)
NAVIGATION = {
    'MOUSEMOVE',
    'INBETWEEN_MOUSEMOVE',
    'MIDDLEMOUSE',
    'WHEELUPMOUSE',
    'WHEELDOWNMOUSE',
    'TRACKPADPAN',
    'TRACKPADZOOM',
    'MOUSEROTATE',
    'NDOF_MOTION',
    'WINDOW_DEACTIVATE',
}


def polygon_available(context, obj):
    """Whether an operator that needs a polygon can find one (selection in Edit Mode, or stored)."""
    me = obj.data
    if context.mode == "EDIT_MESH" and me.total_vert_sel > 0:
        return True
    if me.attributes.get(names.CORNER_ATTR) is None:
        return me.get(names.CORNER_POINTS_PROP) is not None  # a surface-point polygon (checked when run)
    if obj.mode == "EDIT":
        return True  # attribute values are not readable in Edit Mode: the operator checks them
    key = me.as_pointer()
    if key in _POLYGON_KNOWN:
        return True
    try:
        got = selection.stored_corners(me) is not None
    except UserError:
        got = True  # damaged: let the operator say what is wrong
    if got:
        _POLYGON_KNOWN[key] = True
    return got


# meshes known to store a polygon: buttons poll on every redraw, so the corner attribute is read once per
# depsgraph update (:func:`forget_polygons` empties it on every depsgraph update and every run of ours). Only
# "yes" is remembered: a stale yes costs a clear error on click, a stale no would refuse a valid call.
_POLYGON_KNOWN = {}


def forget_polygons() -> None:
    """Forget which meshes store a polygon (their data may have changed)."""
    _POLYGON_KNOWN.clear()


def mark_data_changed():
    """Make the undo step Blender pushes after an operator run from Edit Mode a whole-file one.

    An Edit-Mode undo step restores the edit mesh (so our attributes and UV map), but not the mesh's ID
    properties (our stored state) unless Blender knows that data-blocks changed; adding and removing a
    data-block tells it so, and one Ctrl Z then removes everything the operator added.
    """
    tmp = bpy.data.texts.new(".surface_coords_undo")
    bpy.data.texts.remove(tmp)


class ModalJob:
    """The modal job of an operator whose work runs off the main thread when a window exists (Compute,
    Correspond): the timer, the modal handler, the progress bar, the status and header texts, and
    cancelling. For :class:`SurfaceCoordsOperator`, whose ``_enter``, ``_restore``, ``_succeeded`` and
    ``_failed`` it calls around the operator's ``steps``."""

    # True: from the UI the core call runs as a modal job (jobs.Job) off the main thread; the operator
    # defines ``steps(context)``, a generator that yields that call as ``work(progress)`` and writes its
    # result when it is sent back (on the main thread, after the job finished)
    background_job = False

    def invoke(self, context, event):
        if not self.background_job or not has_window(context):
            return self.execute(context)
        return self.start_job(context)

    def start_job(self, context):
        """Begin the steps and start their first work as a job; with a window also the timer, the modal
        handler and the progress bar. Returns {'RUNNING_MODAL'}, or the result when it ended already."""
        self._job = None
        self._timer = None
        try:
            self._enter(context)
            self._steps = self.steps(context)
            work = next(self._steps)
        except StopIteration as stop:
            self._restore()
            return self._succeeded(stop.value)
        except Exception as ex:
            self._restore()
            return self._failed(ex)
        self._job = jobs.Job(work).start()
        if has_window(context):
            wm = context.window_manager
            # the status bar and header the text goes to: cleared there again, wherever the mouse is then
            self._workspace, self._area = context.workspace, context.area
            self._timer = wm.event_timer_add(0.1, window=context.window)
            wm.modal_handler_add(self)
            wm.progress_begin(0.0, 1.0)
            self._show(context)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        """Esc or right-click asks the job to stop; a timer event polls it; view navigation passes through,
        other events are held back (the scene must not change under the job)."""
        job = self._job
        if event.type in {'ESC', 'RIGHTMOUSE'} and event.value == 'PRESS':
            job.cancel()
            self._show(context)
            return {'RUNNING_MODAL'}
        if event.type != 'TIMER':
            return {'PASS_THROUGH'} if event.type in NAVIGATION else {'RUNNING_MODAL'}
        if not job.done:
            self._show(context)
            return {'RUNNING_MODAL'}
        return self._job_finished(context)

    def _job_finished(self, context):
        job = self._job
        self._end_ui(context)
        try:
            if job.cancelled:
                # stop the worker processes still busy with the interrupted run (core replaces the pool)
                pool.shutdown_workers()
                raise jobs.Cancelled("cancelled")
            if job.error is not None:
                raise job.error
            try:
                self._steps.send((job.result, context))
            except StopIteration as stop:
                return self._succeeded(stop.value)
            self._steps.close()
            raise RuntimeError("an operator step yielded a second work")
        except Exception as ex:
            return self._failed(ex)
        finally:
            self._restore()

    def cancel(self, context):
        """Blender ends the modal run (file loaded, window closed): stop the job, write nothing."""
        job = getattr(self, "_job", None)
        if job is not None:
            job.cancel()
            job.wait(30.0)
            pool.shutdown_workers()
        self._end_ui(context)
        self._restore()

    def _show(self, context):
        job = self._job
        wm = context.window_manager
        if job is None or self._timer is None:
            return
        wm.progress_update(job.fraction)
        text = (
            f"{self.bl_label}: cancelling..."
            if job.cancelled
            else f"{self.bl_label}: {100 * job.fraction:.0f}% (Esc or right-click to cancel)"
        )
        self._texts(text)

    def _end_ui(self, context):
        if getattr(self, "_timer", None) is None:
            return
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        self._timer = None
        wm.progress_end()
        self._texts(None)

    def _texts(self, text):
        """Status bar and header text (None gives Blender's own back)."""
        for target, setter in ((self._workspace, "status_text_set"), (self._area, "header_text_set")):
            try:
                if target is not None:
                    getattr(target, setter)(text)
            except ReferenceError:
                pass  # the area was closed meanwhile


class SurfaceCoordsOperator(ModalJob):
    """Shared behavior: poll on an active mesh in Edit or Object Mode, errors reported, nothing written."""

    bl_options = {'REGISTER', 'UNDO'}
    modes = {"EDIT_MESH", "OBJECT"}
    reads_selection = True
    needs_polygon = False
    needs_geodesics = True  # False: works without the geodesic library (it still warns)

    @classmethod
    def poll(cls, context):
        if not geodesic_library.poll(cls):
            return False
        obj = context.active_object
        if obj is None:
            cls.poll_message_set("Select a mesh object: there is no active object")
            return False
        if obj.type != "MESH":
            cls.poll_message_set(
                f"Select a mesh object: the active object '{obj.name}' is a {obj.type.lower()}, not a mesh"
            )
            return False
        if context.mode not in cls.modes:
            wanted = " or ".join(
                sorted("Edit Mode" if m == "EDIT_MESH" else "Object Mode" for m in cls.modes)
            )
            cls.poll_message_set(f"Switch to {wanted} (now in {context.mode.replace('_', ' ').title()})")
            return False
        if cls.needs_polygon and not polygon_available(context, obj):
            cls.poll_message_set(
                f"Select the polygon's corners first: '{obj.name}' has no polygon yet; "
                + selection.HOW_TO_SELECT
            )
            return False
        return True

    #: the properties the redo panel shows, in order (an operator with other rows draws them itself)
    redo_rows = ()

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        for name in self.redo_rows:
            layout.prop(self, name)

    def use_pref(self, *props):
        """Unset properties take the preferences' value (``self.prefs``, read once per call)."""
        for p in props:
            if not self.properties.is_property_set(p):
                setattr(self, p, getattr(self.prefs, p))

    def _enter(self, context):
        """Read the selection in Edit Mode, then leave it: the operator works (and writes) in Object Mode."""
        self.created = []  # ID blocks made by this run: removed again if it fails
        self.prefs = preferences.read(context)  # once per call: every step below uses these
        arguments.check(self)  # every property as given, before anything is read or written
        obj = context.active_object
        self._obj = obj
        self._was_edit = obj is not None and obj.mode == "EDIT"
        self.selected = None
        self.active_vertex = None  # Edit Mode: the vertex clicked last (the active one), if any
        if self._was_edit:
            act = bmesh.from_edit_mesh(obj.data).select_history.active
            if isinstance(act, bmesh.types.BMVert) and act.select:
                self.active_vertex = act.index
            obj.update_from_editmode()
            if self.reads_selection:
                self.selected = selection.selected_polygon(obj)
            bpy.ops.object.mode_set(mode="OBJECT")
        geodesic_library.warn_if_missing(self)

    def _succeeded(self, result):
        if self._was_edit and 'FINISHED' in result:
            mark_data_changed()
        return result

    def _failed(self, ex):
        """Report why the run stopped; whatever it created is removed again."""
        self._discard_created()
        if isinstance(ex, jobs.Cancelled):
            self.report({'WARNING'}, f"{self.bl_label} cancelled: nothing was written")
        elif isinstance(ex, UserError):
            self.report({'ERROR'}, str(ex))
        elif isinstance(ex, core.SurfaceCoordsError):
            self.report({'ERROR'}, core_error_text(ex))
        else:  # a bug: say so instead of leaving a half-done result
            traceback.print_exception(type(ex), ex, ex.__traceback__)
            self.report(
                {'ERROR'},
                f"Please report this bug with the file: Surface Coords failed unexpectedly "
                f"({type(ex).__name__}: {ex})",
            )
        return {'CANCELLED'}

    def _restore(self):
        forget_polygons()
        try:
            obj = getattr(self, "_obj", None)
            if getattr(self, "_was_edit", False) and obj.mode != "EDIT":
                bpy.ops.object.mode_set(mode="EDIT")
        except (ReferenceError, RuntimeError):
            pass  # the object is gone (or not active any more): nothing to give back

    def execute(self, context):
        progress = Progress(context)
        try:
            self._enter(context)
            return self._succeeded(self.run(context, progress))
        except Exception as ex:
            return self._failed(ex)
        finally:
            progress.end()
            self._restore()

    def run(self, context, progress):
        """Synchronous run (scripts, headless, redo): the steps with their work called right here."""
        return jobs.drive(self.steps(context), progress, context)

    def _discard_created(self):
        for idblock in reversed(self.created):
            try:
                coll = bpy.data.images if isinstance(idblock, bpy.types.Image) else bpy.data.materials
                if idblock.users == 0:
                    coll.remove(idblock)
            except (ReferenceError, RuntimeError):
                pass
        self.created = []

    def polygon(self, context):
        obj = context.active_object
        geom = meshdata.Geometry(obj, context.evaluated_depsgraph_get())
        corners = self.selected if self.selected is not None else coords.stored_or_error(obj, geom)
        return obj, geom, corners


def core_error_text(ex) -> str:
    """The engine's refusal for the status bar: first what to do, then the engine's own words."""
    if isinstance(ex, core.MeshError):
        what = "Repair the mesh near the polygon or pick corners elsewhere"
    elif isinstance(ex, core.PolygonError):
        what = "Pick other corners"
    else:
        what = "Pick other corners or settings"
    text = str(ex)
    return f"{what}: {text[:1].lower() + text[1:]}" if text else what


def corner_list_text(corners, limit=8):
    """'0: v12, 1: v40, ...' for reports (which corner number is which vertex; 'f340': on face 340)."""
    items = [f"{i}: {selection.corner_label(c)}" for i, c in enumerate(list(corners)[:limit])]
    return ", ".join(items) + (", ..." if len(corners) > limit else "")


def item_label(items, key):
    return dict((k, lab) for k, lab, _ in items).get(key, key)


def planar_prop():
    return EnumProperty(
        name="Planar Coordinates",
        items=preferences.PLANAR_ITEMS,
        default="mean_value",
        options=SKIP,
        description="Planar coordinates to lift onto the surface (unset: the preferences' choice)",
    )


def tangent_prop():
    return EnumProperty(
        name="Tangent Mode",
        items=preferences.TANGENT_ITEMS,
        default="project",
        options=SKIP,
        description="How geodesic directions are mapped into the tangent plane "
        "(unset: the preferences' choice)",
    )


def exact_directions_prop(slower="slower on large polygons"):
    """Exact Directions, as Compute and Place Decal declare it; ``slower`` says when it costs."""
    return BoolProperty(
        name="Exact Directions",
        default=False,
        options=SKIP,
        description=f"Shoot every geodesic onto its corner so that each direction is exact ({slower})",
    )


def check_still_there(*objs):
    """After a modal job: refuse to write when an object was deleted while it ran."""
    for o in objs:
        try:
            _ = o.name  # a deleted object's Python stand-in raises here
        except ReferenceError:
            raise UserError("Run it again: an object was deleted while Surface Coords computed") from None
