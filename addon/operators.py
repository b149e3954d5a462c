# SPDX-License-Identifier: GPL-3.0-or-later
"""Operators. Their ``bl_idname``s are a stable scripting interface: keep them."""

import contextlib
import os
import traceback

import bmesh
import bpy
import numpy as np
from bpy.props import (
    BoolProperty,
    CollectionProperty,
    EnumProperty,
    FloatProperty,
    FloatVectorProperty,
    IntProperty,
    StringProperty,
)

from .. import core
from ..core import geodesic
from . import (
    arguments,
    bake_material,
    coords,
    decal_edge,
    geodesic_library,
    heatmap,
    heatmap_material,
    jobs,
    materials,
    meshdata,
    names,
    ownership,
    preferences,
    scene_objects,
    selection,
    viewport,
)
from .selection import UserError

_SKIP = {'SKIP_SAVE'}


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
_NAVIGATION = {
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


def sync(obj):
    if obj.mode == "EDIT":
        obj.update_from_editmode()


def _polygon_available(context, obj):
    """Whether an operator that needs a polygon can find one (selection in Edit Mode, or stored)."""
    me = obj.data
    if context.mode == "EDIT_MESH" and me.total_vert_sel > 0:
        return True
    if me.attributes.get(names.CORNER_ATTR) is None:
        return me.get(names.CORNER_POINTS_PROP) is not None  # a surface-point polygon (checked when run)
    if obj.mode == "EDIT":
        return True  # attribute values are not readable in Edit Mode: the operator checks them
    key = me.as_pointer()
    if key in _poll_cache:
        return True
    try:
        got = selection.stored_corners(me) is not None
    except UserError:
        got = True  # damaged: let the operator say what is wrong
    if got:
        _poll_cache[key] = True
    return got


# meshes known to store a polygon: buttons poll on every redraw, so the corner attribute is read once per
# depsgraph update (interface.py empties this with the panel's status cache; every run of ours too). Only
# "yes" is remembered: a stale yes costs a clear error on click, a stale no would refuse a valid call.
_poll_cache = {}


def _mark_data_changed():
    """Make the undo step Blender pushes after an operator run from Edit Mode a whole-file one.

    An Edit-Mode undo step restores the edit mesh (so our attributes and UV map), but not the mesh's ID
    properties (our stored state) unless Blender knows that data-blocks changed; adding and removing a
    data-block tells it so, and one Ctrl Z then removes everything the operator added.
    """
    tmp = bpy.data.texts.new(".surface_coords_undo")
    bpy.data.texts.remove(tmp)


class SurfaceCoordsOperator:
    """Shared behaviour: poll on an active mesh in Edit or Object Mode, errors reported, nothing written."""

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
        if cls.needs_polygon and not _polygon_available(context, obj):
            cls.poll_message_set(
                f"Select the polygon's corners first: '{obj.name}' has no polygon yet; "
                + selection.HOW_TO_SELECT
            )
            return False
        return True

    def use_pref(self, context, *props):
        for p in props:
            if not self.properties.is_property_set(p):
                setattr(self, p, preferences.get(context, p))

    # compute and correspond: from the UI their core call runs as a modal job (jobs.Job) off the main
    # thread; they define ``steps(context)``, a generator that yields that call as ``work(progress)`` and
    # writes its result when it is sent back (on the main thread, after the job finished)
    background_job = False

    def _enter(self, context):
        """Read the selection in Edit Mode, then leave it: the operator works (and writes) in Object Mode."""
        self.created = []
        arguments.check(self)  # every property as given, before anything is read or written
        obj = context.active_object
        self._obj = obj
        self._was_edit = obj is not None and obj.mode == "EDIT"
        self.selected = None
        self.active_vertex = None  # Edit Mode: the vertex clicked last (the active one), if any
        self.created = []  # ID blocks made by this run: removed again if it fails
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
            _mark_data_changed()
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
        _poll_cache.clear()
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

    # ---- the modal job (a window exists) ----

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
            return {'PASS_THROUGH'} if event.type in _NAVIGATION else {'RUNNING_MODAL'}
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
                geodesic.shutdown_workers()
                raise jobs.Cancelled("cancelled")
            if job.error is not None:
                raise job.error
            try:
                work = self._steps.send((job.result, context))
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
            geodesic.shutdown_workers()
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


def _label(items, key):
    return dict((k, lab) for k, lab, _ in items).get(key, key)


def _planar_prop():
    return EnumProperty(
        name="Planar Coordinates",
        items=preferences.PLANAR_ITEMS,
        default="mean_value",
        options=_SKIP,
        description="Planar coordinates to lift onto the surface (unset: the preferences' choice)",
    )


def _tangent_prop():
    return EnumProperty(
        name="Tangent Mode",
        items=preferences.TANGENT_ITEMS,
        default="project",
        options=_SKIP,
        description="How geodesic directions are mapped into the tangent plane (unset: the preferences' choice)",
    )


class SurfaceCoordsCornerVertex(bpy.types.PropertyGroup):
    """A corner given by a script as a vertex index."""

    index: IntProperty(name="Vertex", default=0, soft_min=0, description="Index of the corner's vertex")


class SurfaceCoordsCornerLocation(bpy.types.PropertyGroup):
    """A corner given by a script as a world-space location."""

    co: FloatVectorProperty(
        name="Location",
        size=3,
        subtype='TRANSLATION',
        unit='LENGTH',
        description="World-space point, moved onto the closest point of the surface (not to a vertex)",
    )


#: a location farther than this fraction of the object's size from its surface is refused
LOCATION_LIMIT = 0.25


class CornerInputs:
    """The corner properties of Set Polygon and Compute (one definition): a script gives the polygon
    directly, as vertex indices or as world-space locations snapped onto the surface."""

    corner_vertices: CollectionProperty(
        type=SurfaceCoordsCornerVertex,
        name="Corner Vertices",
        options=_SKIP,
        description="Corners in polygon order as vertex indices, for scripts "
        "(empty: the selection or the stored polygon)",
    )
    corner_locations: CollectionProperty(
        type=SurfaceCoordsCornerLocation,
        name="Corner Locations",
        options=_SKIP,
        description="Corners in polygon order as world-space points moved onto the surface, "
        "for scripts (empty: the selection or the stored polygon)",
    )

    def given_corners(self, context, obj):
        """(corners, source) from the properties, or (None, None) when neither is set."""
        if not (len(self.corner_vertices) or len(self.corner_locations)):
            return None, None
        return corners_from_inputs(context, obj, self.corner_vertices, self.corner_locations)


def compute_steps(context, obj, geom, corners, planar, tangent, exact, source=None):
    """Steps of a compute (see ``SurfaceCoordsOperator.steps``): checks on the main thread, yields the
    core call (or cache hit) as ``work(progress)``, then stores what it returned; returns the coordinates.
    ``source``: where the polygon came from (``selection.SOURCES``; None: as stored)."""
    coords.check_writable(obj.data, len(corners))
    workers = preferences.get(context, "workers")
    res = coords.cached(geom, corners, planar, tangent, exact)  # a hit is instant: no job
    if res is None:

        def work(progress):
            return coords.compute_uncached(
                geom, corners, planar, tangent, progress, exact=exact, workers=workers
            )

        res, context = yield work
        _check_still_there(obj)
        coords.remember(res)
    with object_mode(obj):
        coords.write(obj, res, source)
    return res


def run_compute(context, obj, geom, corners, planar, tangent, exact, progress):
    """Compute (or take from the cache) and store coordinates synchronously; returns them."""
    return jobs.drive(compute_steps(context, obj, geom, corners, planar, tangent, exact), progress, context)


class MESH_OT_surface_coords_compute(CornerInputs, SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Compute surface coordinates inside the polygon: the corners clicked in order, a closed "
        "edge loop, or the stored polygon"
    )
    bl_idname = "mesh.surface_coords_compute"
    bl_label = "Compute Surface Coordinates"
    # a script may give corner_vertices / corner_locations, which poll cannot see: the polygon is
    # looked for when it runs (the same message as the other operators' poll)
    needs_polygon = False
    background_job = True

    planar: _planar_prop()
    tangent: _tangent_prop()
    exact: BoolProperty(
        name="Exact Directions",
        default=False,
        options=_SKIP,
        description="Shoot every geodesic onto its corner so that each direction is exact "
        "(slower on large polygons)",
    )

    def steps(self, context):
        self.use_pref(context, "planar", "tangent")
        obj = context.active_object
        given, source = self.given_corners(context, obj)
        if given is not None:
            geom = meshdata.Geometry(obj, context.evaluated_depsgraph_get())
            corners = given
        else:
            obj, geom, corners = self.polygon(context)
            source = "SELECTION" if self.selected is not None else None
        res = yield from compute_steps(
            context, obj, geom, corners, self.planar, self.tangent, self.exact, source
        )
        shape = " (shape as shown: shape keys and modifiers applied)" if geom.evaluated else ""
        self.report(
            {'INFO'},
            f"Coordinates on {len(res.vertices)} vertices, {res.n} corners "
            f"({corner_list_text(res.polygon)}), "
            f"{_label(preferences.PLANAR_ITEMS, self.planar)}, "
            f"{_label(preferences.TANGENT_ITEMS, self.tangent)}{shape}",
        )
        return {'FINISHED'}


def corners_from_inputs(context, obj, vertices, locations):
    """(corners, source) from the operator's ``corner_vertices`` (vertex indices, as given) or
    ``corner_locations`` (world space, snapped onto the closest point of the surface: surface points on
    the faces, no snapping to vertices). Raises UserError saying what to fix."""
    n_verts = len(obj.data.vertices)
    if len(vertices) and len(locations):
        raise UserError("Give the corners either as corner_vertices or as corner_locations, not both")
    if len(vertices) + len(locations) < 3:
        raise UserError(f"Give 3 or more corners: got {len(vertices) + len(locations)}")
    if len(vertices):
        out = [
            arguments.whole(
                it.index, f"corner_vertices[{k}].index (a vertex of '{obj.name}')", 0, n_verts - 1
            )
            for k, it in enumerate(vertices)
        ]
        if len(set(out)) < len(out):
            raise UserError(f"Give distinct corners: the corner vertices {out} repeat one")
        return np.asarray(out, np.int64), "VERTICES"
    for k, it in enumerate(locations):
        arguments.vector(it.co, f"corner_locations[{k}].co")
    geom = meshdata.Geometry(obj, context.evaluated_depsgraph_get())
    if len(geom.triangles) == 0:
        raise UserError(f"'{obj.name}' has no faces to put corners on")
    cp = core.closest_points(geom.vertices, geom.triangles, [tuple(it.co) for it in locations])
    limit = LOCATION_LIMIT * geom.size()
    far = np.flatnonzero(cp.distance > limit)
    if len(far):
        k = int(far[0])
        raise UserError(
            f"Put corner {k}'s location on (or near) the surface: it is {cp.distance[k]:.4g} from "
            f"'{obj.name}', farther than {limit:.4g} (a quarter of the object's size)"
        )
    X = cp.xyz
    d = np.linalg.norm(X[:, None] - X[None], axis=-1)
    np.fill_diagonal(d, np.inf)
    if d.min() <= 1e-9 * geom.size():
        i, j = np.unravel_index(np.argmin(d), d.shape)
        raise UserError(
            f"Give distinct corners: locations {min(i, j)} and {max(i, j)} snap to the same point "
            "of the surface"
        )
    return cp.points(), "LOCATIONS"


class MESH_OT_surface_coords_set_polygon(CornerInputs, SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Store the selected corners (in click order, or a closed edge loop) as the polygon without computing"
    )
    bl_idname = "mesh.surface_coords_set_polygon"
    bl_label = "Set Polygon from Selection"
    modes = {"EDIT_MESH", "OBJECT"}
    needs_geodesics = False

    @classmethod
    def poll(cls, context):
        if not super().poll(context):
            return False
        if context.mode == "EDIT_MESH" and context.active_object.data.total_vert_sel < 3:
            cls.poll_message_set("Select 3 or more corners: " + selection.HOW_TO_SELECT)
            return False
        return True

    def run(self, context, progress):
        obj = context.active_object
        corners, source = self.given_corners(context, obj)
        if corners is None:
            corners, source = self.selected, "SELECTION"
        if corners is None:
            raise UserError(
                "Select 3 or more corners in Edit Mode, or give "
                "corner_vertices=[{'name': '', 'index': i}, ...]: " + selection.HOW_TO_SELECT
            )
        with object_mode(obj):
            coords.store_corners(obj, corners, source)
        self.report({'INFO'}, f"Polygon with {len(corners)} corners stored ({corner_list_text(corners)})")
        return {'FINISHED'}


class MESH_OT_surface_coords_reorder(SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Choose the first corner and the direction of the stored polygon, renumbering its coordinates"
    )
    bl_idname = "mesh.surface_coords_reorder"
    bl_label = "Reorder Corners"
    reads_selection = False
    needs_polygon = True
    needs_geodesics = False

    checked = (("first", "whole", 0),)
    first: IntProperty(
        name="First Corner",
        default=0,
        soft_min=0,
        options=_SKIP,
        description="Current number of the corner that becomes corner 0 (unset in Edit Mode: "
        "the active vertex, if it is a corner)",
    )
    reverse: BoolProperty(
        name="Reverse Direction",
        default=False,
        options=_SKIP,
        description="Number the corners the other way round",
    )

    def run(self, context, progress):
        obj = context.active_object
        corners = coords.stored_or_error(obj)
        n = len(corners)
        points = selection.is_points(corners)
        if not self.properties.is_property_set("first") and self.active_vertex is not None and not points:
            hit = np.flatnonzero(corners == self.active_vertex)
            if len(hit):
                self.first = int(hit[0])
        if self.first >= n:
            raise UserError(f"Pick a first corner from 0 to {n - 1}: the polygon has {n} corners")
        order = (self.first + np.arange(n)) % n
        if self.reverse:
            order = (self.first - np.arange(n)) % n
        if np.array_equal(order, np.arange(n)):
            self.report({'INFO'}, f"Corner order unchanged ({corner_list_text(corners)})")
            return {'FINISHED'}
        geom = meshdata.Geometry(obj, context.evaluated_depsgraph_get())
        res = coords.load(obj, geom, corners)
        new = [corners[i] for i in order] if points else corners[order]
        with object_mode(obj):
            if res is not None:
                coords.write(obj, res.reordered(order))
            else:
                coords.store_corners(obj, new)
        self.report({'INFO'}, f"Corners renumbered: {corner_list_text(new)}")
        return {'FINISHED'}


class MESH_OT_surface_coords_clear(SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Remove everything Surface Coordinates added to the active object and give back the "
        "active UV map, color attribute and shading it changed"
    )
    bl_idname = "mesh.surface_coords_clear"
    bl_label = "Clear Surface Coordinates"
    reads_selection = False
    needs_geodesics = False

    def invoke(self, context, event):
        return context.window_manager.invoke_confirm(self, event)

    def run(self, context, progress):
        obj = context.active_object
        removed = clear_object(context, obj)
        if removed:
            self.report({'INFO'}, f"Removed from '{obj.name}': " + ", ".join(removed))
        else:
            self.report({'INFO'}, f"Nothing to clear on '{obj.name}'")
        return {'FINISHED'}


def clear_object(context, obj):
    """Remove what we added to ``obj`` (never a layer of the user's); returns what was removed."""
    removed = []
    with object_mode(obj):
        me = obj.data
        sharing = [o.name for o in bpy.data.objects if o != obj and o.data == me and materials.has_decal(o)]
        if sharing:
            # a linked duplicate still shows a decal that reads these layers: keep the mesh's data
            mats = bake_material.remove_baked(obj) + materials.remove_decal(obj)
            helpers = scene_objects.remove_helpers(obj, scene_objects.SIDES_KIND)
            removed += (["materials " + ", ".join(mats)] if mats else []) + (
                ["objects " + ", ".join(helpers)] if helpers else []
            )
            removed.append(
                f"mesh data kept: {', '.join(repr(n) for n in sharing[:3])} share the mesh and "
                "show a decal (Clear them too to remove it)"
            )
            return removed
        layers = []
        for name in sorted(ownership.owned(me) | {a.name for a in me.attributes}):
            if ownership.is_ours(me, name) and ownership.remove_ours(me, name):
                layers.append(name)
        if layers:
            removed.append("layers " + ", ".join(layers))
        removed += ownership.restore_active(me)
        for key in (
            names.STATE_PROP,
            ownership.LEGACY_OUTPUTS,
            names.OWNED_PROP,
            names.POLYGON_PROP,
            names.PLACEMENT_PROP,
            names.DECALS_PROP,
            names.CORNER_POINTS_PROP,
            names.POLYGON_SOURCE_PROP,
        ):
            if key in me:
                del me[key]
        # the helpers first: decal handles show the decal's image, which goes with the materials once
        # nothing uses it any more
        helpers = (
            scene_objects.remove_helpers(obj, scene_objects.SIDES_KIND)
            + scene_objects.remove_helpers(obj, "decal")  # decal_handle.KIND
            + scene_objects.remove_helpers(obj, scene_objects.MARKERS_KIND, partners=True)
            + scene_objects.remove_orphans()
        )  # helpers of deleted objects: no one else clears them
        if names.DECAL_HANDLES_PROP in obj:
            del obj[names.DECAL_HANDLES_PROP]
        kept = []
        # the baked materials first: they stand in for the decal or heat-map materials in the slots
        mats = (
            bake_material.remove_baked(obj)
            + heatmap_material.remove(obj)
            + materials.remove_decal(obj, notes=kept)
        )
        if mats:
            removed.append("materials " + ", ".join(mats))
        removed += kept
        if helpers:
            removed.append("objects " + ", ".join(helpers))
        if viewport.restore(obj):
            removed.append("viewport shading restored")
    return removed


def _spread_neighbours(uv, known, edges):
    """Give unknown vertices next to known ones the mean UV of those neighbours (smooth decal border)."""
    e = edges[known[edges[:, 0]] != known[edges[:, 1]]]
    if len(e) == 0:
        return uv
    src = np.where(known[e[:, 0]], e[:, 0], e[:, 1])
    dst = np.where(known[e[:, 0]], e[:, 1], e[:, 0])
    acc = np.zeros_like(uv)
    cnt = np.zeros(len(uv))
    np.add.at(acc, dst, uv[src])
    np.add.at(cnt, dst, 1.0)
    hit = cnt > 0
    uv = uv.copy()
    uv[hit] = acc[hit] / cnt[hit, None]
    return uv


def draw_decal_look(layout, op) -> None:
    """The redo panel's material, image and active-UV rows, shared by Surface Decal and Place Decal."""
    layout.prop(op, "use_material")
    col = layout.column()
    col.active = op.use_material
    col.prop_search(op, "image_name", bpy.data, "images")
    col.prop(op, "image_path")
    layout.prop(op, "set_active")


class MESH_OT_surface_coords_decal(SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Lay an image inside the stored polygon through the UV map 'SurfaceDecal' and a material "
        "that shows it over the object's own look"
    )
    bl_idname = "mesh.surface_coords_decal"
    bl_label = "Surface Decal"
    needs_polygon = True

    checked = (("rotation", "angle"), ("scale", "length"))
    rotation: FloatProperty(
        name="Rotation",
        subtype='ANGLE',
        default=0.0,
        options=_SKIP,
        description="Turn the decal about the polygon's centre",
    )
    flip: BoolProperty(name="Flip", default=False, options=_SKIP, description="Mirror the decal")
    scale: FloatProperty(
        name="Scale",
        default=1.0,
        soft_min=1e-3,
        soft_max=10.0,
        description="Size of the image in the polygon (1: the image fills the polygon)",
    )
    image_name: StringProperty(
        name="Image", default="", options=_SKIP, description="Image to show (empty: a generated color grid)"
    )
    image_path: StringProperty(
        name="Image File",
        subtype='FILE_PATH',
        default="",
        options=_SKIP,
        description="Image file to load when no image is chosen",
    )
    use_material: BoolProperty(
        name="Material",
        default=True,
        description="Show the image through decal copies of the object's materials",
    )
    set_active: BoolProperty(
        name="Make UV Map Active",
        default=True,
        description="Make 'SurfaceDecal' the active UV map, for texture painting and the viewport",
    )

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "rotation")
        layout.prop(self, "flip")
        layout.prop(self, "scale")
        draw_decal_look(layout, self)

    def image(self, context):
        if self.image_name:
            img = bpy.data.images.get(self.image_name)
            if img is None:
                raise UserError(
                    f"Pick an existing image or give a file path: there is no image named '{self.image_name}'"
                )
            return img
        if self.image_path:
            path = bpy.path.abspath(self.image_path)
            if not os.path.isfile(path):
                raise UserError(f"Give the path of an image file: '{self.image_path}' was not found")
            before = set(bpy.data.images)
            try:
                img = bpy.data.images.load(path, check_existing=True)
            except RuntimeError as ex:
                raise UserError(f"Use a PNG, JPEG or EXR file: cannot load '{self.image_path}' ({ex})")
            if img not in before:
                self.created.append(img)
            if tuple(img.size) == (0, 0) or not img.has_data:
                raise UserError(
                    f"Use a PNG, JPEG or EXR file: '{self.image_path}' is not an image Blender can read"
                )
            return img
        size = preferences.get(context, "decal_image_size")
        img = bpy.data.images.get(names.DECAL_GRID_IMAGE)
        if img is None or not ownership.created_by_us(img) or tuple(img.size) != (size, size):
            img = bpy.data.images.new(names.DECAL_GRID_IMAGE, size, size, alpha=True)
            img.generated_type = 'COLOR_GRID'
            ownership.tag_created(img)
            self.created.append(img)
        return img

    def run(self, context, progress):
        obj, geom, corners = self.polygon(context)
        me = obj.data
        coords.check_writable(me, len(corners))
        ownership.claim(me, names.DECAL_UV, names.DECAL_UV_ATTR)
        res, fresh = coords.ensure(
            obj, geom, corners, None, None, progress, workers=preferences.get(context, "workers")
        )
        if res.ring_vertices is None:  # stored before the outer ring was kept: compute it once
            res = coords.compute(
                geom,
                corners,
                res.planar,
                res.tangent,
                progress,
                exact=res.exact,
                workers=preferences.get(context, "workers"),
            )
            fresh = True
        img = self.image(context) if self.use_material else None
        uv, has_uv = decal_edge.decal_uvs(
            geom.n_verts,
            geom.edges,
            res.vertices,
            res.weights,
            res.ring_vertices,
            res.ring_weights,
            rotation=self.rotation,
            flip=self.flip,
            scale=self.scale,
        )
        notes = []
        with object_mode(obj):
            if fresh:
                coords.write(obj, res)
            ownership.record(me, names.DECAL_UV, names.DECAL_UV_ATTR)
            layer = meshdata.write_uv_map(me, names.DECAL_UV, uv[meshdata.loop_vertices(me)])
            meshdata.write_point_attribute(me, names.DECAL_UV_ATTR, "BOOLEAN", has_uv)
            if self.set_active:
                prev = ownership.activate_uv(me, layer)
                if prev and prev != names.DECAL_UV:
                    notes.append(f"'{names.DECAL_UV}' is now the active UV map (was '{prev}')")
            # this is decal 0 (its UV map 'SurfaceDecal'): a placed decal 0 is replaced, placed decals 1, 2, ...
            # keep their layers in the material
            from . import placement

            placement.forget_decal(obj, 0)
            others = placement.material_layers(placement.decals_of(me))
            if self.use_material:
                _made, more = materials.apply_decal(
                    obj,
                    img,
                    layers=[
                        (
                            img,
                            names.DECAL_UV,
                            names.DECAL_UV_ATTR,
                            (res.n, self.rotation, self.flip, self.scale),
                        )
                    ]
                    + others,
                )
                notes += more
        self.created = []
        self.report(
            {'INFO'},
            f"Decal on {len(res.vertices)} vertices"
            + (f" with image '{img.name}'" if img else "")
            + "".join(f"; {n}" for n in notes),
        )
        return {'FINISHED'}


