# SPDX-License-Identifier: GPL-3.0-or-later
"""Bake Decals (``object.surface_coords_bake_decals``) and Bake Colors
(``object.surface_coords_bake_colors``).

Headless and from scripts the bake runs synchronously. With a window, Cycles' bake runs as Blender's
own job (its progress bar in the status bar) and a modal handler of ours waits for it: Esc cancels
(Blender's job stops on Esc only), and nothing is written. The second pass of a transparent bake runs on the
timer, synchronously (Blender's bake job would take the Esc key before us).
"""

import bpy
from bpy.props import BoolProperty, EnumProperty, IntProperty, StringProperty

from .. import jobs, names, ownership
from ..errors import UserError
from ..outputs import bake, bake_decals, bake_material, heatmap_material, materials, mesh_decal, scene_objects
from . import base

_SKIP = {'SKIP_SAVE'}
BACKGROUNDS = [
    ("LOOK", "Object and Decals", "The object's own color with every decal laid over it"),
    ("TRANSPARENT", "Decals Only", "Only the decals, on a transparent background"),
]
COLOR_SOURCES = [
    ("ATTRIBUTE", "Color Attribute", "A color attribute Surface Coords wrote (SurfaceColors by default)"),
    ("HEAT_MAP", "Heat Map", "The heat map Show draws, iso-lines included"),
]


def _check_mesh(obj):
    if len(obj.data.polygons) == 0:
        raise UserError(f"'{obj.name}' has no faces to bake: add faces, or pick a mesh object that has some")
    if not obj.visible_get():
        raise UserError(f"Show '{obj.name}' in the viewport first: Cycles bakes only visible objects")


def shown_materials(obj) -> list:
    """The material each slot shows (after a bake that replaced them: what the baked ones stand in for)."""
    if bake_material.SLOTS_PROP in obj:
        links = list(obj[bake_material.SLOTS_PROP])
        ptrs = obj[bake_material.SLOT_MATERIALS_PROP]
        got = [
            ptrs.get(str(i)) if i < len(links) and links[i] == "OBJECT" else s.material
            for i, s in enumerate(obj.material_slots)
        ]
    else:
        got = [s.material for s in obj.material_slots]
    return got


def has_material_decal(obj) -> bool:
    return any(m is not None and m.get(materials.DECAL_TAG) for m in shown_materials(obj))


def decal_sources(obj) -> tuple:
    """What Bake Decals bakes on ``obj``: (the material each slot shows (:func:`shown_materials`), the
    mesh decals laid over them, notes on mesh decals left out); UserError when it shows no decal."""
    meshes, notes = bake_decals.baked_mesh_decals(obj)
    if not (meshes or has_material_decal(obj)):
        raise UserError(
            f"Place a decal on '{obj.name}' first (Place Decal or Decal): it shows none to bake"
            + "".join(f"; {n}" for n in notes)
        )
    return shown_materials(obj), meshes, notes


def color_sources(obj) -> list:
    """What Bake Colors can bake on ``obj``: the colour attributes Surface Coords wrote (names), then
    "HEAT_MAP" when the heat map is shown."""
    ours = ownership.owned(obj.data)
    got = [a.name for a in obj.data.color_attributes if a.name in ours]
    if any(m is not None and m.get(heatmap_material.HEAT_TAG) for m in shown_materials(obj)):
        got.append("HEAT_MAP")
    return got


def draw_buttons(layout, obj) -> None:
    """The panel's bake buttons: each drawn when there is something to bake (else a hint)."""
    if obj is None or obj.type != "MESH":
        return
    row = layout.row(align=True)
    # one pass over the objects per redraw (a user-hidden mesh decal gets Bake Decals' refusal)
    decals = has_material_decal(obj) or bool(scene_objects.find_helpers(obj, mesh_decal.KIND))
    if decals:
        row.operator("object.surface_coords_bake_decals", text="Bake Decals", icon="RENDER_STILL")
    colors = color_sources(obj)
    if colors:
        op = row.operator("object.surface_coords_bake_colors", text="Bake Colors", icon="RENDER_STILL")
        op.source = "HEAT_MAP" if colors == ["HEAT_MAP"] else "ATTRIBUTE"
        if op.source == "ATTRIBUTE":
            op.attribute = names.COLORS_ATTR if names.COLORS_ATTR in colors else colors[0]
    if not (colors or decals):
        layout.label(text="Bake: place a decal, or run Interpolate Colors or Visualize Coordinate first")


