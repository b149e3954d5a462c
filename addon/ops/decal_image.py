# SPDX-License-Identifier: GPL-3.0-or-later
"""The decal image chosen up front: the panel's image field and Place Decal's file browser.

The scene remembers the image last placed from the panel (``Scene.surface_coords_decal_image``, saved
with the file). Invoked from the user interface, Place Decal shows that image, or opens the file
browser (thumbnails, images only) when there is none yet; run from a script (``execute``), it keeps
its arguments' meaning: ``image_name``, ``image_path``, else the generated grid.
"""

import bpy
from bpy.props import BoolProperty, EnumProperty, PointerProperty, StringProperty

from .. import ownership
from . import base

SCENE_PROP = "surface_coords_decal_image"


def chosen(context):
    """The image the panel shows (None when none is chosen)."""
    scene = getattr(context, "scene", None)
    return getattr(scene, SCENE_PROP, None) if scene is not None else None


def remember(context, image) -> None:
    """Show ``image`` in the panel's field: the next decal from the panel uses it (not our grid)."""
    if image is None or ownership.created_by_us(image):
        return
    scene = getattr(context, "scene", None)
    if scene is not None and getattr(scene, SCENE_PROP, None) != image:
        setattr(scene, SCENE_PROP, image)


class FileSelect:
    """Operator properties the file browser reads (a mixin): the picked file and its display."""

    filepath: StringProperty(
        name="File Path",
        subtype='FILE_PATH',
        default="",
        options=base.SCRIPT_ONLY,
        description="Image file picked in the file browser",
    )
    filter_image: BoolProperty(
        name="Filter Images",
        default=True,
        options=base.SCRIPT_ONLY,
        description="Show only images in the file browser",
    )
    filter_folder: BoolProperty(
        name="Filter Folders",
        default=True,
        options=base.SCRIPT_ONLY,
        description="Show folders in the file browser",
    )
    display_type: EnumProperty(
        name="Display Type",
        items=(
            ('FILE_DEFAULTDISPLAY', "Default", "The file browser's own display"),
            ('FILE_SHORTDISPLAY', "Short List", "Files as a short list"),
            ('FILE_LONGDISPLAY', "Long List", "Files as a long list with details"),
            ('FILE_IMGDISPLAY', "Thumbnails", "Files as thumbnails of the images"),
        ),
        default='FILE_IMGDISPLAY',
        options=base.SCRIPT_ONLY,
        description="How the file browser shows the files",
    )
    from_panel: BoolProperty(
        name="From Panel",
        default=False,
        options=base.SCRIPT_ONLY,
        description="Run from the user interface: the panel's image is used and remembered",
    )


def invoke(op, context, event):
    """Place Decal invoked from the user interface: the image given, else the panel's, else the file
    browser (which runs ``execute`` once a file is picked)."""
    op.from_panel = True
    given = op.properties.is_property_set("image_name") or op.properties.is_property_set("image_path")
    if given or op.image_name or op.image_path:
        return op.execute(context)
    img = chosen(context)
    if img is not None:
        op.image_name = img.name
        return op.execute(context)
    if not base.has_window(context):
        return op.execute(context)  # no window to browse in: the grid, as from a script
    context.window_manager.fileselect_add(op)
    return {'RUNNING_MODAL'}


def take_picked_file(op) -> None:
    """The file the browser picked becomes the image file to load (before the image is looked up)."""
    if op.filepath and not op.image_name and not op.image_path:
        op.image_path = op.filepath


def draw_place(layout, context) -> None:
    """The panel's first rows: the image field and the two ways to place a decal."""
    col = layout.column(align=True)
    col.template_ID(context.scene, SCENE_PROP, open="image.open")
    col.operator("mesh.surface_coords_place_decal", text="Place Decal at 3D Cursor", icon='PIVOT_CURSOR')
    col.operator(
        "mesh.surface_coords_place_decal_click",
        text="Place Decal (click on the surface)",
        icon='RESTRICT_SELECT_OFF',
    )


def register_extra():
    bpy.types.Scene.surface_coords_decal_image = PointerProperty(
        type=bpy.types.Image,
        name="Decal Image",
        description="Image the next decal placed from the panel shows (empty: pick a file when placing)",
    )


def unregister_extra():
    del bpy.types.Scene.surface_coords_decal_image


classes = ()
