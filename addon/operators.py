# SPDX-License-Identifier: GPL-3.0-or-later
"""Operators. Their ``bl_idname``s are a stable scripting interface: keep them."""
import contextlib
import os
import traceback

import bpy
import numpy as np
from bpy.props import BoolProperty, CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty, \
    IntProperty, StringProperty

from .. import core
from . import coords, heatmap, materials, meshdata, names, preferences, scene_objects, selection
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


class SurfaceCoordsOperator:
    """Shared behaviour: poll on an active mesh in Edit or Object Mode, errors reported, nothing written."""

    bl_options = {'REGISTER', 'UNDO'}
    modes = {"EDIT_MESH", "OBJECT"}
    reads_selection = True

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        if obj is None:
            cls.poll_message_set("No active object: select a mesh object")
            return False
        if obj.type != "MESH":
            cls.poll_message_set(f"Active object '{obj.name}' is a {obj.type.lower()}, not a mesh: "
                                 "select a mesh object")
            return False
        if context.mode not in cls.modes:
            wanted = " or ".join(sorted("Edit Mode" if m == "EDIT_MESH" else "Object Mode" for m in cls.modes))
            cls.poll_message_set(f"Switch to {wanted} (now in {context.mode.replace('_', ' ').title()})")
            return False
        return True

    def use_pref(self, context, *props):
        for p in props:
            if not self.properties.is_property_set(p):
                setattr(self, p, preferences.get(context, p))

    def execute(self, context):
        progress = Progress(context)
        obj = context.active_object
        was_edit = obj is not None and obj.mode == "EDIT"
        self.selected = None
        try:
            if was_edit:
                # read the selection while in Edit Mode, then work (and write) in Object Mode
                obj.update_from_editmode()
                if self.reads_selection:
                    self.selected = selection.selected_polygon(obj)
                bpy.ops.object.mode_set(mode="OBJECT")
            return self.run(context, progress)
        except (UserError, core.SurfaceCoordsError) as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        except Exception as ex:  # a bug: say so instead of leaving a half-done result
            traceback.print_exc()
            self.report({'ERROR'}, f"Surface Coords failed unexpectedly ({type(ex).__name__}: {ex}); "
                                   "please report this with the file")
            return {'CANCELLED'}
        finally:
            progress.end()
            if was_edit and obj.mode != "EDIT":
                bpy.ops.object.mode_set(mode="EDIT")

    def polygon(self, context):
        obj = context.active_object
        geom = meshdata.Geometry(obj)
        corners = self.selected if self.selected is not None else coords.stored_or_error(obj)
        return obj, geom, corners


def _planar_prop():
    return EnumProperty(name="Planar Coordinates", items=preferences.PLANAR_ITEMS, default="mean_value",
                        options=_SKIP, description="Planar coordinates lifted onto the surface "
                        "(default from the preferences)")


def _tangent_prop():
    return EnumProperty(name="Tangent Mode", items=preferences.TANGENT_ITEMS, default="project", options=_SKIP,
                        description="How geodesic directions reach the tangent plane (default from the preferences)")


class MESH_OT_surface_coords_compute(SurfaceCoordsOperator, bpy.types.Operator):
    """Compute barycentric coordinates on the surface for the selected polygon (Edit Mode: the selected
    corners in click order or a closed edge loop; Object Mode: the stored polygon)"""
    bl_idname = "mesh.surface_coords_compute"
    bl_label = "Compute Surface Coordinates"

    planar: _planar_prop()
    tangent: _tangent_prop()
    exact: BoolProperty(name="Exact Directions", default=False,
                        description="Shoot every geodesic onto its corner so that each direction is exact "
                        "(slower: cost grows with the polygon's size in edges)")

    def run(self, context, progress):
        self.use_pref(context, "planar", "tangent")
        obj, geom, corners = self.polygon(context)
        res = coords.compute(geom, corners, self.planar, self.tangent, progress, exact=self.exact,
                             workers=preferences.get(context, "workers"))
        with object_mode(obj):
            coords.write(obj, res)
        self.report({'INFO'}, f"{res.n} corners: coordinates on {len(res.vertices)} vertices "
                              f"({self.planar.replace('_', ' ')}, {self.tangent})")
        return {'FINISHED'}


