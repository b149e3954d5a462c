# SPDX-License-Identifier: GPL-3.0-or-later
"""Visualize Coordinate (``mesh.surface_coords_show``):
one coordinate as a heat map with iso-lines, and the polygon's geodesic sides."""

import bpy
from bpy.props import BoolProperty, IntProperty

from ... import core
from .. import coords, meshdata, names, ownership
from ..errors import UserError
from ..outputs import heatmap, heatmap_material, materials, scene_objects, viewport
from .base import SKIP, SurfaceCoordsOperator


def traced_sides(res, geom, corners, progress, workers):
    """(coordinates, fresh, sides or None, why they are missing or ""): the sides to draw, computed
    again once when the coordinates were stored without them."""
    fresh = False
    if not res.sides_known:  # stored without its sides
        res = coords.compute(
            geom, corners, res.planar, res.tangent, progress, exact=res.exact, workers=workers
        )
        fresh = True
    sides, why = None, ""
    try:
        sides = res.sides
    except core.SurfaceCoordsError as ex:
        why = f": {ex}"
    if not sides:
        why = "the geodesic sides are not drawn: they could not be traced" + why
    return res, fresh, sides, why


def show_heat_material(obj, res, index, iso_lines, size, created):
    """Put the heat map material on ``obj`` (added to ``created`` first: removed again if the run
    fails); returns the report's note."""
    had_decal = any(
        s.link == "OBJECT" and s.material is not None and s.material.get(materials.DECAL_TAG)
        for s in obj.material_slots
    )
    lo, hi = heatmap.value_range(res.dense(index)[res.vertices])
    mat = heatmap_material.build_heat_material(obj, index, lo, hi, iso_lines, size=size)
    created.append(mat)
    heatmap_material.apply(obj, mat)
    note = (
        f"; material '{mat.name}' shows it (Material Preview, Rendered"
        + ("; over the decal until Clear or Decal" if had_decal else "")
        + "; Clear gives the slots back)"
    )
    return note


class MESH_OT_surface_coords_show(SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Show one coordinate as a heat map with iso-lines (red high, blue low) and draw the polygon's sides"
    )
    bl_idname = "mesh.surface_coords_show"
    bl_label = "Visualize Coordinate"
    redo_rows = ("index", "iso_lines", "draw_sides", "use_material", "switch_viewport")
    needs_polygon = True

    checked = (("index", "whole", 0), ("iso_lines", "whole", 0, 200))
    index: IntProperty(
        name="Coordinate",
        default=0,
        soft_min=0,
        options=SKIP,
        description="Number of the corner whose coordinate is shown",
    )
    iso_lines: IntProperty(
        name="Iso-lines",
        default=names.ISO_LINES,
        soft_min=0,
        soft_max=200,
        options=SKIP,
        description="Iso-lines per unit of coordinate (unset: the preferences' choice)",
    )
    draw_sides: BoolProperty(
        name="Draw Sides",
        default=True,
        options=SKIP,
        description="Add a curve object along the polygon's geodesic sides",
    )
    switch_viewport: BoolProperty(
        name="Switch Viewport",
        default=False,
        options=SKIP,
        description="Switch this 3D view to Material Preview (Solid with attribute colors without the "
        "heat map material)",
    )
    use_material: BoolProperty(
        name="Heat Map Material",
        default=True,
        description="Draw the heat map and iso-lines per pixel through a material, for Material Preview "
        "and Rendered views",
    )

    def run(self, context, progress):
        self.use_pref("iso_lines", "draw_sides")
        obj, geom, corners = self.polygon(context)
        if self.index >= len(corners):
            raise UserError(
                f"Pick a coordinate from 0 to {len(corners) - 1}: coordinate {self.index} does not "
                f"exist, the polygon has {len(corners)} corners"
            )
        me = obj.data
        coords.check_writable(me, len(corners))
        ownership.claim(me, names.PREVIEW_ATTR)
        workers = self.prefs.workers
        res, fresh = coords.ensure(obj, geom, corners, None, None, progress, workers=workers)
        sides, no_sides = None, ""
        if self.draw_sides:
            res, again, sides, no_sides = traced_sides(res, geom, corners, progress, workers)
            fresh = fresh or again
        colors = heatmap.heat_colors(res.dense(self.index), res.inside_mask(), geom.edges, self.iso_lines)
        heat_note = ""
        with meshdata.object_mode(obj):
            if fresh:
                coords.write(obj, res)
            ownership.record(me, names.PREVIEW_ATTR)
            meshdata.write_point_attribute(me, names.PREVIEW_ATTR, "FLOAT_COLOR", colors)
            prev = ownership.activate_color(me, names.PREVIEW_ATTR)
            if self.use_material:
                heat_note = show_heat_material(
                    obj, res, self.index, self.iso_lines, geom.size(), self.created
                )
            else:
                heatmap_material.remove(obj)
            if sides:
                scene_objects.draw_sides(context, obj, sides, 0.002 * geom.size())
            else:
                scene_objects.remove_helpers(obj, scene_objects.SIDES_KIND)
        switched = self.switch_viewport and viewport.show_coordinate(context, obj, self.use_material)
        notes = (
            [f"'{names.PREVIEW_ATTR}' is now the active color attribute (was '{prev}'; Clear gives it back)"]
            if prev and prev != names.PREVIEW_ATTR
            else []
        )
        notes += [no_sides] if no_sides else []
        if switched:
            notes.append(
                "this view now shows the heat map material (Material Preview)"
                if self.use_material
                else "this view now shows attribute colors"
            )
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


classes = (MESH_OT_surface_coords_show,)
