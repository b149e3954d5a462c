# SPDX-License-Identifier: GPL-3.0-or-later
"""Correspond Surfaces: the From object's polygon mapped onto the To object's, markers at pairs."""

import bpy
import numpy as np
from bpy.props import FloatProperty, IntProperty, StringProperty

from ... import core
from .. import meshdata, names, ownership, selection
from ..errors import UserError
from ..outputs import scene_objects
from .base import SKIP, SurfaceCoordsOperator, check_still_there, planar_prop, polygon_available, tangent_prop

#: the attribute type a transferred attribute is written as
TRANSFERRED_TYPE = {"BYTE_COLOR": "FLOAT_COLOR", "INT32_2D": "FLOAT2", "QUATERNION": "FLOAT_COLOR"}


def farthest_points(points, k, first=0):
    k = min(k, len(points))
    if k <= 0:
        return np.zeros(0, np.int64)
    chosen = [first]
    d = np.linalg.norm(points - points[first], axis=1)
    for _ in range(k - 1):
        i = int(np.argmax(d))
        chosen.append(i)
        d = np.minimum(d, np.linalg.norm(points - points[i], axis=1))
    return np.asarray(chosen, np.int64)


def correspondence_pair(context):
    """(source, target, message): From = the selected object (receives the map), To = the active one."""
    dst = context.active_object
    others = [o for o in context.selected_objects if o is not dst]
    if len(others) != 1 or others[0].type != "MESH":
        return (
            None,
            dst,
            (
                f"Select exactly two mesh objects: first the one to map From (it receives the "
                f"data), then the one to map To last (active); {len(others) + 1} objects selected"
            ),
        )
    return others[0], dst, ""


class OBJECT_OT_surface_coords_correspond(SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Map the polygon of the selected object (From) onto that of the active object (To), "
        "optionally carrying an attribute over"
    )
    bl_idname = "object.surface_coords_correspond"
    bl_label = "Correspond Surfaces"
    modes = {"OBJECT"}
    background_job = True

    planar: planar_prop()
    tangent: tangent_prop()
    transfer: StringProperty(
        name="Transfer Attribute",
        default="",
        options=SKIP,
        description="Point attribute of the To (active) object to carry over to the From "
        "object as surface_corr_<name>",
    )
    checked = (("marker_count", "whole", 0, 500), ("marker_size", "length"))
    marker_count: IntProperty(
        name="Markers",
        default=12,
        soft_min=0,
        soft_max=500,
        options=SKIP,
        description="Marker pairs to add at corresponding points (unset: the preferences' choice)",
    )
    marker_size: FloatProperty(
        name="Marker Size",
        default=0.015,
        soft_min=1e-4,
        soft_max=1.0,
        options=SKIP,
        description="Marker radius as a fraction of the From object's size",
    )

    @classmethod
    def poll(cls, context):
        if not super().poll(context):
            return False
        src, dst, msg = correspondence_pair(context)
        if src is None:
            cls.poll_message_set(msg)
            return False
        for o in (src, dst):
            if not polygon_available(context, o):
                cls.poll_message_set(f"Give '{o.name}' a polygon first: " + selection.HOW_TO_SELECT)
                return False
        return True

    def polygons(self, src, dst):
        """The two stored polygons, refused unless both exist with the same number of corners."""
        s_corners, d_corners = selection.stored_corners(src.data), selection.stored_corners(dst.data)
        for o, c in ((src, s_corners), (dst, d_corners)):
            if c is None:
                raise UserError(f"Give '{o.name}' a polygon first: " + selection.HOW_TO_SELECT)
        if len(s_corners) != len(d_corners):
            raise UserError(
                f"Give both polygons the same number of corners: different corner counts, From "
                f"'{src.name}' has {len(s_corners)} corners, To '{dst.name}' has {len(d_corners)}"
            )
        return s_corners, d_corners

    def transfer_source(self, dst):
        """(output name, (values (V, W), attribute type)) of the attribute to carry over, or (None, None)."""
        if not self.transfer:
            return None, None
        out = names.CORR_TRANSFER_PREFIX + self.transfer
        if (
            out in (names.CORR_VERTEX_ATTR, names.CORR_POINT_ATTR, names.CORR_INSIDE_ATTR)
            or len(out.encode()) > names.MAX_NAME
        ):
            raise UserError(
                f"Transfer another attribute: '{self.transfer}' would be written as '{out}', "
                "a name Surface Coords uses itself or one too long"
            )
        got = meshdata.point_values(dst.data, self.transfer)
        if got is None:
            raise UserError(
                f"Name a point or face-corner attribute of To '{dst.name}': it has no '{self.transfer}'"
            )
        return out, got

    def steps(self, context):
        self.use_pref("planar", "tangent", "marker_count", "marker_size")
        src, dst, msg = correspondence_pair(context)
        if src is None:
            raise UserError(msg)
        deps = context.evaluated_depsgraph_get()
        s_geom, d_geom = meshdata.Geometry(src, deps), meshdata.Geometry(dst, deps)
        s_corners, d_corners = self.polygons(src, dst)
        out, src_vals = self.transfer_source(dst)
        me = src.data
        ownership.claim(
            me, names.CORR_VERTEX_ATTR, names.CORR_POINT_ATTR, names.CORR_INSIDE_ATTR, *([out] if out else [])
        )
        planar, tangent, workers = self.planar, self.tangent, self.prefs.workers

        def work(progress):
            return core.correspond(
                s_geom.vertices,
                s_geom.triangles,
                s_corners,
                d_geom.vertices,
                d_geom.triangles,
                d_corners,
                planar=planar,
                tangent=tangent,
                progress=progress,
                workers=workers,
            )

        m, context = yield work
        check_still_there(src, dst)
        n_out = write_correspondence(me, s_geom, m)
        if src_vals is not None:
            write_transfer(me, s_geom, d_geom, m, out, *src_vals)
        self.add_markers(context, src, dst, s_geom, m)
        n = len(m.source_vertices)
        self.report(
            {'WARNING'} if n_out else {'INFO'},
            f"{n} vertices of '{src.name}' (From) mapped onto '{dst.name}' (To)"
            + (
                f"; {n_out} land outside To's polygon (the surfaces differ there; "
                f"'{names.CORR_INSIDE_ATTR}' is False for them)"
                if n_out
                else ""
            )
            + (f"; '{out}' carried over" if out else ""),
        )
        return {'FINISHED'}

    def add_markers(self, context, src, dst, s_geom, m):
        """Marker pairs (the same color on both objects) at the farthest-apart mapped points."""
        scene_objects.remove_helpers(src, scene_objects.MARKERS_KIND, partners=True)
        scene_objects.remove_helpers(dst, scene_objects.MARKERS_KIND, partners=True)
        sv = np.asarray(m.source_vertices, np.int64)
        if self.marker_count <= 0 or not len(sv):
            return
        pick = farthest_points(s_geom.vertices[sv], self.marker_count)
        pal = scene_objects.marker_palette(len(pick))
        r = self.marker_size * s_geom.size()
        scene_objects.add_markers(context, src, s_geom.vertices[sv[pick]], pal, r, "source", partner=dst)
        scene_objects.add_markers(
            context, dst, np.asarray(m.target_points)[pick], pal, r, "target", partner=src
        )


