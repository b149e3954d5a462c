# SPDX-License-Identifier: GPL-3.0-or-later
"""Drop an image file on a mesh in the 3D view to place a decal there: ``mesh.surface_coords_drop_image``.

A ``bpy.types.FileHandler`` offers the operator for image files dropped on a 3D view. The mouse is
ray-cast into the scene (the view ray of the drop's region pixel, ``Scene.ray_cast`` on the evaluated
objects); the mesh hit becomes the active object (Object Mode), and Place Decal
(``mesh.surface_coords_place_decal``) places a rectangle there showing the image: its larger side the
drop's ``size`` (0: Place Decal's default width), its other side from the image's aspect. Place Decal
runs as its own registered call, so the redo panel and the undo step are Place Decal's: the size,
angle, offset and the rest can be changed there as after any placement.

Run from a script (``execute``), ``filepath`` (or ``directory`` and ``files``) and ``location`` (a
world point, moved onto the closest surface point) say what goes where.
"""

import os

import bpy
from bpy.props import CollectionProperty, FloatProperty, FloatVectorProperty, StringProperty

from .. import geodesic_library
from ..errors import UserError
from .base import SCRIPT_ONLY, SKIP

#: the image files the handler accepts (lower case, with the dot)
EXTENSIONS = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".exr", ".webp")
PLACE = "mesh.surface_coords_place_decal"


def aspect_size(pixels, size):
    """(width, height) of a decal showing an image of ``pixels`` (x, y) pixels: the larger side
    ``size`` (scene units), the other in the image's aspect ratio."""
    px, py = float(pixels[0]), float(pixels[1])
    if px >= py:
        return size, size * py / px
    return size * px / py, size


def check_image_file(path) -> str:
    """The absolute path of ``path`` if it names an existing file with an image extension, else a
    UserError saying what to drop instead."""
    if not path:
        raise UserError("Drop an image file: no file was given")
    ext = os.path.splitext(path)[1].lower()
    if ext not in EXTENSIONS:
        kinds = ", ".join(e[1:] for e in EXTENSIONS)
        raise UserError(f"Drop an image file ({kinds}): '{os.path.basename(path)}' is not one")
    full = bpy.path.abspath(path)
    if not os.path.isfile(full):
        raise UserError(f"Drop an existing image file: '{path}' was not found")
    return full


def load_image(path):
    """(image, whether this call loaded it) for the image file ``path``; a file Blender cannot read
    is refused, and an image loaded for it removed again."""
    before = set(bpy.data.images)
    try:
        img = bpy.data.images.load(path, check_existing=True)
    except RuntimeError as ex:
        raise UserError(f"Drop an image Blender can read: cannot load '{path}' ({ex})") from None
    new = img not in before
    if tuple(img.size) == (0, 0) or not img.has_data:
        if new:
            bpy.data.images.remove(img)
        raise UserError(f"Drop an image Blender can read: '{os.path.basename(path)}' holds no picture")
    return img, new


def surface_under(context, xy):
    """(world location (3,), mesh object) of the first mesh surface under region pixel ``xy`` of
    ``context.region``, or None (no 3D view region, nothing hit, or not a mesh)."""
    from bpy_extras import view3d_utils

    region, rv3d = getattr(context, "region", None), getattr(context, "region_data", None)
    if region is None or rv3d is None:
        return None
    origin = view3d_utils.region_2d_to_origin_3d(region, rv3d, xy)
    direction = view3d_utils.region_2d_to_vector_3d(region, rv3d, xy)
    return surface_along(context, origin, direction)


def surface_along(context, origin, direction):
    """(world location (3,), mesh object) where the ray from ``origin`` along ``direction`` first
    meets a mesh of the scene, or None."""
    hit, loc, _normal, _face, obj, _m = context.scene.ray_cast(
        context.evaluated_depsgraph_get(), origin, direction
    )
    if not hit or obj is None or obj.type != "MESH":
        return None
    return tuple(loc), getattr(obj, "original", obj)


