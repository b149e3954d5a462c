# SPDX-License-Identifier: GPL-3.0-or-later
"""Add-on preferences: the defaults every operator uses for options a caller does not set."""
import sys

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

from . import names

# ``__package__`` is "<extension package>.addon"; preferences belong to the extension package.
ADDON_ID = __package__.rpartition(".")[0] or __package__

PLANAR_ITEMS = [
    ("mean_value", "Mean Value", "Mean value coordinates (Hormann-Floater): valid for any polygon"),
    ("wachspress", "Wachspress", "Wachspress coordinates: rational, for convex polygons"),
    ("discrete_harmonic", "Discrete Harmonic", "Discrete harmonic (cotangent) coordinates"),
    ("maximum_entropy", "Maximum Entropy", "Maximum entropy coordinates (Hormann-Sukumar): non-negative"),
]
TANGENT_ITEMS = [
    ("project", "Project", "Project the first geodesic segment onto the tangent plane (vertex normal)"),
    ("flatten", "Flatten", "Welch-Witkin one-ring flattening: more robust on rough meshes"),
]


# Parallel propagations fork worker processes: Linux only (elsewhere core runs them one after the other).
PARALLEL_PLATFORM = sys.platform.startswith("linux")


class SurfaceCoordsPreferences(bpy.types.AddonPreferences):
    bl_idname = ADDON_ID

    planar: EnumProperty(name="Planar Coordinates", items=PLANAR_ITEMS, default="mean_value",
                         description="Default planar barycentric coordinates lifted onto the surface")
    tangent: EnumProperty(name="Tangent Mode", items=TANGENT_ITEMS, default="project",
                          description="Default way of mapping geodesic directions into the tangent plane")
    workers: IntProperty(name="Worker Processes", default=1, min=1, max=64,
                         description="Propagate the corners' geodesics in this many processes (Linux only; "
                         "elsewhere, or if they cannot start, one after the other)")
    iso_lines: IntProperty(name="Iso-lines", default=names.ISO_LINES, min=0, max=200,
                           description="Iso-lines per unit of coordinate drawn by Show Coordinate")
    draw_sides: BoolProperty(name="Draw Geodesic Sides", default=True,
                             description="Show Coordinate also draws the polygon's geodesic sides")
    decal_image_size: IntProperty(name="Generated Decal Size", default=1024, min=64, max=8192,
                                  description="Pixel size of the generated decal image")
    marker_count: IntProperty(name="Correspondence Markers", default=12, min=0, max=500,
                              description="Number of marker pairs Correspond adds (0: none)")
    marker_size: FloatProperty(name="Marker Size", default=0.015, min=0.0001, max=1.0,
                               description="Marker radius as a fraction of the source object's size")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        col = layout.column(heading="Coordinates")
        col.prop(self, "planar")
        col.prop(self, "tangent")
        if PARALLEL_PLATFORM:
            col.prop(self, "workers")
        else:
            col.label(text="Worker Processes: Linux only (here the corners run one after the other)",
                      icon='INFO')
        col = layout.column(heading="Display")
        col.prop(self, "iso_lines")
        col.prop(self, "draw_sides")
        col = layout.column(heading="Decal")
        col.prop(self, "decal_image_size")
        col = layout.column(heading="Correspondence")
        col.prop(self, "marker_count")
        col.prop(self, "marker_size")


_FALLBACK = {
    "planar": "mean_value", "tangent": "project", "workers": 1, "iso_lines": names.ISO_LINES, "draw_sides": True,
    "decal_image_size": 1024, "marker_count": 12, "marker_size": 0.015,
}


def get(context, key):
    """Preference value, or the built-in default when the add-on is registered without being enabled."""
    addon = context.preferences.addons.get(ADDON_ID)
    prefs = getattr(addon, "preferences", None) if addon is not None else None
    if prefs is None:
        return _FALLBACK[key]
    return getattr(prefs, key)


classes = (SurfaceCoordsPreferences,)