def write_correspondence(me, s_geom, m) -> int:
    """Write the map (target vertex, target point, inside To's polygon) on the From mesh; returns how
    many mapped vertices land outside To's polygon (where the surfaces are not isometric)."""
    sv = np.asarray(m.source_vertices, np.int64)
    vert = np.full(s_geom.n_verts, -1, np.int32)
    vert[sv] = m.target_vertices
    point = np.zeros((s_geom.n_verts, 3))
    point[sv] = m.target_points
    inside = np.zeros(s_geom.n_verts, bool)
    inside[sv] = m.target_inside
    ownership.record(me, names.CORR_VERTEX_ATTR, names.CORR_POINT_ATTR, names.CORR_INSIDE_ATTR)
    meshdata.write_point_attribute(me, names.CORR_VERTEX_ATTR, "INT", vert)
    meshdata.write_point_attribute(me, names.CORR_POINT_ATTR, "FLOAT_VECTOR", point)
    meshdata.write_point_attribute(me, names.CORR_INSIDE_ATTR, "BOOLEAN", inside)
    return int(len(sv) - np.count_nonzero(m.target_inside))


def write_transfer(me, s_geom, d_geom, m, out, vals, dtype):
    """Carry the To attribute ``vals`` (V, W) of type ``dtype`` over to the From mesh as ``out``:
    interpolated in the target triangle, or the target vertex's value for integers and booleans."""
    sv = np.asarray(m.source_vertices, np.int64)
    tri = d_geom.triangles[np.asarray(m.target_faces, np.int64)]
    bary = np.asarray(m.target_barycentric, np.float64)
    mapped = np.einsum("rk,rkw->rw", bary, vals[tri])
    if dtype in ("INT", "BOOLEAN", "INT8"):
        mapped = vals[np.asarray(m.target_vertices, np.int64)]
        dtype = "FLOAT" if dtype != "INT" else "INT"
    dtype = TRANSFERRED_TYPE.get(dtype, dtype)
    full = np.zeros((s_geom.n_verts, meshdata.WIDTH[dtype]))
    full[sv] = mapped[:, : full.shape[1]]
    ownership.record(me, out)
    meshdata.write_point_attribute(me, out, dtype, full)


classes = (OBJECT_OT_surface_coords_correspond,)
