# SPDX-License-Identifier: GPL-3.0-or-later
"""Names of everything the add-on writes (scripts rely on them: keep them stable).

Naming scheme: data that scripts and node trees read by name is snake_case with one
prefix per feature: ``surface_coord_*`` (coordinates), ``surface_corr_*`` (correspondence). Things a user
meets in Blender's lists (UV map, color attributes, materials, images, helper objects) start with
``Surface`` in CamelCase, as Blender names its own data ("UVMap", "Color"). One attribute per corner
rather than one multi-component attribute: a polygon may have more than four corners (Blender's widest
float attribute has four components), a shader's Attribute node and a Geometry Nodes field read a single
float by name, and exporters (glTF ``_SURFACE_COORD_0``...) keep one channel per corner.
"""

import re

CORNER_ATTR = "surface_coord_corner"  # INT, POINT: corner number or -1
INSIDE_ATTR = "surface_coord_inside"  # BOOLEAN, POINT
COORD_PREFIX = "surface_coord_"  # FLOAT, POINT: surface_coord_0 ... _{n-1}
COORD_RE = re.compile(r"^surface_coord_(\d+)$")
DECAL_UV = "SurfaceDecal"  # UV map (FLOAT2, CORNER)
LAYOUT_UV = "SurfaceLayout"  # UV map (FLOAT2, CORNER): seamless layout of several quads
COLORS_ATTR = "SurfaceColors"  # color attribute (FLOAT_COLOR, POINT)
PREVIEW_ATTR = "SurfaceCoordPreview"  # color attribute (FLOAT_COLOR, POINT)
CORR_VERTEX_ATTR = "surface_corr_vertex"  # INT, POINT: target vertex or -1
CORR_POINT_ATTR = "surface_corr_point"  # FLOAT_VECTOR, POINT: target surface point (world space)
CORR_INSIDE_ATTR = "surface_corr_inside"  # BOOLEAN, POINT: the target point lies inside the To polygon
CORR_TRANSFER_PREFIX = "surface_corr_"  # transferred attribute X -> surface_corr_X
STATE_PROP = "surface_coords"  # ID property on the mesh: what was computed, on what
PLACEMENT_PROP = (
    "surface_coords_placement"  # ID property on the mesh: the last Place Decal (center, size, corners)
)
DECAL_MASK_ATTR = "surface_coord_decal_inside"  # BOOLEAN, POINT: inside the placed decal
DECAL_UV_ATTR = "surface_coord_decal_uv"  # BOOLEAN, POINT: has decal UVs (inside or the ring just outside)
POLYGON_PROP = "surface_coords_polygon"  # ID property on the mesh: the stored corners (mirror, for drawing)
CORNER_POINTS_PROP = "surface_coords_corner_points"  # ID property on the mesh: a stored surface-point polygon
POLYGON_SOURCE_PROP = (
    "surface_coords_polygon_source"  # ID property on the mesh: where the stored polygon came from
)
OWNED_PROP = "surface_coords_owned"  # ID property on the mesh: names of the layers we created
RESTORE_PROP = "surface_coords_restore"  # ID property on the mesh: the user's active layers before us
HELPER_PROP = "surface_coords_helper"  # ID property tagging helper objects we create
OWNER_PROP = "surface_coords_owner"  # ID property on a helper: the object it belongs to (ID pointer)
PARTNER_PROP = "surface_coords_partner"  # ID property on a marker helper: the other object of the pair
CREATED_PROP = "surface_coords_created"  # ID property tagging materials and images we created
CREATED_NAME_PROP = "surface_coords_created_name"  # ...and the name it had then (renamed: the user's)
DECAL_MATERIAL_SUFFIX = " (SurfaceDecal)"
DECAL_GRID_IMAGE = "SurfaceDecal Grid"
SIDES_MATERIAL = "SurfaceCoords Sides"
HELPER_SUFFIX = ".SurfaceCoords."  # helper objects: "<owner>.SurfaceCoords.sides" / ".markers"
ISO_LINES = 20
MAX_NAME = 63  # Blender's attribute name limit (bytes)

# Layers (attributes, UV maps) only we may write: a user's layer with one of these names is refused.
_FIXED = {
    CORNER_ATTR,
    INSIDE_ATTR,
    PREVIEW_ATTR,
    CORR_VERTEX_ATTR,
    CORR_POINT_ATTR,
    CORR_INSIDE_ATTR,
    DECAL_UV,
    DECAL_MASK_ATTR,
    DECAL_UV_ATTR,
}


def coord_attr(i: int) -> str:
    return f"{COORD_PREFIX}{i}"


# Several placed decals per object: decal k has its own UV map and masks (decal 0 the names above)
DECALS_PROP = "surface_coords_decals"  # ID property on the mesh: every placed decal's record, by number
DECAL_ID_PROP = "surface_coords_decal_id"  # ID property on a decal handle: the decal it drives
DECAL_HANDLES_PROP = "surface_coords_decal_handles"  # ID property on an object: {decal: its one handle}
MAX_UV_MAPS = 8  # Blender's limit per mesh
DECAL_N_RE = re.compile(r"^(SurfaceDecal\.\d+|surface_coord_decal_(inside|uv)_\d+)$")


def decal_layers(k: int) -> tuple:
    """(UV map, inside mask, has-UV mask) names of placed decal ``k``."""
    if k == 0:
        return DECAL_UV, DECAL_MASK_ATTR, DECAL_UV_ATTR
    return f"{DECAL_UV}.{k}", f"{DECAL_MASK_ATTR}_{k}", f"{DECAL_UV_ATTR}_{k}"


def is_reserved(name: str) -> bool:
    """A name our operators write themselves (coordinates, corners, preview, correspondence, decal UV)."""
    return (
        name in _FIXED
        or bool(COORD_RE.match(name))
        or name.startswith(CORR_TRANSFER_PREFIX)
        or bool(DECAL_N_RE.match(name))
    )
