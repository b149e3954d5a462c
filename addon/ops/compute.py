# SPDX-License-Identifier: GPL-3.0-or-later
"""Compute Surface Coordinates: the polygon's coordinates, as a modal job from the UI."""

import bpy

from .. import coords, meshdata, preferences
from .base import (
    SurfaceCoordsOperator,
    check_still_there,
    corner_list_text,
    exact_directions_prop,
    item_label,
    planar_prop,
    tangent_prop,
)
from .polygon import CornerInputs


def compute_steps(obj, geom, corners, planar, tangent, exact, workers, source=None):
    """Steps of a compute (see ``SurfaceCoordsOperator.steps``): checks on the main thread, yields the
    core call (or cache hit) as ``work(progress)``, then stores what it returned; returns the coordinates.
    ``source``: where the polygon came from (``selection.SOURCES``; None: as stored)."""
    coords.check_writable(obj.data, len(corners))
    res = coords.cached(geom, corners, planar, tangent, exact)  # a hit is instant: no job
    if res is None:

        def work(progress):
            return coords.compute_uncached(
                geom, corners, planar, tangent, progress, exact=exact, workers=workers
            )

        res, _context = yield work
        check_still_there(obj)
        coords.remember(res)
    with meshdata.object_mode(obj):
        coords.write(obj, res, source)
    return res


class MESH_OT_surface_coords_compute(CornerInputs, SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Compute surface coordinates inside the polygon: the corners clicked in order, a closed "
        "edge loop, or the stored polygon"
    )
    bl_idname = "mesh.surface_coords_compute"
    bl_label = "Compute Surface Coordinates"
    redo_rows = ("planar", "tangent", "exact")
    # a script may give corner_vertices / corner_locations, which poll cannot see: the polygon is
    # looked for when it runs (the same message as the other operators' poll)
    needs_polygon = False
    background_job = True

    planar: planar_prop()
    tangent: tangent_prop()
    exact: exact_directions_prop()

    def steps(self, context):
        self.use_pref("planar", "tangent")
        obj = context.active_object
        given, source = self.given_corners(context, obj)
        if given is not None:
            geom = meshdata.Geometry(obj, context.evaluated_depsgraph_get())
            corners = given
        else:
            obj, geom, corners = self.polygon(context)
            source = "SELECTION" if self.selected is not None else None
        res = yield from compute_steps(
            obj, geom, corners, self.planar, self.tangent, self.exact, self.prefs.workers, source
        )
        shape = " (shape as shown: shape keys and modifiers applied)" if geom.evaluated else ""
        self.report(
            {'INFO'},
            f"Coordinates on {len(res.vertices)} vertices, {res.n} corners "
            f"({corner_list_text(res.polygon)}), "
            f"{item_label(preferences.PLANAR_ITEMS, self.planar)}, "
            f"{item_label(preferences.TANGENT_ITEMS, self.tangent)}{shape}",
        )
        return {'FINISHED'}


classes = (MESH_OT_surface_coords_compute,)
