# SPDX-License-Identifier: GPL-3.0-or-later
"""The sidebar panel (View3D > Sidebar > Surface Coords): the polygon, its coordinates, applications,
placed decals."""

import bmesh
import bpy
import numpy as np

from .. import coords, geodesic_library, names, preferences, selection
from ..errors import UserError
from ..ops import bake, base, correspond, decal_image
from ..outputs import decal_preview, decal_records
from . import overlay, polygon_state

ICONS = {
    "mesh.surface_coords_set_polygon": "VERTEXSEL",
    "mesh.surface_coords_compute": "MOD_MESHDEFORM",
    "mesh.surface_coords_reorder": "LOOP_FORWARDS",
    "mesh.surface_coords_show": "HIDE_OFF",
    "mesh.surface_coords_decal": "MOD_UVPROJECT",
    "mesh.surface_coords_place_decal": "PIVOT_CURSOR",
    "mesh.surface_coords_place_decal_click": "RESTRICT_SELECT_OFF",
    "mesh.surface_coords_remove_decal": "X",
    "object.surface_coords_update_decals": "FILE_REFRESH",
    "mesh.surface_coords_layout": "UV",
    "mesh.surface_coords_colors": "VPAINT_HLT",
    "object.surface_coords_bake_decals": "RENDER_STILL",
    "object.surface_coords_bake_colors": "RENDER_STILL",
    "object.surface_coords_correspond": "MOD_DATA_TRANSFER",
    "mesh.surface_coords_clear": "TRASH",
}
STATE_ICONS = {"current": "CHECKMARK", "none": "INFO", "not_computed": "INFO"}

# --- what the panel shows, cached until the next depsgraph update (the evaluated mesh is read once) ----
_status_cache = {}


@bpy.app.handlers.persistent
def _forget_status(*_args):
    _status_cache.clear()
    base.forget_polygons()


def panel_status(context, obj):
    """:class:`polygon_state.Status` of ``obj`` for the panel. In Edit Mode the stored polygon is read
    from the edit mesh and the geometry is checked when an operator runs (the edit mesh is not synced
    to the mesh)."""
    if obj.mode == "EDIT":
        pts = overlay.corner_points(obj)
        corners = [vi for _, vi, _ in pts] or None
        st = coords.state(obj.data)
        if corners is None or min(corners) < 0:
            try:  # a surface-point polygon (locations, Place Decal): ID properties read fine here
                corners = selection.stored_points(obj.data)
            except UserError as ex:
                return polygon_state.Status(None, "damaged", str(ex))
        known = polygon_state.polygon_status(corners, st)
        if known is not None:
            return known
        return polygon_state.Status(
            corners, "edit", "Computed for this polygon (edits are checked when run)", dict(st)
        )
    key = obj.as_pointer()
    got = _status_cache.get(key)
    if got is None:
        got = _status_cache[key] = polygon_state.status(obj)
    return got


def operator_button(layout, idname, text=None, **props):
    kw = {"icon": ICONS.get(idname, "NONE")}
    if text is not None:
        kw["text"] = text
    op = layout.operator(idname, **kw)
    for k, v in props.items():
        setattr(op, k, v)
    return op


def _mesh_object(context):
    obj = context.active_object
    return obj if obj is not None and obj.type == "MESH" else None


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
        obj = _mesh_object(context)
        if obj is None:
            layout.label(text="Select a mesh object", icon='INFO')
            return
        decal_image.draw_place(layout, context)
        operator_button(layout, "mesh.surface_coords_clear", text="Clear")


class _SubPanel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Surface Coords"
    bl_parent_id = "VIEW3D_PT_surface_coords"
    bl_options = {'DEFAULT_CLOSED'}
    bl_order = 1  # after Place Decal

    @classmethod
    def poll(cls, context):
        return context.mode in {"EDIT_MESH", "OBJECT"} and _mesh_object(context) is not None


class VIEW3D_PT_surface_coords_polygon(_SubPanel, bpy.types.Panel):
    bl_label = "Polygon"

    def draw(self, context):
        layout = self.layout
        obj = _mesh_object(context)
        me = obj.data
        status = panel_status(context, obj)
        col = layout.column(align=True)
        if status.corners is not None:
            n = len(status.corners)
            col.label(text=f"{n} corners stored", icon='MESH_DATA')
            src = selection.polygon_source(me)
            if src:
                col.label(
                    text=f"From {selection.SOURCES[src]}"
                    + (" (corners on faces)" if selection.is_points(status.corners) else "")
                )
            flow = col.grid_flow(row_major=True, columns=4, align=True)
            for k, c in enumerate(list(status.corners)[:16]):
                flow.label(text=f"{k}: {selection.corner_label(c)}")
            if n > 16:
                col.label(text=f"... and {n - 16} more")
        elif status.state == "damaged":
            col.label(text="Stored polygon is damaged", icon='ERROR')
            col.label(text="Select the corners again")
        else:
            col.label(text="No polygon stored", icon='INFO')
        if context.mode == "EDIT_MESH":
            bm = bmesh.from_edit_mesh(me)
            clicked = sum(1 for e in bm.select_history if isinstance(e, bmesh.types.BMVert))
            layout.label(text=f"Selected: {me.total_vert_sel} vertices, {clicked} clicked in order")
            operator_button(layout, "mesh.surface_coords_set_polygon", text="Set from Selection")
            if me.total_vert_sel == 0 and status.corners is None:
                layout.label(text="Shift-click 3+ corners in order,")
                layout.label(text="or select a closed edge loop")
        if status.corners is not None:
            row = layout.row(align=True)
            if context.mode == "EDIT_MESH":
                operator_button(row, "mesh.surface_coords_reorder", text="Make Active Corner First")
            operator_button(
                row, "mesh.surface_coords_reorder", text="Rotate Corners", first=1 % len(status.corners)
            )
            op = row.operator("mesh.surface_coords_reorder", text="Reverse", icon='LOOP_BACK')
            op.reverse = True