class MESH_OT_surface_coords_set_polygon(SurfaceCoordsOperator, bpy.types.Operator):
    """Store the selected corners (click order or closed edge loop) as the polygon, without computing"""
    bl_idname = "mesh.surface_coords_set_polygon"
    bl_label = "Set Polygon from Selection"
    modes = {"EDIT_MESH"}

    def run(self, context, progress):
        obj = context.active_object
        corners = self.selected
        if corners is None:
            raise UserError("Nothing is selected: " + selection.HOW_TO_SELECT)
        with object_mode(obj):
            coords.store_corners(obj, corners)
        self.report({'INFO'}, f"Polygon with {len(corners)} corners stored")
        return {'FINISHED'}


class MESH_OT_surface_coords_clear(SurfaceCoordsOperator, bpy.types.Operator):
    """Remove everything Surface Coords added to the active mesh (attributes, UV map, materials, helpers)"""
    bl_idname = "mesh.surface_coords_clear"
    bl_label = "Clear Surface Coordinates"
    reads_selection = False

    def run(self, context, progress):
        obj = context.active_object
        with object_mode(obj):
            me = obj.data
            for name in [a.name for a in me.attributes]:
                if (name in (names.CORNER_ATTR, names.INSIDE_ATTR, names.COLORS_ATTR, names.PREVIEW_ATTR,
                             names.CORR_VERTEX_ATTR, names.CORR_POINT_ATTR)
                        or names.COORD_RE.match(name) or name in list(me.get("surface_coords_outputs", []))):
                    meshdata.remove_attribute(me, name)
            uv = me.uv_layers.get(names.DECAL_UV)
            if uv is not None:
                me.uv_layers.remove(uv)
            for key in (names.STATE_PROP, "surface_coords_outputs"):
                if key in me:
                    del me[key]
            materials.remove_decal(obj)
            scene_objects.remove_helpers(obj, scene_objects.SIDES_KIND)
            scene_objects.remove_helpers(obj, scene_objects.MARKERS_KIND)
        return {'FINISHED'}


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


class MESH_OT_surface_coords_decal(SurfaceCoordsOperator, bpy.types.Operator):
    """Lay an image on the surface inside the polygon: writes the UV map 'SurfaceDecal' (a quad maps to
    the unit square, an n-gon to a regular n-gon) and a material showing the image over the object's look"""
    bl_idname = "mesh.surface_coords_decal"
    bl_label = "Surface Decal"

    rotation: FloatProperty(name="Rotation", subtype='ANGLE', default=0.0, description="Rotate the decal")
    flip: BoolProperty(name="Flip", default=False, description="Mirror the decal")
    scale: FloatProperty(name="Scale", default=1.0, min=1e-3, soft_max=10.0,
                         description="Decal size (1: the image fills the polygon)")
    image_name: StringProperty(name="Image", default="", description="Existing image to use (empty: generated grid)")
    image_path: StringProperty(name="Image File", subtype='FILE_PATH', default="",
                               description="Image file to load (used when no existing image is chosen)")
    use_material: BoolProperty(name="Material", default=True,
                               description="Show the image through decal copies of the object's materials")
    set_active: BoolProperty(name="Make UV Map Active", default=True,
                             description="Make 'SurfaceDecal' the active UV map (texture painting, viewport)")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "rotation")
        layout.prop(self, "flip")
        layout.prop(self, "scale")
        layout.prop_search(self, "image_name", bpy.data, "images")
        layout.prop(self, "image_path")
        layout.prop(self, "use_material")
        layout.prop(self, "set_active")

    def image(self, context):
        if self.image_name:
            img = bpy.data.images.get(self.image_name)
            if img is None:
                raise UserError(f"No image named '{self.image_name}': pick an existing image or give a file path")
            return img
        if self.image_path:
            path = bpy.path.abspath(self.image_path)
            if not os.path.isfile(path):
                raise UserError(f"Image file '{self.image_path}' not found: give the path of an image file")
            try:
                return bpy.data.images.load(path, check_existing=True)
            except RuntimeError as ex:
                raise UserError(f"Cannot load image '{self.image_path}' ({ex}): use a PNG, JPEG or EXR file")
        size = preferences.get(context, "decal_image_size")
        img = bpy.data.images.get("SurfaceDecal Grid")
        if img is None or tuple(img.size) != (size, size):
            img = bpy.data.images.new("SurfaceDecal Grid", size, size, alpha=True)
            img.generated_type = 'COLOR_GRID'
        return img

    def run(self, context, progress):
        obj, geom, corners = self.polygon(context)
        res, fresh = coords.ensure(obj, geom, corners, None, None, progress)
        uv_in = core.decal_uv(res.weights, None, rotation=self.rotation, flip=self.flip, scale=self.scale)
        img = self.image(context) if self.use_material else None
        uv = np.full((geom.n_verts, 2), -1.0)
        uv[res.vertices] = uv_in
        uv = _spread_neighbours(uv, res.inside_mask(), geom.edges)
        with object_mode(obj):
            if fresh:
                coords.write(obj, res)
            me = obj.data
            layer = meshdata.write_uv_map(me, names.DECAL_UV, uv[meshdata.loop_vertices(me)])
            if self.set_active:
                me.uv_layers.active = layer
            if self.use_material:
                materials.apply_decal(obj, img)
        self.report({'INFO'}, f"Decal on {len(res.vertices)} vertices" + (f" with image '{img.name}'" if img else ""))
        return {'FINISHED'}


