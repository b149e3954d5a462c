# SPDX-License-Identifier: GPL-3.0-or-later
"""Where the polygon comes from: the Edit-Mode selection, or the corners stored on the mesh."""

import bmesh
import numpy as np

from . import meshdata, names
from .errors import UserError

HOW_TO_SELECT = (
    "in Edit Mode, Shift-click 3 or more corner vertices one by one in polygon order, "
    "or select one closed edge loop"
)


def selected_polygon(obj):
    """Corner vertex indices from the Edit-Mode selection (mesh data must be synced first).

    Returns None when nothing is selected. Raises UserError for a selection that is not a polygon.
    """
    me = obj.data
    sel = np.flatnonzero(meshdata.vertex_flags(me, "select"))
    if len(sel) == 0:
        return None
    bm = bmesh.from_edit_mesh(me)
    bm.verts.index_update()
    history = []
    for elem in bm.select_history:
        if isinstance(elem, bmesh.types.BMVert) and elem.select and elem.index not in history:
            history.append(elem.index)
    active = bm.select_history.active
    active = active.index if isinstance(active, bmesh.types.BMVert) else None
    if len(sel) < 3:
        raise UserError(
            f"Select 3 or more corners: too few corners, {len(sel)} selected and a polygon needs "
            f"at least 3; " + HOW_TO_SELECT
        )
    if len(history) == len(sel) and set(history) == set(sel.tolist()):
        return np.asarray(history, np.int64)
    loop = closed_loop_order(me, sel, active)
    if loop is None:
        raise UserError(
            f"Select the corners in click order or as one closed edge loop: unordered selection, "
            f"{len(sel)} vertices are selected, {len(history)} clicked, and they are not one closed "
            f"edge loop; " + HOW_TO_SELECT
        )
    return loop


def closed_loop_order(me, sel: np.ndarray, start=None):
    """Vertices of the selected edges in loop order, if they form exactly one closed loop."""
    esel = meshdata.vertex_flags(me, "select", "edges")
    ev = np.empty(len(me.edges) * 2, np.int32)
    me.edges.foreach_get("vertices", ev)
    e = ev.reshape(-1, 2)[esel]
    if len(e) != len(sel) or len(e) < 3:
        return None
    deg = np.bincount(e.ravel(), minlength=len(me.vertices))
    if not np.array_equal(np.flatnonzero(deg), sel) or np.any(deg[sel] != 2):
        return None
    nbr = {}
    for a, b in e.tolist():
        nbr.setdefault(a, []).append(b)
        nbr.setdefault(b, []).append(a)
    first = int(start) if start is not None and start in nbr else int(sel[0])
    order = [first]
    prev, cur = None, first
    a, b = nbr[first]
    cur = min(a, b)
    prev = first
    while cur != first:
        order.append(cur)
        n0, n1 = nbr[cur]
        prev, cur = cur, (n1 if n0 == prev else n0)
        if len(order) > len(sel):
            return None
    if len(order) != len(sel):
        return None  # several loops
    return np.asarray(order, np.int64)


def stored_polygon(me):
    """Corners stored in ``surface_coord_corner`` (ordered), or None. Raises UserError if damaged."""
    got = meshdata.read_attribute(me, names.CORNER_ATTR)
    if got is None:
        return None
    vals, dt, domain = got
    if dt != "INT" or domain != "POINT":
        raise UserError(
            f"Select the corners again in Edit Mode and run Compute: attribute "
            f"'{names.CORNER_ATTR}' is not an INT point attribute"
        )
    vals = vals.ravel()
    idx = np.flatnonzero(vals >= 0)
    if len(idx) == 0:
        return None
    num = vals[idx]
    order = np.argsort(num, kind="stable")
    if not np.array_equal(num[order], np.arange(len(idx))):
        raise UserError(
            f"Select the corners again in Edit Mode and run Compute: the stored polygon in "
            f"'{names.CORNER_ATTR}' is damaged (corner numbers {sorted(set(num.tolist()))[:8]} are "
            "not 0..n-1 once each)"
        )
    return idx[order].astype(np.int64)


def corner_attribute_values(n_verts: int, corners) -> np.ndarray:
    vals = np.full(n_verts, -1, np.int32)
    vals[np.asarray(corners, np.int64)] = np.arange(len(corners), dtype=np.int32)
    return vals


# ---- surface-point polygons (corners on faces: from world locations or a placed decal) --------------

#: where a stored polygon came from (ID property ``surface_coords_polygon_source``), as the panel says it
SOURCES = {
    "SELECTION": "vertex selection",
    "VERTICES": "vertex indices (script)",
    "LOCATIONS": "locations on the surface",
    "PLACEMENT": "Place Decal",
    "ATTRIBUTE": "corner attribute",
}


def topology_key(me) -> list:
    """What a surface point's face index depends on (the mesh's loop triangles): counts that the panel
    can compare cheaply; operators also compare the triangles' checksum (``Geometry.topology()``)."""
    return [len(me.vertices), len(me.polygons), len(me.loops)]


def stored_points(me):
    """The stored surface-point polygon as a list of ``core.SurfacePoint`` (faces index the mesh's loop
    triangles), or None. Raises UserError when it is damaged or the mesh's faces changed since."""
    from .. import core

    st = me.get(names.CORNER_POINTS_PROP)
    if st is None:
        return None
    try:
        flat = np.asarray(list(st["points"]), np.float64).reshape(-1, 4)
        topo = [int(x) for x in st["topology"]]
    except (KeyError, TypeError, ValueError):
        raise UserError(
            "Give the polygon again (Set Polygon, or place the decal again): the stored surface-point "
            f"polygon '{names.CORNER_POINTS_PROP}' is damaged"
        ) from None
    if topo != topology_key(me):
        raise UserError(
            "Give the polygon again (Set Polygon, or place the decal again): the mesh's faces changed "
            "since its corners were stored on them"
        )
    return [core.SurfacePoint(int(f), b) for f, *b in flat]


def stored_corners(me):
    """The stored polygon: vertex indices (array) from ``surface_coord_corner`` when it holds corners, else
    the stored surface points (list), else None. Raises UserError if damaged."""
    got = stored_polygon(me)
    if got is not None:
        return got
    return stored_points(me)


def polygon_source(me) -> str:
    """Key of :data:`SOURCES` for the stored polygon ('' when none is stored)."""
    try:
        vertex = stored_polygon(me) is not None
    except UserError:
        vertex = True
    src = str(me.get(names.POLYGON_SOURCE_PROP, ""))
    if vertex:
        return src if src in ("SELECTION", "VERTICES") else "ATTRIBUTE"
    if me.get(names.CORNER_POINTS_PROP) is not None:
        return src if src in ("LOCATIONS", "PLACEMENT") else "LOCATIONS"
    return ""


def is_points(corners) -> bool:
    return (
        corners is not None
        and not isinstance(corners, np.ndarray)
        and any(not isinstance(c, (int, np.integer)) for c in corners)
    )


def corner_label(c) -> str:
    """'v12' for a vertex corner, 'f340' for a corner on a face (surface point)."""
    if isinstance(c, (int, np.integer)):
        return f"v{int(c)}"
    return f"f{int(c.face)}"
