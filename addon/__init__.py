# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender side of Surface Coordinates: operators, sidebar panel and menus, viewport overlay, preferences."""

import bpy

from . import geodesic_library, preferences
from .ops import (
    clear,
    colors,
    compute,
    correspond,
    decal,
    decal_image,
    layout,
    place_decal,
    place_decal_modal,
    polygon,
    remove_decal,
    show,
    update_decals,
)
from .ui import menus, overlay, panel

# registration order: property groups before the operators that use them, a panel before its sub-panels
_modules = (
    preferences,
    colors,
    polygon,
    compute,
    clear,
    decal,
    show,
    correspond,
    overlay,
    menus,
    panel,
    place_decal,
    remove_decal,
    update_decals,
    layout,
    decal_image,
    place_decal_modal,
)


def register():
    geodesic_library.check()  # a platform without pygeodesic still registers; the UI says why
    for m in _modules:
        for cls in m.classes:
            bpy.utils.register_class(cls)
    for m in _modules:
        if hasattr(m, "register_extra"):
            m.register_extra()


def unregister():
    for m in reversed(_modules):
        if hasattr(m, "unregister_extra"):
            m.unregister_extra()
    for m in reversed(_modules):
        for cls in reversed(m.classes):
            bpy.utils.unregister_class(cls)