class MESH_OT_surface_coords_drop_image(bpy.types.Operator):
    bl_description = "Place a decal showing the dropped image where it was dropped on a mesh"
    bl_idname = "mesh.surface_coords_drop_image"
    bl_label = "Drop Image as Decal"
    # no undo step and no redo panel of its own: the Place Decal call it makes has both
    bl_options = {'INTERNAL'}

    filepath: StringProperty(
        name="File Path", subtype='FILE_PATH', default="", options=SKIP, description="Image file dropped"
    )
    directory: StringProperty(
        name="Directory",
        subtype='DIR_PATH',
        default="",
        options=SCRIPT_ONLY,
        description="Folder of the files",
    )
    files: CollectionProperty(
        name="Files", type=bpy.types.OperatorFileListElement, options=SCRIPT_ONLY, description="Files dropped"
    )
    location: FloatVectorProperty(
        name="Location",
        size=3,
        default=(0.0, 0.0, 0.0),
        subtype='TRANSLATION',
        unit='LENGTH',
        options=SKIP,
        description="World-space point where the decal goes (set from the mouse when dropped)",
    )
    size: FloatProperty(
        name="Size",
        default=0.0,
        min=0.0,
        soft_max=10.0,
        subtype='DISTANCE',
        unit='LENGTH',
        options=SKIP,
        description="Larger side of the decal, measured along the surface (0: Place Decal's default width)",
    )

    needs_geodesics = True  # Place Decal does

    @classmethod
    def poll(cls, context):
        if not geodesic_library.poll(cls):
            return False
        if context.mode not in {"OBJECT", "EDIT_MESH"}:
            cls.poll_message_set("Switch to Object Mode or Edit Mode to drop an image on a mesh")
            return False
        return True

    def paths(self) -> list:
        """The dropped files: ``directory`` + ``files``, else ``filepath``."""
        got = [os.path.join(self.directory, f.name) for f in self.files if f.name]
        return got or ([self.filepath] if self.filepath else [])

    def invoke(self, context, event):
        hit = surface_under(context, (event.mouse_region_x, event.mouse_region_y))
        try:
            if hit is None:
                raise UserError("Drop the image onto a mesh: no mesh surface is under the mouse")
            self.location, obj = hit
            if obj != context.active_object:
                if context.mode != "OBJECT":
                    raise UserError(
                        f"Drop the image onto '{context.active_object.name}', the mesh in Edit Mode "
                        f"(or leave Edit Mode to drop it on '{obj.name}')"
                    )
                for o in context.selected_objects:
                    o.select_set(False)
                obj.select_set(True)
                context.view_layer.objects.active = obj
        except UserError as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        return self.execute(context)

    def execute(self, context):
        try:
            return self.place(context)
        except UserError as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}

    def place(self, context):
        paths = self.paths()
        path = check_image_file(paths[0] if paths else "")
        if not self.properties.is_property_set("location"):
            raise UserError("Drop the image onto a mesh: no location under the mouse was given")
        obj = context.active_object
        if obj is None or obj.type != "MESH":
            raise UserError("Drop the image onto a mesh object: there is no active mesh")
        img, new = load_image(path)
        size = self.size or bpy.ops.mesh.surface_coords_place_decal.get_rna_type().properties["width"].default
        width, height = aspect_size(img.size, size)
        try:
            # its own registered call: Place Decal's undo step, redo panel and report
            bpy.ops.mesh.surface_coords_place_decal(
                'EXEC_DEFAULT',
                use_cursor=False,
                location=tuple(self.location),
                width=width,
                height=height,
                image_path=path,
            )
        except RuntimeError as ex:
            if new and img.users == 0:
                bpy.data.images.remove(img)
            raise UserError(str(ex).removeprefix("Error: ").strip()) from None
        if len(paths) > 1:
            self.report({'WARNING'}, f"Placed '{os.path.basename(path)}'; drop the other images one by one")
        return {'FINISHED'}


class VIEW3D_FH_surface_coords_image_decal(bpy.types.FileHandler):
    bl_idname = "VIEW3D_FH_surface_coords_image_decal"
    bl_label = "Decal on the surface (Surface Coordinates)"
    bl_import_operator = MESH_OT_surface_coords_drop_image.bl_idname
    bl_file_extensions = ";".join(EXTENSIONS)

    @classmethod
    def poll_drop(cls, context):
        area = getattr(context, "area", None)
        return area is not None and area.type == "VIEW_3D" and context.mode in {"OBJECT", "EDIT_MESH"}


classes = (MESH_OT_surface_coords_drop_image, VIEW3D_FH_surface_coords_image_decal)
