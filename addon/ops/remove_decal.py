# SPDX-License-Identifier: GPL-3.0-or-later
"""Remove Decal: one placed decal with its layers, record, material layer and handle."""

import bpy
from bpy.props import IntProperty

from ..outputs import decal_records
from .base import SKIP, SurfaceCoordsOperator


class MESH_OT_surface_coords_remove_decal(SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Remove one placed decal with its UV map, masks, material layer and Control Empty, keeping the others"
    )
    bl_idname = "mesh.surface_coords_remove_decal"
    bl_label = "Remove Decal"
    redo_rows = ("decal",)
    reads_selection = False
    needs_geodesics = False

    checked = (("decal", "whole", -1),)
    decal: IntProperty(
        options=SKIP,
        name="Decal",
        default=-1,
        soft_min=-1,
        description="Number of the decal to remove, as listed in the Place Decal panel "
        "(-1: the one placed last)",
    )

    def run(self, context, progress):
        obj = context.active_object
        k, text = decal_records.remove_decal(obj, None if self.decal < 0 else self.decal)
        self.decal = k  # the redo panel removes this same decal
        self.report({'INFO'}, text)
        return {'FINISHED'}


classes = (MESH_OT_surface_coords_remove_decal,)
