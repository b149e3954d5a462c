# SPDX-License-Identifier: GPL-3.0-or-later
"""Menu entries: they make the operators findable with F3 search. Edit Mode's Vertex menu and context
menu (the polygon), the UV menu (the decal), the Object menu and context menu (correspondence and the
rest)."""

import bpy

from .panel import operator_button


class VIEW3D_MT_surface_coords(bpy.types.Menu):
    bl_label = "Surface Coordinates"
    bl_idname = "VIEW3D_MT_surface_coords"

    def draw(self, context):
        layout = self.layout
        if context.mode == "EDIT_MESH":
            operator_button(layout, "mesh.surface_coords_set_polygon")
        operator_button(layout, "mesh.surface_coords_compute")
        operator_button(layout, "mesh.surface_coords_reorder")
        operator_button(layout, "mesh.surface_coords_show")
        layout.separator()
        operator_button(layout, "mesh.surface_coords_decal")
        operator_button(layout, "mesh.surface_coords_place_decal")
        operator_button(layout, "mesh.surface_coords_place_decal_click")
        operator_button(layout, "mesh.surface_coords_remove_decal")
        operator_button(layout, "mesh.surface_coords_layout")
        operator_button(layout, "mesh.surface_coords_colors")
        if context.mode == "OBJECT":
            operator_button(layout, "object.surface_coords_correspond")
            operator_button(layout, "object.surface_coords_update_decals")
        layout.separator()
        operator_button(layout, "mesh.surface_coords_clear")


def _menu_polygon(self, context):
    layout = self.layout
    layout.separator()
    operator_button(layout, "mesh.surface_coords_set_polygon")
    layout.menu(VIEW3D_MT_surface_coords.bl_idname, icon='MOD_MESHDEFORM')


def _menu_uv(self, context):
    layout = self.layout
    layout.separator()
    operator_button(layout, "mesh.surface_coords_decal")
    operator_button(layout, "mesh.surface_coords_place_decal")
    operator_button(layout, "mesh.surface_coords_layout")


def _menu_object(self, context):
    layout = self.layout
    layout.separator()
    operator_button(layout, "object.surface_coords_correspond")
    layout.menu(VIEW3D_MT_surface_coords.bl_idname, icon='MOD_MESHDEFORM')


def _menu_select(self, context):
    layout = self.layout
    layout.separator()
    operator_button(layout, "mesh.surface_coords_set_polygon")


# (menu class name, draw function): where each entry goes
MENUS = (
    ("VIEW3D_MT_edit_mesh_vertices", _menu_polygon),
    ("VIEW3D_MT_select_edit_mesh", _menu_select),
    ("VIEW3D_MT_edit_mesh_context_menu", _menu_polygon),
    ("VIEW3D_MT_uv_map", _menu_uv),
    ("VIEW3D_MT_object", _menu_object),
    ("VIEW3D_MT_object_context_menu", _menu_object),
)


def register_extra():
    for menu, fn in MENUS:
        getattr(bpy.types, menu).append(fn)


def unregister_extra():
    for menu, fn in reversed(MENUS):
        getattr(bpy.types, menu).remove(fn)


classes = (VIEW3D_MT_surface_coords,)
