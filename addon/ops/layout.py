# SPDX-License-Identifier: GPL-3.0-or-later
"""Seamless Layout UV: several quads sharing sides, one UV map 'SurfaceLayout'.

Each quad maps to its cell of a regular grid in UV space (:func:`core.layout_uv`); edge linearity makes
adjacent quads agree on their shared sides, so a tiled texture runs across them without a seam. The
layout is marked in Edit Mode by selected edge loops (a strip or grid of cells whose sides are the
selected edges: :func:`core.layout_from_edges`), or comes from a script (or the redo panel) as corner
lists; the UV map is ours (recorded in the owned-layer registry: Clear removes it and gives back the
active UV map).
"""

import bpy
import numpy as np
from bpy.props import BoolProperty, IntProperty, StringProperty

from ... import core
from .. import meshdata, names, ownership
from ..errors import UserError
from ..outputs import uv_map
from .base import SKIP, SurfaceCoordsOperator


def parse_polygons(text: str, n_verts: int) -> np.ndarray:
    """'a b c d; e f g h' (commas allowed) -> (k, 4) vertex indices, checked."""
    quads = []
    for k, part in enumerate(p for p in text.replace(",", " ").split(";") if p.strip()):
        # int() also reads other scripts' digits ('\u0661' is 1): only 0-9 are vertex numbers
        if not all(t.isascii() and t.isdigit() for t in part.split()):
            raise UserError(f"Give whole vertex numbers (digits 0-9): quad {k} is '{part.strip()}'")
        quad = [int(t) for t in part.split()]
        if len(quad) != 4:
            raise UserError(f"Give 4 corners per quad: quad {k} has {len(quad)} ('{part.strip()}')")
        bad = [v for v in quad if not 0 <= v < n_verts]
        if bad:
            raise UserError(f"Use vertices 0 to {n_verts - 1}: quad {k} names vertex {bad[0]}")
        quads.append(quad)
    if not quads:
        raise UserError(
            "Give the layout's quads: corner lists like '0 1 12 11; 1 2 13 12', "
            "bottom-left, bottom-right, top-right, top-left of each cell, cells row by row; or select "
            "its edge loops in Edit Mode"
        )
    return np.array(quads, np.int64)


def selected_edges(me) -> np.ndarray:
    """(k, 2) the selected edges (mesh data synced from Edit Mode)."""
    esel = meshdata.vertex_flags(me, "select", "edges")
    ev = np.empty(len(me.edges) * 2, np.int32)
    me.edges.foreach_get("vertices", ev)
    return ev.reshape(-1, 2)[esel].astype(np.int64)


class MESH_OT_surface_coords_layout(SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Write one seamless UV map 'SurfaceLayout' for a strip or grid of quads sharing sides, "
        "marked by selected edge loops or given as corner lists"
    )
    bl_idname = "mesh.surface_coords_layout"
    bl_label = "Seamless Layout UV"
    reads_selection = False

    polygons: StringProperty(
        name="Quads",
        default="",
        options=SKIP,
        description="Quads as corner vertex lists separated by ';', row by row, corners counter-clockwise "
        "from bottom-left (empty: the selected edge loops)",
    )
    checked = (("columns", "whole", 1, 1000),)
    columns: IntProperty(
        name="Columns",
        default=1,
        soft_min=1,
        soft_max=1000,
        options=SKIP,
        description="Cells per row of the layout, for corner lists (edge loops give their own)",
    )
    set_active: BoolProperty(
        name="Make UV Map Active", default=True, description="Make 'SurfaceLayout' the active UV map"
    )

    def run(self, context, progress):
        obj = context.active_object
        me = obj.data
        geom = meshdata.Geometry(obj, context.evaluated_depsgraph_get())
        if self.polygons.strip() or not self._was_edit:
            quads, columns = parse_polygons(self.polygons, geom.n_verts), self.columns
            source = ""
        else:
            edges = selected_edges(me)
            if len(edges) == 0:
                raise UserError(
                    "Select the layout's edge loops (Alt-click the loops that bound the cells of a strip "
                    "or grid of quads), or give the quads' corner lists"
                )
            quads, columns = core.layout_from_edges(geom.vertices, geom.triangles, edges)
            source = f" from {len(edges)} selected edges"
        ownership.claim(me, names.LAYOUT_UV)
        lay = core.layout_uv(
            geom.vertices,
            geom.triangles,
            quads,
            columns,
            progress=progress,
            workers=self.prefs.workers,
        )
        known = ~np.isnan(lay.uv[:, 0])
        uv = np.where(known[:, None], lay.uv, -1.0)
        uv = uv_map.spread_neighbours(uv, known, geom.edges)
        with meshdata.object_mode(obj):
            notes = uv_map.write_owned_uv(me, names.LAYOUT_UV, uv, self.set_active)
        self.report(
            {'INFO'},
            f"'{names.LAYOUT_UV}': {len(quads)} quads in {columns} columns{source} on "
            f"{int(known.sum())} vertices, largest jump across a shared side "
            f"{lay.shared_jump:.1e} cells" + "".join(f"; {t}" for t in notes),
        )
        return {'FINISHED'}


classes = (MESH_OT_surface_coords_layout,)