class SurfaceCoordsCornerColor(bpy.types.PropertyGroup):
    color: FloatVectorProperty(name="Color", subtype='COLOR', size=4, min=0.0, max=1.0, default=(1, 1, 1, 1))


COLOR_SOURCES = [
    ("CORNERS", "Corner Colours", "Colours picked per corner (default: distinct hues)"),
    ("COLOR_ATTRIBUTE", "Colour Attribute", "Colours read at the corners from an existing colour attribute"),
    ("ATTRIBUTE", "Any Attribute", "Interpolate any point attribute (float, vector, colour) into a new one"),
]


class MESH_OT_surface_coords_colors(SurfaceCoordsOperator, bpy.types.Operator):
    """Interpolate colours given at the corners across the polygon into the colour attribute
    'SurfaceColors', or interpolate any existing attribute into a new one"""
    bl_idname = "mesh.surface_coords_colors"
    bl_label = "Surface Colours"

    source: EnumProperty(name="Source", items=COLOR_SOURCES, default="CORNERS")
    corner_colors: CollectionProperty(type=SurfaceCoordsCornerColor, name="Corner Colours")
    color_attribute: StringProperty(name="Colour Attribute", default="",
                                    description="Colour attribute to read corner colours from (empty: the active one)")
    attribute: StringProperty(name="Attribute", default="", description="Point attribute to interpolate")
    output: StringProperty(name="Output", default="",
                           description="Name of the written attribute (default: SurfaceColors, or <attribute>_surface)")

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
        res, fresh = coords.ensure(obj, geom, corners, None, None, progress)
        me = obj.data
        n = res.n
        if self.source == "CORNERS":
            if len(self.corner_colors) not in (0, n):
                raise UserError(f"{len(self.corner_colors)} corner colours given for a polygon with {n} corners: "
                                f"give {n}")
            if len(self.corner_colors) == 0:
                for c in scene_objects.marker_palette(n):
                    self.corner_colors.add().color = c
            at_corners = np.array([tuple(c.color) for c in self.corner_colors], np.float64)
            base, dtype = None, "FLOAT_COLOR"
            out_name = self.output or names.COLORS_ATTR
        else:
            if self.source == "COLOR_ATTRIBUTE":
                src = self.color_attribute
                if not src:
                    act = me.color_attributes.active_color
                    src = act.name if act is not None else ""
                    if src in (names.COLORS_ATTR, names.PREVIEW_ATTR):
                        src = next((a.name for a in me.color_attributes
                                    if a.name not in (names.COLORS_ATTR, names.PREVIEW_ATTR)), "")
                if not src or me.color_attributes.get(src) is None:
                    raise UserError(f"'{obj.name}' has no colour attribute '{src}': paint one or pick Corner Colours")
                out_name = self.output or names.COLORS_ATTR
            else:
                src = self.attribute
                if not src or me.attributes.get(src) is None:
                    raise UserError(f"'{obj.name}' has no attribute '{src}': name an existing point attribute")
                out_name = self.output or f"{src}_surface"
            got = meshdata.point_values(me, src)
            if got is None:
                raise UserError(f"Attribute '{src}' is not on points or face corners, or not a number type: "
                                "use a float, vector or colour attribute")
            base, dtype = got
            dtype = {"BYTE_COLOR": "FLOAT_COLOR", "INT": "FLOAT", "INT8": "FLOAT", "BOOLEAN": "FLOAT",
                     "INT32_2D": "FLOAT2", "QUATERNION": "FLOAT_COLOR"}.get(dtype, dtype)
            if self.source == "COLOR_ATTRIBUTE":
                dtype = "FLOAT_COLOR"
            if out_name == src:
                raise UserError(f"Output '{out_name}' is the source attribute: choose another output name")
            at_corners = base[res.corners]
        ours = set(me.get("surface_coords_outputs", [])) | {names.COLORS_ATTR}
        if me.attributes.get(out_name) is not None and out_name not in ours:
            raise UserError(f"'{out_name}' is an attribute of yours: choose another output name")
        width = meshdata.WIDTH[dtype]
        vals = np.asarray(core.interpolate(res.weights, at_corners), np.float64).reshape(len(res.vertices), -1)
        full = np.empty((geom.n_verts, width))
        if base is not None and base.shape[1] == width:
            full[:] = base
        else:
            full[:] = (0.8, 0.8, 0.8, 1.0)[:width] if width == 4 else 0.0
        full[res.vertices] = vals[:, :width]
        with object_mode(obj):
            if fresh:
                coords.write(obj, res)
            meshdata.write_point_attribute(me, out_name, dtype, full)
            if out_name != names.COLORS_ATTR:
                me["surface_coords_outputs"] = sorted(set(me.get("surface_coords_outputs", [])) | {out_name})
            if dtype == "FLOAT_COLOR":
                me.color_attributes.active_color = me.color_attributes[out_name]
        self.report({'INFO'}, f"'{out_name}' interpolated on {len(res.vertices)} vertices")
        return {'FINISHED'}


