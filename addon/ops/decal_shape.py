# SPDX-License-Identifier: GPL-3.0-or-later
"""The decal's outline, size, angle and output: one declaration for Place Decal and its click mode."""

from bpy.props import EnumProperty, FloatProperty, IntProperty

from . import placing
from .base import SKIP


class DecalShape:
    """Operator properties of a placed decal's shot (mixin: Blender reads annotations of base classes)."""

    shape: EnumProperty(
        options=SKIP,
        name="Shape",
        items=placing.SHAPES,
        default="RECTANGLE",
        description="Outline of the decal",
    )
    sides: IntProperty(
        name="Corners", default=6, soft_min=3, soft_max=64, description="Corners of a regular polygon decal"
    )
    width: FloatProperty(
        name="Width",
        default=0.2,
        soft_min=1e-6,
        soft_max=10.0,
        subtype='DISTANCE',
        unit='LENGTH',
        description="Width of the decal measured along the surface (a regular polygon's diameter)",
    )
    height: FloatProperty(
        name="Height",
        default=0.2,
        soft_min=1e-6,
        soft_max=10.0,
        subtype='DISTANCE',
        unit='LENGTH',
        description="Height of the decal measured along the surface",
    )
    rotation: FloatProperty(
        options=SKIP,
        name="Rotation",
        default=0.0,
        subtype='ANGLE',
        description="Angle of the decal about the surface normal, from the object's X axis",
    )
    output: EnumProperty(
        options=SKIP,
        name="Output",
        items=placing.OUTPUTS,
        default="MESH",
        description="What shows the decal: its own child object, or layers on the object's materials",
    )
