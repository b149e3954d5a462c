# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender side of Surface Coordinates: operators, sidebar panel and menus, viewport overlay, preferences."""

import bpy

from . import (
    bake_ops,
    decal_handle,
    geodesic_library,
    interface,
    layout,
    operators,
    overlay,
    placement,
    preferences,
)

_modules = (preferences, operators, overlay, interface, placement, decal_handle, layout, bake_ops)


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
