# SPDX-License-Identifier: GPL-3.0-or-later
"""Viewport overlay: numbered corner labels and the polygon's direction (gpu + blf).

Drawn only where there is a window to draw in: under ``bpy.app.background`` (headless scripts, tests) no
draw handler is added. What is drawn comes from :func:`corner_points` and :func:`direction_marks`, plain
functions the tests call headless.
"""

import bmesh
import bpy
import numpy as np

from .. import names, selection
from ..errors import UserError

_handle = None
SCAN_LIMIT = 20000  # Edit Mode: up to this many vertices the corner layer is scanned on every redraw
LABEL_COLOR = (1.0, 0.85, 0.2, 1.0)
LINE_COLOR = (1.0, 0.85, 0.2, 0.8)


def corner_points(obj):
    """[(corner number, vertex index, world position (3,))] of the polygon stored on ``obj``, in order
    (vertex index -1 for a corner on a face: a surface-point polygon from locations or Place Decal).

    Works in Edit Mode too (reads the corner layer of the edit mesh). Empty when there is none.
    """
    if obj is None or obj.type != "MESH":
        return []
    return _vertex_corner_points(obj) or _surface_corner_points(obj)


def _surface_corner_points(obj):
    """The stored surface-point corners, placed on the mesh's loop triangles (base shape)."""
    me = obj.data
    try:
        pts = selection.stored_points(me)
    except UserError:
        return []
    if not pts:
        return []
    tris = me.loop_triangles
    if len(tris) == 0:
        me.calc_loop_triangles()
        tris = me.loop_triangles
    if any(not 0 <= p.face < len(tris) for p in pts):
        return []
    co = np.array(
        [
            np.asarray(p.barycentric) @ np.array([me.vertices[v].co[:] for v in tris[p.face].vertices])
            for p in pts
        ],
        np.float64,
    ).reshape(-1, 3)
    m = np.array(obj.matrix_world, np.float64)
    world = co @ m[:3, :3].T + m[:3, 3]
    return [(k, -1, world[k]) for k in range(len(pts))]


def _vertex_corner_points(obj):
    me = obj.data
    if obj.mode == "EDIT":
        bm = bmesh.from_edit_mesh(me)
        layer = bm.verts.layers.int.get(names.CORNER_ATTR)
        if layer is None:
            return []
        found = None
        hint = me.get(names.POLYGON_PROP)  # the corners as last stored: on big meshes check only those
        if hint is not None and len(bm.verts) > SCAN_LIMIT:
            bm.verts.ensure_lookup_table()
            hint = [int(i) for i in hint]
            if all(0 <= i < len(bm.verts) for i in hint) and [bm.verts[i][layer] for i in hint] == list(
                range(len(hint))
            ):
                found = [(k, i, tuple(bm.verts[i].co)) for k, i in enumerate(hint)]
        if found is None:
            found = sorted((v[layer], v.index, tuple(v.co)) for v in bm.verts if v[layer] >= 0)
        if [k for k, _, _ in found] != list(range(len(found))):
            return []
        idx = [i for _, i, _ in found]
        co = np.array([c for _, _, c in found], np.float64).reshape(-1, 3)
    else:
        try:
            corners = selection.stored_polygon(me)
        except UserError:
            return []
        if corners is None:
            return []
        idx = [int(c) for c in corners]
        verts = me.vertices
        try:  # where the viewport shows them: shape keys and deforming modifiers applied
            shown = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
            if shown is not None and len(shown.vertices) == len(verts):
                verts = shown.vertices
        except (RuntimeError, ReferenceError, AttributeError):
            pass
        co = np.array([verts[i].co[:] for i in idx], np.float64).reshape(-1, 3)
    m = np.array(obj.matrix_world, np.float64)
    world = co @ m[:3, :3].T + m[:3, 3]
    return [(k, idx[k], world[k]) for k in range(len(idx))]


def direction_marks(points2d, size=10.0):
    """Line segments (pairs of 2-D points) drawing the polygon's sides as chords and, at the middle of each
    side, an arrow head pointing from corner k to corner k+1. ``points2d`` (n, 2) in pixels."""
    p = np.asarray(points2d, np.float64).reshape(-1, 2)
    n = len(p)
    segs = []
    for k in range(n):
        a, b = p[k], p[(k + 1) % n]
        segs.append((a, b))
        d = b - a
        length = float(np.hypot(*d))
        if length < 1e-6:
            continue
        d /= length
        mid = a + 0.5 * (b - a)
        nrm = np.array([-d[1], d[0]])
        for s in (1.0, -1.0):
            segs.append((mid, mid - size * d + s * 0.6 * size * nrm))
    return segs


def _draw():
    import blf
    import gpu
    from bpy_extras.view3d_utils import location_3d_to_region_2d
    from gpu_extras.batch import batch_for_shader

    context = bpy.context
    wm = context.window_manager
    if not getattr(wm, "surface_coords_show_corners", True):
        return
    obj = context.active_object
    pts = corner_points(obj)
    if not pts:
        return
    region, rv3d = context.region, context.region_data
    if region is None or rv3d is None:
        return
    p2 = [location_3d_to_region_2d(region, rv3d, w) for _, _, w in pts]
    if any(p is None for p in p2):
        return
    xy = np.array([(p.x, p.y) for p in p2], np.float64)
    segs = direction_marks(xy)
    coords2 = [tuple(map(float, q)) for s in segs for q in s]
    shader = gpu.shader.from_builtin("UNIFORM_COLOR")
    batch = batch_for_shader(shader, "LINES", {"pos": coords2})
    gpu.state.blend_set("ALPHA")
    shader.bind()
    shader.uniform_float("color", LINE_COLOR)
    batch.draw(shader)
    gpu.state.blend_set("NONE")
    font = 0
    blf.size(font, 16 * context.preferences.system.ui_scale)
    blf.color(font, *LABEL_COLOR)
    for (k, _vi, _), (x, y) in zip(pts, xy):
        blf.position(font, x + 6, y + 6, 0)
        blf.draw(font, str(k))


def register_extra():
    global _handle
    bpy.types.WindowManager.surface_coords_show_corners = bpy.props.BoolProperty(
        name="Corner Labels",
        default=True,
        description="Show the stored polygon's corner numbers and direction in the 3D viewport",
    )
    if not bpy.app.background and _handle is None:
        _handle = bpy.types.SpaceView3D.draw_handler_add(_draw, (), "WINDOW", "POST_PIXEL")


def unregister_extra():
    global _handle
    if _handle is not None:
        bpy.types.SpaceView3D.draw_handler_remove(_handle, "WINDOW")
        _handle = None
    del bpy.types.WindowManager.surface_coords_show_corners


def is_drawing() -> bool:
    return _handle is not None


classes = ()
