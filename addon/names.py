# SPDX-License-Identifier: GPL-3.0-or-later
"""Names of everything the add-on writes (scripts rely on them: keep them stable)."""
import re

CORNER_ATTR = "surface_coord_corner"        # INT, POINT: corner number or -1
INSIDE_ATTR = "surface_coord_inside"        # BOOLEAN, POINT
COORD_PREFIX = "surface_coord_"             # FLOAT, POINT: surface_coord_0 ... _{n-1}
COORD_RE = re.compile(r"^surface_coord_(\d+)$")
DECAL_UV = "SurfaceDecal"                   # UV map (FLOAT2, CORNER)
COLORS_ATTR = "SurfaceColors"               # colour attribute (FLOAT_COLOR, POINT)
PREVIEW_ATTR = "SurfaceCoordPreview"        # colour attribute (FLOAT_COLOR, POINT)
CORR_VERTEX_ATTR = "surface_corr_vertex"    # INT, POINT: target vertex or -1
CORR_POINT_ATTR = "surface_corr_point"      # FLOAT_VECTOR, POINT: target surface point (world space)
CORR_TRANSFER_PREFIX = "surface_corr_"      # transferred attribute X -> surface_corr_X
STATE_PROP = "surface_coords"               # ID property on the mesh: what was computed, on what
HELPER_PROP = "surface_coords_helper"       # ID property tagging helper objects we create
DECAL_MATERIAL_SUFFIX = " (SurfaceDecal)"
ISO_LINES = 20


def coord_attr(i: int) -> str:
    return f"{COORD_PREFIX}{i}"