class SurfaceCoordsCornerColor(bpy.types.PropertyGroup):
    color: FloatVectorProperty(
        name="Color",
        subtype='COLOR',
        size=4,
        min=0.0,
        max=1.0,
        default=(1, 1, 1, 1),
        description="Color at this corner",
    )


COLOR_SOURCES = [
    ("CORNERS", "Corner Colors", "Colors picked per corner (unset: distinct hues)"),
    ("COLOR_ATTRIBUTE", "Color Attribute", "Colors read at the corners from an existing color attribute"),
    ("ATTRIBUTE", "Any Attribute", "Interpolate any point attribute (float, vector, color) into a new one"),
]


def _check_output_name(me, out_name, ours):
    if names.is_reserved(out_name):
        raise UserError(f"Choose another output name: '{out_name}' is reserved for Surface Coords' own data")
    if len(out_name.encode()) > names.MAX_NAME or out_name.startswith("."):
        raise UserError(f"Choose another output name: '{out_name}' is too long or starts with '.'")
    if me.attributes.get(out_name) is not None and not (out_name in ours and ownership.is_ours(me, out_name)):
        raise UserError(f"Choose another output name: '{out_name}' is an attribute of yours")


class MESH_OT_surface_coords_colors(SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Blend colors given at the corners across the polygon into 'SurfaceColors', or "
        "interpolate any point attribute into a new one"
    )
    bl_idname = "mesh.surface_coords_colors"
    bl_label = "Surface Colors"
    needs_polygon = True

    source: EnumProperty(
        name="Source",
        items=COLOR_SOURCES,
        default="CORNERS",
        options=_SKIP,
        description="Where the values to interpolate come from",
    )
    corner_colors: CollectionProperty(
        type=SurfaceCoordsCornerColor,
        name="Corner Colors",
        options=_SKIP,
        description="One color per corner, in corner order (empty: distinct hues)",
    )
    color_attribute: StringProperty(
        name="Color Attribute",
        default="",
        options=_SKIP,
        description="Color attribute to read corner colors from (empty: the active one)",
    )
    attribute: StringProperty(
        name="Attribute",
        default="",
        options=_SKIP,
        description="Point attribute whose corner values are interpolated",
    )
    output: StringProperty(
        name="Output",
        default="",
        options=_SKIP,
        description="Name of the attribute to write (empty: SurfaceColors, or <attribute>_surface)",
    )

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "source")
        me = context.active_object.data if context.active_object else None
        if self.source == "CORNERS":
            for i, item in enumerate(self.corner_colors):
                layout.prop(item, "color", text=f"Corner {i}")
        elif self.source == "COLOR_ATTRIBUTE" and me is not None:
            layout.prop_search(self, "color_attribute", me, "color_attributes")
        elif me is not None:
            layout.prop_search(self, "attribute", me, "attributes")
        layout.prop(self, "output")

    def run(self, context, progress):
        obj, geom, corners = self.polygon(context)
        me = obj.data
        n = len(corners)
        ours = ownership.owned(me) | {names.COLORS_ATTR}
        if self.source == "CORNERS":
            if len(self.corner_colors) not in (0, n):
                raise UserError(
                    f"Give {n} corner colors: {len(self.corner_colors)} corner colors given for a "
                    f"polygon with {n} corners"
                )
            base, dtype = None, "FLOAT_COLOR"
            out_name = self.output or names.COLORS_ATTR
        else:
            if self.source == "COLOR_ATTRIBUTE":
                src = self.color_attribute
                if not src:
                    act = me.color_attributes.active_color
                    src = act.name if act is not None else ""
                    if src in ours or names.is_reserved(src):
                        src = next(
                            (
                                a.name
                                for a in me.color_attributes
                                if a.name not in ours and not names.is_reserved(a.name)
                            ),
                            "",
                        )
                if not src or me.color_attributes.get(src) is None:
                    raise UserError(
                        f"Paint a color attribute or pick Corner Colors: '{obj.name}' has no color "
                        f"attribute '{src}'"
                    )
                out_name = self.output or names.COLORS_ATTR
            else:
                src = self.attribute
                if not src or me.attributes.get(src) is None:
                    raise UserError(
                        f"Name an existing point attribute: '{obj.name}' has no attribute '{src}'"
                    )
                out_name = self.output or f"{src}_surface"
            if out_name == src:
                raise UserError(f"Choose another output name: '{out_name}' is the source attribute")
        _check_output_name(me, out_name, ours)
        coords.check_writable(me, n)
        if self.source != "CORNERS":
            got = meshdata.point_values(me, src)
            if got is None:
                raise UserError(
                    f"Use a float, vector or color attribute: '{src}' is not on points or face "
                    "corners, or not a number type"
                )
            base, dtype = got
            dtype = {
                "BYTE_COLOR": "FLOAT_COLOR",
                "INT": "FLOAT",
                "INT8": "FLOAT",
                "BOOLEAN": "FLOAT",
                "INT32_2D": "FLOAT2",
                "QUATERNION": "FLOAT_COLOR",
            }.get(dtype, dtype)
            if self.source == "COLOR_ATTRIBUTE":
                dtype = "FLOAT_COLOR"
        res, fresh = coords.ensure(
            obj, geom, corners, None, None, progress, workers=preferences.get(context, "workers")
        )
        if self.source == "CORNERS":
            if len(self.corner_colors) == 0:
                for c in scene_objects.marker_palette(n):
                    self.corner_colors.add().color = c
            at_corners = np.array([tuple(c.color) for c in self.corner_colors], np.float64)
        else:
            at_corners = coords.corner_values(res, geom, base)
        width = meshdata.WIDTH[dtype]
        vals = np.asarray(core.interpolate(res.weights, at_corners), np.float64).reshape(
            len(res.vertices), -1
        )
        full = np.empty((geom.n_verts, width))
        if base is not None and base.shape[1] == width:
            full[:] = base
        else:
            full[:] = (0.8, 0.8, 0.8, 1.0)[:width] if width == 4 else 0.0
        full[res.vertices] = vals[:, :width]
        notes = []
        with object_mode(obj):
            if fresh:
                coords.write(obj, res)
            ownership.record(me, out_name)
            meshdata.write_point_attribute(me, out_name, dtype, full)
            if dtype == "FLOAT_COLOR":
                prev = ownership.activate_color(me, out_name)
                if prev and prev != out_name:
                    notes.append(
                        f"'{out_name}' is now the active color attribute (was '{prev}'; Clear gives it back)"
                    )
        self.report(
            {'INFO'},
            f"'{out_name}' interpolated on {len(res.vertices)} vertices" + "".join(f"; {t}" for t in notes),
        )
        return {'FINISHED'}


