# SPDX-License-Identifier: GPL-3.0-or-later
"""Decal from Polygon: an image laid inside the stored polygon through the UV map 'SurfaceDecal'."""

import bpy
from bpy.props import FloatProperty

from .. import coords, meshdata, names, ownership
from ..outputs import decal_edge, decal_records, materials, uv_map
from .base import SKIP, SurfaceCoordsOperator
from .decal_look import DecalLook, draw_look


def coordinates_with_ring(obj, geom, corners, progress, workers):
    """(coordinates, fresh): the polygon's coordinates with the ring just outside it (the decal's edge
    needs it), computed once when they were stored without it."""
    res, fresh = coords.ensure(obj, geom, corners, None, None, progress, workers=workers)
    if res.ring_vertices is None:
        res = coords.compute(
            geom, corners, res.planar, res.tangent, progress, exact=res.exact, workers=workers
        )
        fresh = True
    return res, fresh


class MESH_OT_surface_coords_decal(DecalLook, SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Lay an image inside the stored polygon through the UV map 'SurfaceDecal' and a material "
        "that shows it over the object's own look"
    )
    bl_idname = "mesh.surface_coords_decal"
    bl_label = "Surface Decal"
    needs_polygon = True

    checked = (("rotation", "angle"), ("scale", "length"))
    rotation: FloatProperty(
        name="Rotation",
        subtype='ANGLE',
        default=0.0,
        options=SKIP,
        description="Turn the decal about the polygon's centre",
    )
    scale: FloatProperty(
        name="Scale",
        default=1.0,
        soft_min=1e-3,
        soft_max=10.0,
        description="Size of the image in the polygon (1: the image fills the polygon)",
    )

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "rotation")
        layout.prop(self, "flip")
        layout.prop(self, "scale")
        draw_look(layout, self)

    def run(self, context, progress):
        obj, geom, corners = self.polygon(context)
        me = obj.data
        coords.check_writable(me, len(corners))
        ownership.claim(me, names.DECAL_UV, names.DECAL_UV_ATTR)
        res, fresh = coordinates_with_ring(obj, geom, corners, progress, self.prefs.workers)
        img = self.image() if self.use_material else None
        uv, has_uv = decal_edge.decal_uvs(
            geom.n_verts,
            geom.edges,
            res.vertices,
            res.weights,
            res.ring_vertices,
            res.ring_weights,
            rotation=self.rotation,
            flip=self.flip,
            scale=self.scale,
        )
        with meshdata.object_mode(obj):
            if fresh:
                coords.write(obj, res)
            notes = uv_map.write_owned_uv(me, names.DECAL_UV, uv, self.set_active, names.DECAL_UV_ATTR)
            meshdata.write_point_attribute(me, names.DECAL_UV_ATTR, "BOOLEAN", has_uv)
            # this is decal 0 (its UV map 'SurfaceDecal'): a placed decal 0 is replaced, placed decals
            # 1, 2, ... keep their layers in the material
            decal_records.forget_decal(obj, 0)
            if self.use_material:
                own = (
                    img,
                    names.DECAL_UV,
                    names.DECAL_UV_ATTR,
                    (res.n, self.rotation, self.flip, self.scale),
                )
                others = decal_records.material_layers(decal_records.decals_of(me))
                notes += materials.apply_decal(obj, img, layers=[own] + others)[1]
        self.created = []
        self.report(
            {'INFO'},
            f"Decal on {len(res.vertices)} vertices"
            + (f" with image '{img.name}'" if img else "")
            + "".join(f"; {n}" for n in notes),
        )
        return {'FINISHED'}


classes = (MESH_OT_surface_coords_decal,)
