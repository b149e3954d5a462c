# SPDX-License-Identifier: GPL-3.0-or-later
"""Add-on preferences: the defaults every operator uses for options a caller does not set."""

import types

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

from . import names

# ``__package__`` is "<extension package>.addon"; preferences belong to the extension package.
ADDON_ID = __package__.rpartition(".")[0] or __package__

PLANAR_ITEMS = [
    ("mean_value", "Mean Value", "Mean value coordinates (Hormann and Floater), defined for any polygon"),
    ("wachspress", "Wachspress", "Wachspress coordinates, smooth and rational, for convex polygons"),
    (
        "discrete_harmonic",
        "Discrete Harmonic",
        "Discrete harmonic (cotangent) coordinates, for convex polygons",
    ),
    (
        "maximum_entropy",
        "Maximum Entropy",
        "Maximum entropy coordinates (Hormann and Sukumar), never negative",
    ),
]
TANGENT_ITEMS = [
    (
        "project",
        "Project",
        "Project each geodesic's first segment onto the tangent plane of the vertex normal",
    ),
    ("flatten", "Flatten", "Flatten each vertex's one-ring (Welch and Witkin), more robust on rough meshes"),
]


class SurfaceCoordsPreferences(bpy.types.AddonPreferences):
    bl_idname = ADDON_ID

    planar: EnumProperty(
        name="Planar Coordinates",
        items=PLANAR_ITEMS,
        default="mean_value",
        description="Planar coordinates lifted onto the surface when an operator is not told which",
    )
    tangent: EnumProperty(
        name="Tangent Mode",
        items=TANGENT_ITEMS,
        default="project",
        description="How geodesic directions are mapped into the tangent plane when an operator is not told",
    )
    workers_automatic: BoolProperty(
        name="Automatic",
        default=True,
        description="Use every core, starting worker processes once when a computation is long enough "
        "to gain from them",
    )
    workers: IntProperty(
        name="Worker Processes",
        default=2,
        min=1,
        max=64,
        description="Number of worker processes that propagate the corners' geodesics (1: inside Blender)",
    )
    iso_lines: IntProperty(
        name="Iso-lines",
        default=names.ISO_LINES,
        min=0,
        max=200,
        description="Iso-lines per unit of coordinate drawn by Show Coordinate",
    )
    draw_sides: BoolProperty(
        name="Draw Geodesic Sides",
        default=True,
        description="Show Coordinate also draws the polygon's geodesic sides",
    )
    decal_image_size: IntProperty(
        name="Generated Decal Size",
        default=1024,
        min=64,
        max=8192,
        description="Pixel size of the generated decal image",
    )
    marker_count: IntProperty(
        name="Correspondence Markers",
        default=12,
        min=0,
        max=500,
        description="Number of marker pairs Correspond adds (0: none)",
    )
    marker_size: FloatProperty(
        name="Marker Size",
        default=0.015,
        min=0.0001,
        max=1.0,
        description="Marker radius as a fraction of the source object's size",
    )

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        col = layout.column(heading="Coordinates")
        col.prop(self, "planar")
        col.prop(self, "tangent")
        row = col.row(heading="Worker Processes")
        row.prop(self, "workers_automatic")
        sub = row.row()
        sub.enabled = not self.workers_automatic
        sub.prop(self, "workers", text="")
        col = layout.column(heading="Display")
        col.prop(self, "iso_lines")
        col.prop(self, "draw_sides")
        col = layout.column(heading="Decal")
        col.prop(self, "decal_image_size")
        col = layout.column(heading="Correspondence")
        col.prop(self, "marker_count")
        col.prop(self, "marker_size")


_FALLBACK = {
    "planar": "mean_value",
    "tangent": "project",
    "workers_automatic": True,
    "workers": 2,
    "iso_lines": names.ISO_LINES,
    "draw_sides": True,
    "decal_image_size": 1024,
    "marker_count": 12,
    "marker_size": 0.015,
}


def read(context) -> types.SimpleNamespace:
    """The preferences as one operator call uses them (read once, at its start), or the built-in
    defaults when the add-on is registered without being enabled.

    ``workers`` is what core takes: None when *Automatic* is on (every core), else the count."""
    addon = context.preferences.addons.get(ADDON_ID)
    prefs = getattr(addon, "preferences", None) if addon is not None else None
    got = {k: (v if prefs is None else getattr(prefs, k)) for k, v in _FALLBACK.items()}
    if got.pop("workers_automatic"):
        got["workers"] = None
    return types.SimpleNamespace(**got)


classes = (SurfaceCoordsPreferences,)
