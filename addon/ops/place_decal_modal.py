# SPDX-License-Identifier: GPL-3.0-or-later
"""Place Decal (click on the surface): an interactive operator that places a decal where the user clicks.

The mouse is ray-cast into the scene (``view3d_utils`` from the region to the view ray, then
``Scene.ray_cast`` on the evaluated objects); over the active mesh the decal's outline is drawn under
the cursor with the ``gpu`` module: its width x height rectangle (or the regular polygon) in the tangent
plane there, turned from the object's X axis as Place Decal turns it. A left click places it through
Place Decal (its checks, outputs and report); the wheel or ``[`` / ``]`` change the size, Ctrl+wheel the
rotation; Esc or right-click cancel with nothing written. The header shows the keys.
"""

import math

import bpy
import numpy as np
from bpy.props import FloatVectorProperty, StringProperty

from ..errors import UserError
from ..outputs import decal_records
from . import base, decal_image
from .decal_shape import DecalShape

#: each wheel step or bracket key scales the decal by this factor
SIZE_STEP = 1.1
#: each Ctrl+wheel step turns the decal by this angle (radians)
ROTATION_STEP = math.radians(5.0)
_NAVIGATION = {'MIDDLEMOUSE', 'TRACKPADPAN', 'TRACKPADZOOM', 'MOUSEROTATE', 'NDOF_MOTION'}
_MOVES = {'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE'}