def draw_redo(layout, op, obj) -> None:
    """A bake's redo panel: ``op.redo_rows`` in order, the UV map and attribute searched on ``obj``."""
    layout.use_property_split = True
    for p in op.redo_rows:
        if p == "uv_map" and obj is not None:
            layout.prop_search(op, "uv_map", obj.data, "uv_layers")
        elif p == "attribute" and obj is not None:
            layout.prop_search(op, "attribute", obj.data, "color_attributes")
        else:
            layout.prop(op, p)


def bake_pass(job, i, invoke) -> set:
    """Run Cycles' bake of pass ``i`` of ``job`` (as Blender's job with ``invoke``, else at once and its
    pixels kept). Returns what ``object.bake`` returned."""
    job.start_pass(i)
    try:
        got = bpy.ops.object.bake('INVOKE_DEFAULT' if invoke else 'EXEC_DEFAULT', **job.bake_args())
    except RuntimeError as ex:
        raise UserError(f"Cycles could not bake '{job.obj.name}': {str(ex).strip()}") from None
    if not invoke:
        if 'FINISHED' not in got:
            raise UserError(f"Cycles could not bake '{job.obj.name}' (the bake returned {sorted(got)})")
        job.end_pass(i)
    return got


def report_text(job, img, notes) -> str:
    """The report of a finished bake of ``job`` into ``img``, with the job's notes, then ``notes``."""
    made = (
        [job.uv_note + f": baked on a new UV map '{job.made_uv}' from Smart UV Project"]
        if job.made_uv
        else []
    )
    where = (
        f"saved as {img.filepath_raw}"
        if img.packed_file is None and img.filepath_raw
        else "packed into the file"
    )
    return (
        f"Baked '{job.obj.name}' into '{img.name}' ({job.resolution} x {job.resolution}, UV map "
        f"'{job.uv_name}', {where})" + "".join(f"; {n}" for n in made + job.notes + notes)
    )


def add_bake_hooks(events: set) -> tuple:
    """Blender's bake-complete and bake-cancel handlers that add "complete" / "cancel" to ``events``;
    returns them for :func:`remove_bake_hooks`."""

    def complete(*_args):
        events.add("complete")

    def cancelled(*_args):
        events.add("cancel")

    hooks = (
        (bpy.app.handlers.object_bake_complete, complete),
        (bpy.app.handlers.object_bake_cancel, cancelled),
    )
    for lst, fn in hooks:
        lst.append(fn)
    return hooks


def remove_bake_hooks(hooks) -> tuple:
    """Remove the handlers :func:`add_bake_hooks` added; returns an empty tuple."""
    for lst, fn in hooks:
        if fn in lst:
            lst.remove(fn)
    return ()


def replaced_note(made) -> str:
    return f"its slots show {', '.join(repr(m.name) for m in made[:3])} (Clear gives your materials back)"


