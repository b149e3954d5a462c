# SPDX-License-Identifier: GPL-3.0-or-later
"""Clear: remove everything the add-on added to the active object, giving back what it changed."""

import bpy

from .. import meshdata, names, ownership
from ..outputs import (
    bake_material,
    decal_handle,
    heatmap_material,
    materials,
    mesh_decal,
    scene_objects,
    viewport,
)
from .base import SurfaceCoordsOperator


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

    def draw(self, context):
        self.layout.label(text="Everything Surface Coordinates added was removed")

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
    with meshdata.object_mode(obj):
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
        removed += _clear_mesh_data(me)
        # the helpers first: decal handles show the decal's image, which goes with the materials once
        # nothing uses it any more
        helpers = (
            scene_objects.remove_helpers(obj, scene_objects.SIDES_KIND)
            + scene_objects.remove_helpers(obj, decal_handle.KIND)
            + mesh_decal.remove(obj)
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


def _clear_mesh_data(me) -> list:
    """Remove our layers of mesh ``me`` (never the user's) and our stored state, and give the user's
    active layers back; returns what was removed or restored."""
    removed = []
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
    return removed


classes = (MESH_OT_surface_coords_clear,)