def _show_in_viewports(context):
    screen = context.screen
    if screen is None:
        return
    for area in screen.areas:
        if area.type == "VIEW_3D":
            for space in area.spaces:
                if space.type == "VIEW_3D":
                    if space.shading.type not in {"SOLID"}:
                        space.shading.type = "SOLID"
                    space.shading.color_type = "VERTEX"


class MESH_OT_surface_coords_show(SurfaceCoordsOperator, bpy.types.Operator):
    """Paint one coordinate as a heat map with iso-lines (red high, blue low) into 'SurfaceCoordPreview',
    show it in the viewport and draw the polygon's geodesic sides"""
    bl_idname = "mesh.surface_coords_show"
    bl_label = "Show Coordinate"

    index: IntProperty(name="Coordinate", default=0, min=0, description="Corner whose coordinate is shown")
    iso_lines: IntProperty(name="Iso-lines", default=names.ISO_LINES, min=0, max=200, options=_SKIP,
                           description="Iso-lines per unit of coordinate (default from the preferences)")
    draw_sides: BoolProperty(name="Draw Sides", default=True, options=_SKIP,
                             description="Add a curve object along the polygon's geodesic sides")
    switch_viewport: BoolProperty(name="Switch Viewport", default=True,
                                  description="Show attribute colours in the 3D viewports")

    def run(self, context, progress):
        self.use_pref(context, "iso_lines", "draw_sides")
        obj, geom, corners = self.polygon(context)
        if self.index >= len(corners):
            raise UserError(f"Coordinate {self.index} does not exist: the polygon has {len(corners)} corners "
                            f"(0 to {len(corners) - 1})")
        res, fresh = coords.ensure(obj, geom, corners, None, None, progress)
        if self.draw_sides and not res.sides:
            res = coords.compute(geom, corners, res.planar, res.tangent, progress)
            fresh = True
        colors = heatmap.heat_colors(res.dense(self.index), res.inside_mask(), geom.edges, self.iso_lines)
        with object_mode(obj):
            if fresh:
                coords.write(obj, res)
            me = obj.data
            meshdata.write_point_attribute(me, names.PREVIEW_ATTR, "FLOAT_COLOR", colors)
            me.color_attributes.active_color = me.color_attributes[names.PREVIEW_ATTR]
            if self.draw_sides:
                scene_objects.draw_sides(context, obj, res.sides, 0.002 * geom.size())
            else:
                scene_objects.remove_helpers(obj, scene_objects.SIDES_KIND)
        if self.switch_viewport:
            _show_in_viewports(context)
        self.report({'INFO'}, f"Coordinate {self.index} of {res.n} shown")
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


