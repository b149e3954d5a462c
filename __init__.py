# SPDX-License-Identifier: GPL-3.0-or-later
"""Surface Coordinates: barycentric coordinates on surfaces (Rustamov, SGP 2010) for Blender.

Extension entry point: Blender imports this package (as ``bl_ext.<repo>.surface_coords``) and calls
``register()``; everything that touches ``bpy`` lives in :mod:`.addon`, the engine in :mod:`.core`.
"""


def register():
    from . import addon

    addon.register()


def unregister():
    from . import addon

    addon.unregister()