class _BakeOperator(base.SurfaceCoordsOperator):
    """Shared by both bakes: options, the synchronous run and the modal wait for Blender's bake job."""

    reads_selection = False
    needs_geodesics = False

    resolution: IntProperty(
        name="Resolution",
        default=2048,
        soft_min=16,
        soft_max=8192,
        description="Width and height of the baked image in pixels",
    )
    margin: IntProperty(
        name="Margin",
        default=16,
        soft_min=0,
        soft_max=64,
        subtype='PIXEL',
        description="Pixels the bake extends past the UV islands' borders, so seams show no gap",
    )
    samples: IntProperty(
        name="Samples",
        default=4,
        soft_min=1,
        soft_max=256,
        description="Cycles samples per pixel (more: smoother decal edges and iso-lines)",
    )
    uv_map: StringProperty(
        name="UV Map",
        default="",
        options=_SKIP,
        description="UV map to bake on (empty: the active render UV map, or a new one from Smart UV Project)",
    )
    replace_material: BoolProperty(
        name="Replace Material",
        default=False,
        description="Show the baked image through new '(Baked)' materials, which export cleanly "
        "(Clear gives yours back)",
    )

    suffix = bake.IMAGE_SUFFIX
    checked = (
        ("resolution", "whole", 1, bake.MAX_RESOLUTION),
        ("margin", "whole", 0, 1024),
        ("samples", "whole", 1, 4096),
    )

    def make_bake(self, context) -> "bake.Bake":
        raise NotImplementedError

    def draw(self, context):
        draw_redo(self.layout, self, context.active_object)

    def run(self, context, progress):
        job = self._job_bake = self.make_bake(context)
        try:
            job.begin()
            for i in range(len(job.passes)):
                progress(i / len(job.passes))
                bake_pass(job, i, invoke=False)
            return self._done(job)
        except BaseException:
            job.abort()
            raise

    def _done(self, job):
        img = job.finish()
        self.report({'INFO'}, report_text(job, img, self.after(context=None, job=job, image=img)))
        return {'FINISHED'}

    def after(self, context, job, image) -> list:
        """What to do with the result beyond the image (notes for the report)."""
        return []

    # ---- with a window: Blender's bake job, and our wait for it ----

    def invoke(self, context, event):
        if not base.has_window(context):
            return self.execute(context)
        self._events = set()
        self._esc = False
        self._timer = None
        job = None
        try:
            self._enter(context)
            job = self._job_bake = self.make_bake(context)
            job.begin()
            self._hooks = add_bake_hooks(self._events)
            self._pass = 0
            self._launch(context)
        except Exception as ex:
            self._hooks = remove_bake_hooks(getattr(self, "_hooks", ()))
            if job is not None:
                job.abort()
            self._restore()
            return self._failed(ex)
        wm = context.window_manager
        self._workspace, self._area = context.workspace, context.area
        self._timer = wm.event_timer_add(0.2, window=context.window)
        wm.modal_handler_add(self)  # after the bake's own handler: Esc reaches us first
        self._texts(f"{self.bl_label}: baking (Esc to cancel)")
        return {'RUNNING_MODAL'}

    def _launch(self, context):
        """Start the current pass as Blender's bake job (tests run it synchronously instead)."""
        self._events.clear()
        got = bake_pass(self._job_bake, self._pass, invoke=True)
        if 'FINISHED' in got:  # Blender baked it right away
            self._events.add("complete")
        elif 'RUNNING_MODAL' not in got:
            raise UserError(
                f"Cycles could not bake '{self._job_bake.obj.name}' (the bake returned {sorted(got)})"
            )

    def modal(self, context, event):
        if event.type == 'ESC' and event.value == 'PRESS':
            self._esc = True  # and on to the bake job, which stops (only Esc stops it)
            self._texts(f"{self.bl_label}: cancelling...")
            return {'PASS_THROUGH'}
        if event.type != 'TIMER':
            # looking around is fine; edits are held back (the slots show the bake's materials until it ends)
            return {'PASS_THROUGH'} if event.type in base.NAVIGATION else {'RUNNING_MODAL'}
        if bpy.app.is_job_running("OBJECT_BAKE"):
            return {'PASS_THROUGH'}
        job = self._job_bake
        try:
            if self._esc or "cancel" in self._events:
                raise jobs.Cancelled("cancelled")
            if "complete" not in self._events:
                raise UserError(f"Cycles' bake of '{job.obj.name}' stopped without a result: see the console")
            job.end_pass(self._pass)
            for i in range(self._pass + 1, len(job.passes)):
                bake_pass(job, i, invoke=False)
            result = self._done(job)
        except Exception as ex:
            job.abort()
            result = self._failed(ex)
        self._end(context)
        return self._succeeded(result) if 'FINISHED' in result else result

    def cancel(self, context):
        """Blender ends the modal run (file loaded, window closed): give everything back, write nothing."""
        job = getattr(self, "_job_bake", None)
        if job is not None:
            job.abort()
        self._end(context)

    def _end(self, context):
        self._hooks = remove_bake_hooks(getattr(self, "_hooks", ()))
        if self._timer is not None:
            context.window_manager.event_timer_remove(self._timer)
            self._timer = None
            self._texts(None)
        self._restore()