class MESH_OT_surface_coords_show(SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Show one coordinate as a heat map with iso-lines (red high, blue low) and draw the polygon's sides"
    )
    bl_idname = "mesh.surface_coords_show"
    bl_label = "Show Coordinate"
    needs_polygon = True

    checked = (("index", "whole", 0), ("iso_lines", "whole", 0, 200))
    index: IntProperty(
        name="Coordinate",
        default=0,
        soft_min=0,
        options=_SKIP,
        description="Number of the corner whose coordinate is shown",
    )
    iso_lines: IntProperty(
        name="Iso-lines",
        default=names.ISO_LINES,
        soft_min=0,
        soft_max=200,
        options=_SKIP,
        description="Iso-lines per unit of coordinate (unset: the preferences' choice)",
    )
    draw_sides: BoolProperty(
        name="Draw Sides",
        default=True,
        options=_SKIP,
        description="Add a curve object along the polygon's geodesic sides",
    )
    switch_viewport: BoolProperty(
        name="Switch Viewport",
        default=False,
        options=_SKIP,
        description="Switch the 3D view this runs from to attribute colors (Clear puts its shading back)",
    )
    use_material: BoolProperty(
        name="Heat Map Material",
        default=True,
        description="Draw the heat map and iso-lines per pixel through a material, for Material Preview "
        "and Rendered views",
    )

    def run(self, context, progress):
        self.use_pref(context, "iso_lines", "draw_sides")
        obj, geom, corners = self.polygon(context)
        if self.index >= len(corners):
            raise UserError(
                f"Pick a coordinate from 0 to {len(corners) - 1}: coordinate {self.index} does not "
                f"exist, the polygon has {len(corners)} corners"
            )
        me = obj.data
        coords.check_writable(me, len(corners))
        ownership.claim(me, names.PREVIEW_ATTR)
        workers = preferences.get(context, "workers")
        res, fresh = coords.ensure(obj, geom, corners, None, None, progress, workers=workers)
        sides, no_sides = None, ""
        if self.draw_sides:
            if not res.sides_known:  # stored without its sides
                res = coords.compute(
                    geom, corners, res.planar, res.tangent, progress, exact=res.exact, workers=workers
                )
                fresh = True
            try:
                sides = res.sides
            except core.SurfaceCoordsError as ex:
                no_sides = f": {ex}"
            if not sides:
                no_sides = "the geodesic sides are not drawn: they could not be traced" + no_sides
        colors = heatmap.heat_colors(res.dense(self.index), res.inside_mask(), geom.edges, self.iso_lines)
        with object_mode(obj):
            if fresh:
                coords.write(obj, res)
            ownership.record(me, names.PREVIEW_ATTR)
            meshdata.write_point_attribute(me, names.PREVIEW_ATTR, "FLOAT_COLOR", colors)
            prev = ownership.activate_color(me, names.PREVIEW_ATTR)
            heat_note = ""
            if self.use_material:
                had_decal = bool(
                    any(
                        s.link == "OBJECT" and s.material is not None and s.material.get(materials.DECAL_TAG)
                        for s in obj.material_slots
                    )
                )
                vals = res.dense(self.index)[res.vertices]
                lo, hi = heatmap.value_range(vals)
                mat = heatmap_material.build_heat_material(
                    obj, self.index, lo, hi, self.iso_lines, size=geom.size()
                )
                self.created.append(mat)
                heatmap_material.apply(obj, mat)
                heat_note = (
                    f"; material '{mat.name}' shows it (Material Preview, Rendered"
                    + ("; over the decal until Clear or Decal" if had_decal else "")
                    + "; Clear gives the "
                    "slots back)"
                )
            else:
                heatmap_material.remove(obj)
            if sides:
                scene_objects.draw_sides(context, obj, sides, 0.002 * geom.size())
            else:
                scene_objects.remove_helpers(obj, scene_objects.SIDES_KIND)
        switched = viewport.show_attribute_colors(context, obj) if self.switch_viewport else False
        notes = (
            [f"'{names.PREVIEW_ATTR}' is now the active color attribute (was '{prev}'; Clear gives it back)"]
            if prev and prev != names.PREVIEW_ATTR
            else []
        )
        if no_sides:
            notes.append(no_sides)
        if switched:
            notes.append("this view now shows attribute colors")
        where = (
            f"vertex {int(res.corners[self.index])}"
            if res.points is None
            else f"on face {int(res.points[self.index].face)}"
        )
        self.report(
            {'INFO'},
            f"Coordinate {self.index} of {res.n} shown (corner {self.index} is {where})"
            + heat_note
            + "".join(f"; {t}" for t in notes),
        )
        return {'FINISHED'}