class OBJECT_OT_surface_coords_correspond(SurfaceCoordsOperator, bpy.types.Operator):
    """Map the source's polygon onto the target's (select the source, then the target last: active):
    writes 'surface_corr_vertex' and 'surface_corr_point' on the source"""
    bl_idname = "object.surface_coords_correspond"
    bl_label = "Correspond Surfaces"
    modes = {"OBJECT"}

    planar: _planar_prop()
    tangent: _tangent_prop()
    transfer: StringProperty(name="Transfer Attribute", default="",
                             description="Target point attribute to carry over to the source as surface_corr_<name>")
    marker_count: IntProperty(name="Markers", default=12, min=0, max=500, options=_SKIP,
                              description="Marker pairs to add at corresponding points (default from the preferences)")
    marker_size: FloatProperty(name="Marker Size", default=0.015, min=1e-4, max=1.0, options=_SKIP,
                               description="Marker radius as a fraction of the source's size")

    def run(self, context, progress):
        self.use_pref(context, "planar", "tangent", "marker_count", "marker_size")
        dst = context.active_object
        others = [o for o in context.selected_objects if o is not dst]
        if len(others) != 1 or others[0].type != "MESH":
            raise UserError(f"Select exactly two mesh objects: the source, then the target last (active); "
                            f"{len(others) + 1} objects selected")
        src = others[0]
        s_geom, d_geom = meshdata.Geometry(src), meshdata.Geometry(dst)
        s_corners = selection.stored_polygon(src.data)
        d_corners = selection.stored_polygon(dst.data)
        for o, c in ((src, s_corners), (dst, d_corners)):
            if c is None:
                raise UserError(f"'{o.name}' has no polygon: " + selection.HOW_TO_SELECT + ", then run Compute")
        if len(s_corners) != len(d_corners):
            raise UserError(f"Different corner counts: source '{src.name}' has {len(s_corners)} corners, target "
                            f"'{dst.name}' has {len(d_corners)}; give both polygons the same number of corners")
        src_vals = None
        if self.transfer:
            got = meshdata.point_values(dst.data, self.transfer)
            if got is None:
                raise UserError(f"Target '{dst.name}' has no point or face-corner attribute '{self.transfer}'")
            src_vals = got
        m = core.correspond(s_geom.vertices, s_geom.triangles, s_corners, d_geom.vertices, d_geom.triangles,
                            d_corners, planar=self.planar, tangent=self.tangent, progress=progress,
                            workers=preferences.get(context, "workers"))
        sv = np.asarray(m.source_vertices, np.int64)
        vert = np.full(s_geom.n_verts, -1, np.int32)
        vert[sv] = m.target_vertices
        point = np.zeros((s_geom.n_verts, 3))
        point[sv] = m.target_points
        me = src.data
        meshdata.write_point_attribute(me, names.CORR_VERTEX_ATTR, "INT", vert)
        meshdata.write_point_attribute(me, names.CORR_POINT_ATTR, "FLOAT_VECTOR", point)
        if src_vals is not None:
            vals, dtype = src_vals
            tri = d_geom.triangles[np.asarray(m.target_faces, np.int64)]
            bary = np.asarray(m.target_barycentric, np.float64)
            mapped = np.einsum("rk,rkw->rw", bary, vals[tri])
            if dtype in ("INT", "BOOLEAN", "INT8"):
                mapped = vals[np.asarray(m.target_vertices, np.int64)]
                dtype = "FLOAT" if dtype != "INT" else "INT"
            dtype = {"BYTE_COLOR": "FLOAT_COLOR", "INT32_2D": "FLOAT2", "QUATERNION": "FLOAT_COLOR"}.get(dtype, dtype)
            full = np.zeros((s_geom.n_verts, meshdata.WIDTH[dtype]))
            full[sv] = mapped[:, :full.shape[1]]
            out = names.CORR_TRANSFER_PREFIX + self.transfer
            meshdata.write_point_attribute(me, out, dtype, full)
            me["surface_coords_outputs"] = sorted(set(me.get("surface_coords_outputs", [])) | {out})
        if self.marker_count > 0 and len(sv):
            pick = _farthest_points(s_geom.vertices[sv], self.marker_count)
            pal = scene_objects.marker_palette(len(pick))
            r = self.marker_size * s_geom.size()
            scene_objects.add_markers(context, src, s_geom.vertices[sv[pick]], pal, r, "source")
            scene_objects.add_markers(context, dst, np.asarray(m.target_points)[pick], pal, r, "target")
        else:
            scene_objects.remove_helpers(src, scene_objects.MARKERS_KIND)
            scene_objects.remove_helpers(dst, scene_objects.MARKERS_KIND)
        self.report({'INFO'}, f"{len(sv)} vertices of '{src.name}' mapped onto '{dst.name}'")
        return {'FINISHED'}


classes = (
    SurfaceCoordsCornerColor,
    MESH_OT_surface_coords_compute,
    MESH_OT_surface_coords_set_polygon,
    MESH_OT_surface_coords_clear,
    MESH_OT_surface_coords_decal,
    MESH_OT_surface_coords_colors,
    MESH_OT_surface_coords_show,
    OBJECT_OT_surface_coords_correspond,
)