def outline(center, normal, x_axis, width, height, rotation, sides=4, lift=0.0):
    """World points (K + 1, 3) of the decal's closed outline in the tangent plane at ``center``: the
    width x height rectangle (``sides`` 4; else the regular polygon of diameter ``width``), its width
    axis ``x_axis`` projected onto the plane and turned by ``rotation`` (radians) about ``normal``;
    lifted by ``lift`` (world units) along the normal so that it is not hidden by the surface."""
    n = np.asarray(normal, np.float64)
    n = n / (np.linalg.norm(n) or 1.0)
    t = np.asarray(x_axis, np.float64) - np.dot(x_axis, n) * n
    if np.linalg.norm(t) < 1e-9:  # the X axis is the normal: any tangent will do
        t = np.cross(n, [0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.cross(n, [0.0, 1.0, 0.0])
    t /= np.linalg.norm(t)
    u = math.cos(rotation) * t + math.sin(rotation) * np.cross(n, t)
    v = np.cross(n, u)
    if int(sides) == 4:
        xy = np.array([(-1, -1), (1, -1), (1, 1), (-1, 1)], np.float64) * (width / 2, height / 2)
    else:
        a = 2 * np.pi * np.arange(int(sides)) / int(sides)
        xy = np.c_[np.cos(a), np.sin(a)] * (width / 2)
    pts = np.asarray(center, np.float64) + xy[:, :1] * u + xy[:, 1:] * v + lift * n
    return np.vstack([pts, pts[:1]])


def ray_cast(context, xy):
    """(location, normal, object) of the first surface under region pixel ``xy``, or None: the view ray
    of ``context.region`` / ``context.region_data`` cast on the evaluated scene."""
    from bpy_extras import view3d_utils

    region, rv3d = context.region, context.region_data
    if region is None or rv3d is None:
        return None
    origin = view3d_utils.region_2d_to_origin_3d(region, rv3d, xy)
    direction = view3d_utils.region_2d_to_vector_3d(region, rv3d, xy)
    hit, loc, normal, _face, obj, _matrix = context.scene.ray_cast(
        context.evaluated_depsgraph_get(), origin, direction
    )
    if not hit:
        return None
    return np.array(loc, np.float64), np.array(normal, np.float64), obj


def _draw_outline(op, _context):
    """POST_VIEW draw callback: the outline under the cursor (nothing when off the active mesh)."""
    pts = op.outline_points
    if pts is None:
        return
    import gpu
    from gpu_extras.batch import batch_for_shader

    shader = gpu.shader.from_builtin('UNIFORM_COLOR')
    batch = batch_for_shader(shader, 'LINE_STRIP', {"pos": [tuple(p) for p in pts]})
    gpu.state.line_width_set(2.0)
    gpu.state.depth_test_set('NONE')
    shader.bind()
    shader.uniform_float("color", (1.0, 0.6, 0.1, 1.0))
    batch.draw(shader)
    gpu.state.line_width_set(1.0)


class MESH_OT_surface_coords_place_decal_click(DecalShape, base.SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Place a decal where you click on the active mesh, its outline following the mouse (wheel: size)"
    )
    bl_idname = "mesh.surface_coords_place_decal_click"
    bl_label = "Place Decal (click on the surface)"
    reads_selection = False
    # a redo re-places at the clicked point with what the user tunes
    redo_rows = ("shape", "sides", "width", "height", "rotation", "output", "image_name")

    location: FloatVectorProperty(
        options=base.SCRIPT_ONLY,
        name="Location",
        size=3,
        subtype='TRANSLATION',
        unit='LENGTH',
        description="World-space point that was clicked",
    )
    image_name: StringProperty(
        options=base.SKIP,
        name="Image",
        default="",
        description="Image to show (empty: the panel's image, else a generated color grid)",
    )

    # ---- interactive run ----

    def invoke(self, context, event):
        if not base.has_window(context) or context.area is None or context.area.type != 'VIEW_3D':
            self.report({'ERROR'}, "Run it from a 3D Viewport: it places the decal where you click")
            return {'CANCELLED'}
        if not self.image_name:
            img = decal_image.chosen(context)
            self.image_name = img.name if img is not None else ""
        self.outline_points = None
        self._area = context.area
        self._handle = bpy.types.SpaceView3D.draw_handler_add(
            _draw_outline, (self, context), 'WINDOW', 'POST_VIEW'
        )
        context.window_manager.modal_handler_add(self)
        self._follow(context, event)
        return {'RUNNING_MODAL'}

    def _header(self):
        size = (
            f"{self.width:.3g} wide" if self.shape == "POLYGON" else f"{self.width:.3g} x {self.height:.3g}"
        )
        return (
            f"Place Decal {size}, {math.degrees(self.rotation):.0f} deg: click to place, Wheel or [ ] size, "
            "Ctrl+Wheel rotation, Esc or right-click cancel"
        )

    def _follow(self, context, event):
        """Ray-cast the mouse; the outline goes under it while it is over the active mesh."""
        got = ray_cast(context, (event.mouse_region_x, event.mouse_region_y))
        obj = context.active_object
        self.hit = None
        self.outline_points = None
        if got is not None and obj is not None and got[2] is not None and got[2].name == obj.name:
            loc, normal, _ = got
            self.hit = loc
            m = np.array(obj.matrix_world, dtype=np.float64)
            sides = int(self.sides) if self.shape == "POLYGON" else 4
            h = self.width if self.shape == "POLYGON" else self.height
            lift = 0.01 * max(self.width, h)
            self.outline_points = outline(loc, normal, m[:3, 0], self.width, h, self.rotation, sides, lift)
        self._area.header_text_set(
            self._header() if self.hit is not None else self._header() + " (point at the active mesh)"
        )
        self._area.tag_redraw()

    def _scale(self, factor):
        self.width *= factor
        self.height *= factor

    def modal(self, context, event):
        t, press = event.type, event.value == 'PRESS'
        if t in {'ESC', 'RIGHTMOUSE'} and press:
            self._end(context)
            self.report({'INFO'}, "Place Decal cancelled: nothing was written")
            return {'CANCELLED'}
        if t == 'LEFTMOUSE' and press:
            self._follow(context, event)
            if self.hit is None:
                return {'RUNNING_MODAL'}  # a click beside the mesh: keep going
            self.location = tuple(float(x) for x in self.hit)
            self._end(context)
            return self.place(context)
        if t in {'WHEELUPMOUSE', 'WHEELDOWNMOUSE'} and event.ctrl:
            self.rotation += ROTATION_STEP if t == 'WHEELUPMOUSE' else -ROTATION_STEP
        elif t in {'WHEELUPMOUSE', 'RIGHT_BRACKET'} and press:
            self._scale(SIZE_STEP)
        elif t in {'WHEELDOWNMOUSE', 'LEFT_BRACKET'} and press:
            self._scale(1 / SIZE_STEP)
        elif t in _NAVIGATION:
            return {'PASS_THROUGH'}
        elif t not in _MOVES:
            return {'RUNNING_MODAL'}
        self._follow(context, event)
        return {'RUNNING_MODAL'}

    def _end(self, context):
        handle = getattr(self, "_handle", None)
        if handle is not None:
            bpy.types.SpaceView3D.draw_handler_remove(handle, 'WINDOW')
            self._handle = None
        try:
            self._area.header_text_set(None)
            self._area.tag_redraw()
        except (AttributeError, ReferenceError):
            pass  # the area was closed meanwhile
        self.outline_points = None

    def cancel(self, context):
        """Blender ends the modal run (file loaded, window closed): nothing is written."""
        self._end(context)

    # ---- the placement (the click, and redo) ----

    def execute(self, context):
        return self.place(context)

    def place(self, context):
        """Place Decal at ``location`` with these settings; its refusal is this operator's."""
        self.created = []
        kw = dict(
            use_cursor=False,
            location=tuple(self.location),
            shape=self.shape,
            sides=self.sides,
            width=self.width,
            height=self.height,
            rotation=self.rotation,
            output=self.output,
        )
        if self.image_name:
            kw["image_name"] = self.image_name
        try:
            bpy.ops.mesh.surface_coords_place_decal('EXEC_DEFAULT', **kw)
        except RuntimeError as ex:
            text = str(ex).strip()
            return self._failed(UserError(text[len("Error: ") :] if text.startswith("Error: ") else text))
        obj = context.active_object
        k = decal_records.last_decal(obj.data)
        self.report({'INFO'}, f"Decal {k} placed on '{obj.name}' where you clicked")
        return {'FINISHED'}


classes = (MESH_OT_surface_coords_place_decal_click,)
