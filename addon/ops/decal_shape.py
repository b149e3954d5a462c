# SPDX-License-Identifier: GPL-3.0-or-later
"""The decal's outline, size, angle and output: one declaration for Place Decal and its click mode; and
Place Decal's Max Distance (automatic, or a distance)."""

from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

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


class MaxDistance:
    """How far from the surface Place Decal takes a point: automatic, or a distance (mixin).

    From a script, ``max_distance`` alone keeps its meaning from before the toggle: a distance, and 0
    automatic; ``use_auto_max_distance`` given decides."""

    use_auto_max_distance: BoolProperty(
        options=SKIP,
        name="Automatic Max Distance",
        default=True,
        description="Refuse a point farther from the surface than twice the decal's larger side, "
        "at least 5% of the object's size",
    )
    max_distance: FloatProperty(
        options=SKIP,
        name="Max Distance",
        default=1.0,
        soft_min=0.0,
        soft_max=100.0,
        subtype='DISTANCE',
        unit='LENGTH',
        description="Refuse a point farther than this from the surface, with Automatic Max Distance off "
        "(0: automatic)",
    )

    def resolved_max_distance(self) -> float:
        """The distance a point may lie off the surface, in scene units (0.0: automatic); the toggle is
        set to what was used, so that the redo panel shows it."""
        props = self.properties
        if props.is_property_set("use_auto_max_distance"):
            auto = self.use_auto_max_distance
        else:
            auto = not props.is_property_set("max_distance")
        auto = auto or self.max_distance == 0.0
        self.use_auto_max_distance = auto
        return 0.0 if auto else float(self.max_distance)


def draw_max_distance(layout, op) -> None:
    """Operator ``op``'s :class:`MaxDistance` rows: the toggle, then the distance, greyed while automatic
    (as Blender draws such pairs)."""
    layout.prop(op, "use_auto_max_distance")
    row = layout.row()
    row.active = not op.use_auto_max_distance
    row.prop(op, "max_distance")