class OBJECT_OT_surface_coords_bake_decals(_BakeOperator, bpy.types.Operator):
    bl_description = (
        "Bake the object's look with its decals into a new image on its own UV map, for glTF, game "
        "engines and printing"
    )
    bl_idname = "object.surface_coords_bake_decals"
    bl_label = "Bake Decals"
    redo_rows = ("resolution", "margin", "samples", "uv_map", "background", "replace_material")

    background: EnumProperty(
        name="Background",
        items=BACKGROUNDS,
        default="LOOK",
        description="What the image shows under the decals",
    )
    replace_material: BoolProperty(
        name="Replace Material",
        default=False,
        description="Show the baked image through new '(Baked)' materials and hide the baked mesh decals, "
        "which would show twice (Clear gives both back)",
    )

    def make_bake(self, context):
        obj = context.active_object
        _check_mesh(obj)
        sources, meshes, notes = decal_sources(obj)
        job = bake.Bake(
            context,
            obj,
            sources,
            resolution=self.resolution,
            margin=self.margin,
            samples=self.samples,
            uv_map=self.uv_map,
            transparent=self.background == "TRANSPARENT",
            mesh_decals=meshes,
        )
        job.notes = (
            [f"mesh decals {', '.join(repr(ob.name) for ob, _ in meshes)} laid over"] if meshes else []
        ) + notes
        return job

    def after(self, context, job, image):
        if not self.replace_material:
            return []
        made = bake_material.replace_with_baked(job.obj, image, job.uv_name, job.transparent)
        notes = [replaced_note(made)]
        hidden = bake_material.hide_baked_decals([ob for ob, _ in job.mesh_decals])
        if hidden:
            notes.append(
                f"the mesh decals {', '.join(repr(n) for n in hidden)} are hidden, not to show twice (glTF "
                "exports hidden objects too: tick Include > Visible Objects; Clear shows them again)"
            )
        return notes


class OBJECT_OT_surface_coords_bake_colors(_BakeOperator, bpy.types.Operator):
    bl_description = (
        "Bake a color attribute Surface Coords wrote, or the heat map, into a new image on the "
        "object's own UV map"
    )
    bl_idname = "object.surface_coords_bake_colors"
    bl_label = "Bake Colors"
    redo_rows = ("source", "attribute", "resolution", "margin", "samples", "uv_map", "replace_material")

    source: EnumProperty(name="Source", items=COLOR_SOURCES, default="ATTRIBUTE", description="What to bake")
    attribute: StringProperty(
        name="Attribute",
        default="",
        options=_SKIP,
        description="Color attribute to bake (empty: SurfaceColors, or the active one Surface Coords wrote)",
    )

    def _attribute(self, obj) -> str:
        me = obj.data
        ours = ownership.owned(me)
        name = self.attribute
        if not name:
            act = me.color_attributes.active_color
            name = (
                names.COLORS_ATTR
                if me.color_attributes.get(names.COLORS_ATTR) is not None
                else (act.name if act is not None and act.name in ours else "")
            )
        ca = me.color_attributes.get(name) if name else None
        if ca is None or name not in ours:
            wrote = sorted(a.name for a in me.color_attributes if a.name in ours)
            raise UserError(
                f"Run Colors first, or name a color attribute Surface Coords wrote on '{obj.name}' "
                f"({', '.join(repr(w) for w in wrote) or 'none yet'}): "
                + (f"'{name}' is not one" if name else "there is none")
            )
        return name

    def make_bake(self, context):
        obj = context.active_object
        _check_mesh(obj)
        if self.source == "HEAT_MAP":
            heat = heatmap_material.heat_materials(obj)
            if not heat:
                raise UserError(
                    f"Show a coordinate on '{obj.name}' first (Show): it shows no heat map to bake"
                )
            sources, suffix = [heat[0]], " HeatMap" + bake.IMAGE_SUFFIX
        else:
            name = self._attribute(obj)
            sources, suffix = [name], f" {name}" + bake.IMAGE_SUFFIX
        return bake.Bake(
            context,
            obj,
            sources,
            resolution=self.resolution,
            margin=self.margin,
            samples=self.samples,
            uv_map=self.uv_map,
            suffix=suffix,
        )

    def after(self, context, job, image):
        if not self.replace_material:
            return []
        made = bake_material.replace_with_baked(job.obj, image, job.uv_name)
        return [replaced_note(made)]


classes = (OBJECT_OT_surface_coords_bake_decals, OBJECT_OT_surface_coords_bake_colors)
