# SPDX-License-Identifier: GPL-3.0-or-later
"""How a decal looks, shared by Decal from Polygon and Place Decal: the image, its mirror, the material
and the active UV map (one declaration of these properties, one image loader, one redo-panel block)."""

import os

import bpy
from bpy.props import BoolProperty, StringProperty

from .. import names, ownership
from ..errors import UserError
from .base import SKIP


def draw_look(layout, op) -> None:
    """The redo panel's material, image and active-UV rows of decal operator ``op``."""
    layout.prop(op, "use_material")
    col = layout.column()
    col.active = op.use_material
    col.prop_search(op, "image_name", bpy.data, "images")
    col.prop(op, "image_path")
    layout.prop(op, "set_active")


class DecalLook:
    """Mixin of a decal operator (with ``SurfaceCoordsOperator``): its look properties and image."""

    flip: BoolProperty(name="Flip", default=False, options=SKIP, description="Mirror the decal")
    image_name: StringProperty(
        name="Image", default="", options=SKIP, description="Image to show (empty: a generated color grid)"
    )
    image_path: StringProperty(
        name="Image File",
        subtype='FILE_PATH',
        default="",
        options=SKIP,
        description="Image file to load when no image is chosen",
    )
    use_material: BoolProperty(
        name="Material",
        default=True,
        options=SKIP,
        description="Show the image through decal copies of the object's materials",
    )
    set_active: BoolProperty(
        name="Make UV Map Active",
        default=True,
        options=SKIP,
        description="Make the decal's UV map the active one, for texture painting and the viewport",
    )

    def image(self):
        """The image to show: by name, else loaded from the file, else our color grid of the size the
        preferences give. An image this run loaded or made goes into ``self.created``."""
        if self.image_name:
            img = bpy.data.images.get(self.image_name)
            if img is None:
                raise UserError(
                    f"Pick an existing image or give a file path: there is no image named '{self.image_name}'"
                )
            return img
        if self.image_path:
            return self._loaded_image()
        size = self.prefs.decal_image_size
        img = bpy.data.images.get(names.DECAL_GRID_IMAGE)
        if img is None or not ownership.created_by_us(img) or tuple(img.size) != (size, size):
            img = bpy.data.images.new(names.DECAL_GRID_IMAGE, size, size, alpha=True)
            img.generated_type = 'COLOR_GRID'
            ownership.tag_created(img)
            self.created.append(img)
        return img

    def _loaded_image(self):
        path = bpy.path.abspath(self.image_path)
        if not os.path.isfile(path):
            raise UserError(f"Give the path of an image file: '{self.image_path}' was not found")
        before = set(bpy.data.images)
        try:
            img = bpy.data.images.load(path, check_existing=True)
        except RuntimeError as ex:
            raise UserError(f"Use a PNG, JPEG or EXR file: cannot load '{self.image_path}' ({ex})") from None
        if img not in before:
            self.created.append(img)
        if tuple(img.size) == (0, 0) or not img.has_data:
            raise UserError(
                f"Use a PNG, JPEG or EXR file: '{self.image_path}' is not an image Blender can read"
            )
        return img