def _farthest_points(points, k, first=0):
    k = min(k, len(points))
    if k <= 0:
        return np.zeros(0, np.int64)
    chosen = [first]
    d = np.linalg.norm(points - points[first], axis=1)
    for _ in range(k - 1):
        i = int(np.argmax(d))
        chosen.append(i)
        d = np.minimum(d, np.linalg.norm(points - points[i], axis=1))
    return np.asarray(chosen, np.int64)


def correspondence_pair(context):
    """(source, target, message): From = the selected object (receives the map), To = the active one."""
    dst = context.active_object
    others = [o for o in context.selected_objects if o is not dst]
    if len(others) != 1 or others[0].type != "MESH":
        return (
            None,
            dst,
            (
                f"Select exactly two mesh objects: first the one to map From (it receives the "
                f"data), then the one to map To last (active); {len(others) + 1} objects selected"
            ),
        )
    return others[0], dst, ""


def _check_still_there(*objs):
    """After a modal job: refuse to write when an object was deleted while it ran."""
    for o in objs:
        try:
            o.name
        except ReferenceError:
            raise UserError("Run it again: an object was deleted while Surface Coords computed") from None


class OBJECT_OT_surface_coords_correspond(SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Map the polygon of the selected object (From) onto that of the active object (To), "
        "optionally carrying an attribute over"
    )
    bl_idname = "object.surface_coords_correspond"
    bl_label = "Correspond Surfaces"
    modes = {"OBJECT"}
    background_job = True

    planar: _planar_prop()
    tangent: _tangent_prop()
    transfer: StringProperty(
        name="Transfer Attribute",
        default="",
        options=_SKIP,
        description="Point attribute of the To (active) object to carry over to the From "
        "object as surface_corr_<name>",
    )
    checked = (("marker_count", "whole", 0, 500), ("marker_size", "length"))
    marker_count: IntProperty(
        name="Markers",
        default=12,
        soft_min=0,
        soft_max=500,
        options=_SKIP,
        description="Marker pairs to add at corresponding points (unset: the preferences' choice)",
    )
    marker_size: FloatProperty(
        name="Marker Size",
        default=0.015,
        soft_min=1e-4,
        soft_max=1.0,
        options=_SKIP,
        description="Marker radius as a fraction of the From object's size",
    )

    @classmethod
    def poll(cls, context):
        if not super().poll(context):
            return False
        src, dst, msg = correspondence_pair(context)
        if src is None:
            cls.poll_message_set(msg)
            return False
        for o in (src, dst):
            if not _polygon_available(context, o):
                cls.poll_message_set(f"Give '{o.name}' a polygon first: " + selection.HOW_TO_SELECT)
                return False
        return True

    def steps(self, context):
        self.use_pref(context, "planar", "tangent", "marker_count", "marker_size")
        src, dst, msg = correspondence_pair(context)
        if src is None:
            raise UserError(msg)
        deps = context.evaluated_depsgraph_get()
        s_geom, d_geom = meshdata.Geometry(src, deps), meshdata.Geometry(dst, deps)
        s_corners = selection.stored_corners(src.data)
        d_corners = selection.stored_corners(dst.data)
        for o, c in ((src, s_corners), (dst, d_corners)):
            if c is None:
                raise UserError(f"Give '{o.name}' a polygon first: " + selection.HOW_TO_SELECT)
        if len(s_corners) != len(d_corners):
            raise UserError(
                f"Give both polygons the same number of corners: different corner counts, From "
                f"'{src.name}' has {len(s_corners)} corners, To '{dst.name}' has {len(d_corners)}"
            )
        me = src.data
        out = None
        src_vals = None
        if self.transfer:
            out = names.CORR_TRANSFER_PREFIX + self.transfer
            if (
                out in (names.CORR_VERTEX_ATTR, names.CORR_POINT_ATTR, names.CORR_INSIDE_ATTR)
                or len(out.encode()) > names.MAX_NAME
            ):
                raise UserError(
                    f"Transfer another attribute: '{self.transfer}' would be written as '{out}', "
                    "a name Surface Coords uses itself or one too long"
                )
            got = meshdata.point_values(dst.data, self.transfer)
            if got is None:
                raise UserError(
                    f"Name a point or face-corner attribute of To '{dst.name}': it has no '{self.transfer}'"
                )
            src_vals = got
        ownership.claim(
            me, names.CORR_VERTEX_ATTR, names.CORR_POINT_ATTR, names.CORR_INSIDE_ATTR, *([out] if out else [])
        )
        planar, tangent, workers = self.planar, self.tangent, preferences.get(context, "workers")

        def work(progress):
            return core.correspond(
                s_geom.vertices,
                s_geom.triangles,
                s_corners,
                d_geom.vertices,
                d_geom.triangles,
                d_corners,
                planar=planar,
                tangent=tangent,
                progress=progress,
                workers=workers,
            )

        m, context = yield work
        _check_still_there(src, dst)
        sv = np.asarray(m.source_vertices, np.int64)
        vert = np.full(s_geom.n_verts, -1, np.int32)
        vert[sv] = m.target_vertices
        point = np.zeros((s_geom.n_verts, 3))
        point[sv] = m.target_points
        # where the surfaces are not isometric a point can land outside the To polygon: say so
        inside = np.zeros(s_geom.n_verts, bool)
        inside[sv] = m.target_inside
        n_out = int(len(sv) - np.count_nonzero(m.target_inside))
        ownership.record(me, names.CORR_VERTEX_ATTR, names.CORR_POINT_ATTR, names.CORR_INSIDE_ATTR)
        meshdata.write_point_attribute(me, names.CORR_VERTEX_ATTR, "INT", vert)
        meshdata.write_point_attribute(me, names.CORR_POINT_ATTR, "FLOAT_VECTOR", point)
        meshdata.write_point_attribute(me, names.CORR_INSIDE_ATTR, "BOOLEAN", inside)
        if src_vals is not None:
            vals, dtype = src_vals
            tri = d_geom.triangles[np.asarray(m.target_faces, np.int64)]
            bary = np.asarray(m.target_barycentric, np.float64)
            mapped = np.einsum("rk,rkw->rw", bary, vals[tri])
            if dtype in ("INT", "BOOLEAN", "INT8"):
                mapped = vals[np.asarray(m.target_vertices, np.int64)]
                dtype = "FLOAT" if dtype != "INT" else "INT"
            dtype = {"BYTE_COLOR": "FLOAT_COLOR", "INT32_2D": "FLOAT2", "QUATERNION": "FLOAT_COLOR"}.get(
                dtype, dtype
            )
            full = np.zeros((s_geom.n_verts, meshdata.WIDTH[dtype]))
            full[sv] = mapped[:, : full.shape[1]]
            ownership.record(me, out)
            meshdata.write_point_attribute(me, out, dtype, full)
        scene_objects.remove_helpers(src, scene_objects.MARKERS_KIND, partners=True)
        scene_objects.remove_helpers(dst, scene_objects.MARKERS_KIND, partners=True)
        if self.marker_count > 0 and len(sv):
            pick = _farthest_points(s_geom.vertices[sv], self.marker_count)
            pal = scene_objects.marker_palette(len(pick))
            r = self.marker_size * s_geom.size()
            scene_objects.add_markers(context, src, s_geom.vertices[sv[pick]], pal, r, "source", partner=dst)
            scene_objects.add_markers(
                context, dst, np.asarray(m.target_points)[pick], pal, r, "target", partner=src
            )
        self.report(
            {'WARNING'} if n_out else {'INFO'},
            f"{len(sv)} vertices of '{src.name}' (From) mapped onto '{dst.name}' (To)"
            + (
                f"; {n_out} land outside To's polygon (the surfaces differ there; "
                f"'{names.CORR_INSIDE_ATTR}' is False for them)"
                if n_out
                else ""
            )
            + (f"; '{out}' carried over" if out else ""),
        )
        return {'FINISHED'}


classes = (
    SurfaceCoordsCornerColor,
    SurfaceCoordsCornerVertex,
    SurfaceCoordsCornerLocation,
    MESH_OT_surface_coords_compute,
    MESH_OT_surface_coords_set_polygon,
    MESH_OT_surface_coords_reorder,
    MESH_OT_surface_coords_clear,
    MESH_OT_surface_coords_decal,
    MESH_OT_surface_coords_colors,
    MESH_OT_surface_coords_show,
    OBJECT_OT_surface_coords_correspond,
)
