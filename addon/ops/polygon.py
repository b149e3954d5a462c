# SPDX-License-Identifier: GPL-3.0-or-later
"""Give the polygon: Set Polygon (the selection, or corners a script gives) and Reorder Corners."""

import bpy
import numpy as np
from bpy.props import BoolProperty, CollectionProperty, FloatVectorProperty, IntProperty

from ... import core
from .. import arguments, coords, meshdata, selection
from ..errors import UserError
from .base import SKIP, SurfaceCoordsOperator, corner_list_text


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
        options=SKIP,
        description="Corners in polygon order as vertex indices, for scripts "
        "(empty: the selection or the stored polygon)",
    )
    corner_locations: CollectionProperty(
        type=SurfaceCoordsCornerLocation,
        name="Corner Locations",
        options=SKIP,
        description="Corners in polygon order as world-space points moved onto the surface, "
        "for scripts (empty: the selection or the stored polygon)",
    )

    def given_corners(self, context, obj):
        """(corners, source) from the properties, or (None, None) when neither is set."""
        if not (len(self.corner_vertices) or len(self.corner_locations)):
            return None, None
        return corners_from_inputs(context, obj, self.corner_vertices, self.corner_locations)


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
        with meshdata.object_mode(obj):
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
        options=SKIP,
        description="Current number of the corner that becomes corner 0 (unset in Edit Mode: "
        "the active vertex, if it is a corner)",
    )
    reverse: BoolProperty(
        name="Reverse Direction",
        default=False,
        options=SKIP,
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
        with meshdata.object_mode(obj):
            if res is not None:
                coords.write(obj, res.reordered(order))
            else:
                coords.store_corners(obj, new)
        self.report({'INFO'}, f"Corners renumbered: {corner_list_text(new)}")
        return {'FINISHED'}


classes = (
    SurfaceCoordsCornerVertex,
    SurfaceCoordsCornerLocation,
    MESH_OT_surface_coords_set_polygon,
    MESH_OT_surface_coords_reorder,
)