class VIEW3D_PT_surface_coords_coordinates(_SubPanel, bpy.types.Panel):
    bl_label = "Coordinates"

    def draw(self, context):
        layout = self.layout
        obj = _mesh_object(context)
        status = panel_status(context, obj)
        col = layout.column(align=True)
        col.label(
            text=polygon_state.STATE_TEXT.get(status.state, status.message)
            if status.state != "topology"
            else polygon_state.STATE_TEXT["topology"],
            icon=STATE_ICONS.get(status.state, 'ERROR'),
        )
        st = status.computed
        if st is not None and "planar" in st:
            kind = base.item_label(preferences.PLANAR_ITEMS, st["planar"])
            tangent = base.item_label(preferences.TANGENT_ITEMS, st.get("tangent", "project"))
            col.label(text=f"{kind}, {tangent}" + (", exact" if st.get("exact") else ""))
            col.label(text=f"{st.get('inside', 0)} vertices inside, {st.get('corners', 0)} corners")
        row = layout.row(align=True)
        operator_button(row, "mesh.surface_coords_compute", text="Compute")
        row.operator_menu_enum("mesh.surface_coords_compute", "planar", text="", icon='DOWNARROW_HLT')
        if status.corners is not None:
            n = len(status.corners)
            layout.label(text="Visualize Coordinate:")
            flow = layout.grid_flow(row_major=True, columns=min(n, 8), align=True)
            for i in range(n):
                op = flow.operator("mesh.surface_coords_show", text=str(i))
                op.index = i
                op.switch_viewport = True


class VIEW3D_PT_surface_coords_applications(_SubPanel, bpy.types.Panel):
    bl_label = "Applications"

    def draw(self, context):
        layout = self.layout
        col = layout.column(align=True)
        operator_button(col, "mesh.surface_coords_decal", text="Decal from Polygon")
        operator_button(col, "mesh.surface_coords_colors", text="Interpolate Colors")
        bake.draw_buttons(layout, context.active_object)
        layout.separator()
        src, dst, _msg = correspond.correspondence_pair(context)
        box = layout.column(align=True)
        if context.mode == "OBJECT" and src is not None:
            box.label(text=f"From: {src.name}", icon='FORWARD')
            box.label(text=f"To: {dst.name} (active)", icon='PIVOT_ACTIVE')
        else:
            box.label(text="Correspond: select From,")
            box.label(text="then To last (active)")
        operator_button(box, "object.surface_coords_correspond", text="Correspond")


class VIEW3D_PT_surface_coords_placement(bpy.types.Panel):
    """Where the decal came from: the last placement (center, size, angle) and its button."""

    bl_label = "Place Decal"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Surface Coords"
    bl_parent_id = "VIEW3D_PT_surface_coords"
    bl_order = 0  # first: the panel's own rows above it place the decals it lists

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == "MESH"

    def draw(self, context):
        layout = self.layout
        obj = context.active_object
        recs = decal_records.decals_of(obj.data)
        if not recs:
            layout.label(text="No decal placed by size yet")
            return
        for k, st in sorted(recs.items()):
            col = layout.column(align=True)
            row = col.row(align=True)
            if st.get("shape") == "POLYGON":
                row.label(text=f"Decal {k}: {st.get('sides')}-gon, {st.get('width', 0):.4g} wide")
            else:
                row.label(text=f"Decal {k}: {st.get('width', 0):.4g} x {st.get('height', 0):.4g}")
            row.operator("mesh.surface_coords_remove_decal", text="", icon='X').decal = k
            col.label(
                text=f"Rotation {np.degrees(st.get('rotation', 0.0)):.1f} deg, "
                f"{st.get('inside', 0)} vertices, "
                + ("mesh decal" if st.get("output") == "MESH" else f"UV map '{st.get('uv', names.DECAL_UV)}'")
            )
            loc = st.get("location", [0, 0, 0])
            col.label(text="At ({:.3g}, {:.3g}, {:.3g}), corners on faces".format(*loc))
            if live := decal_preview.state_text(obj, k):
                col.label(text=live, icon='TIME' if live.startswith("Preview") else 'CHECKMARK')


def register_extra():
    if _forget_status not in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.append(_forget_status)


def unregister_extra():
    if _forget_status in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(_forget_status)


classes = (
    VIEW3D_PT_surface_coords,
    VIEW3D_PT_surface_coords_polygon,
    VIEW3D_PT_surface_coords_coordinates,
    VIEW3D_PT_surface_coords_applications,
    VIEW3D_PT_surface_coords_placement,
)
