# SPDX-License-Identifier: GPL-3.0-or-later
"""Sidebar panel: View3D > Sidebar > Surface Coords (Edit and Object Mode)."""
import bmesh
import bpy

from . import geodesic_library, names, preferences


def _stored_corner_count(me):
    st = me.get(names.STATE_PROP)
    a = me.attributes.get(names.CORNER_ATTR)
    if a is None:
        return 0, st
    if st is not None and "corner_list" in st:
        return len(st["corner_list"]), st
    return -1, st          # stored, count unknown here (e.g. set without a compute)


class VIEW3D_PT_surface_coords(bpy.types.Panel):
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Surface Coords"
    bl_label = "Surface Coordinates"

    @classmethod
    def poll(cls, context):
        return context.mode in {"EDIT_MESH", "OBJECT"}

    def draw(self, context):
        layout = self.layout
        geodesic_library.draw_notice(layout)
        obj = context.active_object
        if obj is None or obj.type != "MESH":
            layout.label(text="Select a mesh object", icon='INFO')
            return
        me = obj.data
        n, st = _stored_corner_count(me)

        box = layout.box()
        box.label(text="Polygon", icon='MESH_DATA')
        if n > 0:
            box.label(text=f"{n} corners stored")
        elif n < 0:
            box.label(text="Stored (not computed yet)")
        else:
            box.label(text="No polygon stored", icon='ERROR')
        if context.mode == "EDIT_MESH":
            bm = bmesh.from_edit_mesh(me)
            clicked = sum(1 for e in bm.select_history if isinstance(e, bmesh.types.BMVert))
            box.label(text=f"Selected: {me.total_vert_sel} vertices, {clicked} clicked in order")
            box.operator("mesh.surface_coords_set_polygon", icon='VERTEXSEL')
            if me.total_vert_sel == 0 and n == 0:
                box.label(text="Shift-click 3+ corners in order,")
                box.label(text="or select a closed edge loop")

        box = layout.box()
        box.label(text="Coordinates", icon='MOD_MESHDEFORM')
        if st is not None and "planar" in st:
            kind = dict((k, lab) for k, lab, _ in preferences.PLANAR_ITEMS).get(st["planar"], st["planar"])
            box.label(text=f"{kind}, {st.get('tangent', '')}: {st.get('inside', 0)} vertices inside")
        else:
            box.label(text="Not computed")
        row = box.row(align=True)
        row.operator("mesh.surface_coords_compute", text="Compute", icon='PLAY')
        row.operator_menu_enum("mesh.surface_coords_compute", "planar", text="", icon='DOWNARROW_HLT')
        if n > 0:
            box.label(text="Show coordinate:")
            flow = box.grid_flow(row_major=True, columns=min(n, 8), align=True)
            for i in range(n):
                flow.operator("mesh.surface_coords_show", text=str(i)).index = i

        box = layout.box()
        box.label(text="Applications", icon='TEXTURE')
        box.operator("mesh.surface_coords_decal", icon='IMAGE_DATA')
        box.operator("mesh.surface_coords_colors", icon='COLOR')
        col = box.column()
        col.enabled = context.mode == "OBJECT" and len(context.selected_objects) == 2
        col.operator("object.surface_coords_correspond", icon='ARROW_LEFTRIGHT')
        if context.mode == "OBJECT" and len(context.selected_objects) != 2:
            box.label(text="Correspond: select source, then target")
        layout.operator("mesh.surface_coords_clear", icon='TRASH')


classes = (VIEW3D_PT_surface_coords,)
