# SPDX-License-Identifier: GPL-3.0-or-later
"""Surface Colors: corner colors, or any point attribute, interpolated across the polygon."""

import bpy
import numpy as np
from bpy.props import CollectionProperty, EnumProperty, FloatVectorProperty, StringProperty

from ... import core
from .. import coords, meshdata, names, ownership
from ..errors import UserError
from ..outputs import scene_objects
from .base import SKIP, SurfaceCoordsOperator

#: the attribute type an interpolated source is written as (interpolation makes integers fractional)
INTERPOLATED_TYPE = {
    "BYTE_COLOR": "FLOAT_COLOR",
    "INT": "FLOAT",
    "INT8": "FLOAT",
    "BOOLEAN": "FLOAT",
    "INT32_2D": "FLOAT2",
    "QUATERNION": "FLOAT_COLOR",
}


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


def check_output_name(me, out_name, ours):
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
        options=SKIP,
        description="Where the values to interpolate come from",
    )
    corner_colors: CollectionProperty(
        type=SurfaceCoordsCornerColor,
        name="Corner Colors",
        options=SKIP,
        description="One color per corner, in corner order (empty: distinct hues)",
    )
    color_attribute: StringProperty(
        name="Color Attribute",
        default="",
        options=SKIP,
        description="Color attribute to read corner colors from (empty: the active one)",
    )
    attribute: StringProperty(
        name="Attribute",
        default="",
        options=SKIP,
        description="Point attribute whose corner values are interpolated",
    )
    output: StringProperty(
        name="Output",
        default="",
        options=SKIP,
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

    def color_source(self, obj, ours):
        """The color attribute to read (the one named, else the active one unless it is ours)."""
        me = obj.data
        src = self.color_attribute
        if not src:
            act = me.color_attributes.active_color
            src = act.name if act is not None else ""
            if src in ours or names.is_reserved(src):
                theirs = (
                    a.name
                    for a in me.color_attributes
                    if a.name not in ours and not names.is_reserved(a.name)
                )
                src = next(theirs, "")
        if not src or me.color_attributes.get(src) is None:
            raise UserError(
                f"Paint a color attribute or pick Corner Colors: '{obj.name}' has no color attribute '{src}'"
            )
        return src

    def source_and_output(self, obj, n, ours):
        """(source attribute or None for corner colors, output name), refused when they cannot be."""
        me = obj.data
        if self.source == "CORNERS":
            if len(self.corner_colors) not in (0, n):
                raise UserError(
                    f"Give {n} corner colors: {len(self.corner_colors)} corner colors given for a "
                    f"polygon with {n} corners"
                )
            return None, self.output or names.COLORS_ATTR
        if self.source == "COLOR_ATTRIBUTE":
            src, out_name = self.color_source(obj, ours), self.output or names.COLORS_ATTR
        else:
            src = self.attribute
            if not src or me.attributes.get(src) is None:
                raise UserError(f"Name an existing point attribute: '{obj.name}' has no attribute '{src}'")
            out_name = self.output or f"{src}_surface"
        if out_name == src:
            raise UserError(f"Choose another output name: '{out_name}' is the source attribute")
        return src, out_name

    def source_values(self, me, src):
        """(values per vertex (V, W), the output's attribute type) of the source attribute."""
        got = meshdata.point_values(me, src)
        if got is None:
            raise UserError(
                f"Use a float, vector or color attribute: '{src}' is not on points or face "
                "corners, or not a number type"
            )
        base, dtype = got
        if self.source == "COLOR_ATTRIBUTE":
            return base, "FLOAT_COLOR"
        return base, INTERPOLATED_TYPE.get(dtype, dtype)

    def corner_values(self, res, geom, base, n):
        """The values at the corners: the colors given (distinct hues when none), else the source's."""
        if self.source != "CORNERS":
            return coords.corner_values(res, geom, base)
        if len(self.corner_colors) == 0:
            for c in scene_objects.marker_palette(n):
                self.corner_colors.add().color = c
        return np.array([tuple(c.color) for c in self.corner_colors], np.float64)

    def run(self, context, progress):
        obj, geom, corners = self.polygon(context)
        me = obj.data
        n = len(corners)
        ours = ownership.owned(me) | {names.COLORS_ATTR}
        src, out_name = self.source_and_output(obj, n, ours)
        check_output_name(me, out_name, ours)
        coords.check_writable(me, n)
        base, dtype = (None, "FLOAT_COLOR") if src is None else self.source_values(me, src)
        res, fresh = coords.ensure(obj, geom, corners, None, None, progress, workers=self.prefs.workers)
        at_corners = self.corner_values(res, geom, base, n)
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
        with meshdata.object_mode(obj):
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


classes = (SurfaceCoordsCornerColor, MESH_OT_surface_coords_colors)
