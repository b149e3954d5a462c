# SPDX-License-Identifier: GPL-3.0-or-later
"""The preview a moving decal handle shows until the exact decal is computed.

The exact decal's UV map is a map of the surface around it: an affine fit of its UVs against the
tangent-plane coordinates of its inside vertices gives that map's axes (flip included). A handle's
move, turn and scale then become one 2-D affine transform of the cached exact UVs: the new centre's
position in the old decal's tangent plane (a move to first order), the turn of its X axis about the
normal, the ratio of the sizes. A mesh decal's own object (:mod:`.mesh_decal`) is previewed the same
way through its UV map. No geodesic is computed; the vertices that have decal UVs stay the
same (a preview moved beyond the old decal shows it clipped there) until the exact decal replaces it.
"""

import numpy as np

from .. import meshdata, names
from . import decal_handle, mesh_decal

#: on the handle: its world matrix when the preview was last drawn (absent or empty: the decal is exact)
PREVIEW_PROP = "surface_coords_preview"
_EXACT = {}  # (owner object pointer, decal number) -> the exact decal's loop UVs, loop mask and affine fit
stats = {"read_back": 0}  # how often a preview read the exact decal's UV map back from the mesh


def forget(owner=None, k=None) -> None:
    """Drop the cached exact UVs (of decal ``k`` of object ``owner``, or all): the decal was written
    again."""
    if owner is None:
        _EXACT.clear()
    else:
        _EXACT.pop((owner.as_pointer(), int(k)), None)


def axes(rec):
    """(centre (3,), unit width axis (3,), unit height axis (3,)) of a placed decal's record."""
    m = decal_handle.placement_frame(rec)
    x, y = m[:3, 0], m[:3, 1]
    return m[:3, 3], x / np.linalg.norm(x), y / np.linalg.norm(y)


def fit_map(points, uv, center, x_axis, y_axis):
    """(A (2, 2), b (2,)) with uv ≈ A l + b, l the tangent-plane coordinates (along ``x_axis``,
    ``y_axis``, scene units) of ``points`` (N, 3) about ``center``; least squares over N >= 3 rows."""
    d = np.asarray(points, np.float64) - center
    lhs = np.c_[d @ x_axis, d @ y_axis, np.ones(len(d))]
    sol = np.linalg.lstsq(lhs, np.asarray(uv, np.float64), rcond=None)[0]
    return sol[:2].T, sol[2]


def moved_uv(uv, fit, shift, turn, scale):
    """UVs (N, 2) of a decal whose map ``fit`` (A, b) moved by ``shift`` (2,) in its tangent plane,
    turned by ``turn`` (radians, counter-clockwise about the normal) and scaled by ``scale`` (2,),
    the new size over the old along its own width and height: uv' = A S R(-turn) (A^-1 (uv - b) -
    shift) + b."""
    A, b = fit
    c, s = np.cos(turn), np.sin(turn)
    R = np.array([[c, s], [-s, c]])
    M = A @ np.diag(1.0 / np.asarray(scale, np.float64)) @ R
    local = (np.asarray(uv, np.float64) - b) @ np.linalg.inv(A).T - shift
    return local @ M.T + b


def target(owner, k, rec):
    """(object, UV map, inside mask, has-UV mask or None) whose UV map shows decal ``k`` of ``owner``,
    or None when it has none to preview."""
    if rec.get("output") == "MESH":  # its own object, every corner with a UV
        ob = mesh_decal.find(owner, k)
        return None if ob is None else (ob, mesh_decal.UV_NAME, mesh_decal.INSIDE_ATTR, None)
    if not rec.get("uv") or not rec.get("mask") or not rec.get("has_uv"):
        return None
    return owner, rec["uv"], rec["mask"], rec["has_uv"]


def _same_key(rec, me) -> tuple:
    """What the kept exact UVs hold for: the same exact decal on the same mesh (placed again, the mesh
    edited, or another object at the same address after a deletion: captured again)."""
    return (tuple(rec.get("corner_xyz", ())), len(me.loops), me.session_uid)


def _capture(owner, k, rec):
    where = target(owner, k, rec)
    if where is None:
        return None
    ob, uv_name, inside_name, has_name = where
    me = ob.data
    key = (owner.as_pointer(), int(k))
    got = _EXACT.get(key)
    same = _same_key(rec, me)
    if got is not None and got["same"] == same:
        got["mesh"] = me  # the same mesh; its Python wrapper may be a new one
        return got
    layer = me.uv_layers.get(uv_name)
    if layer is None:
        return None
    loops = np.empty(len(me.loops) * 2, np.float32)
    layer.uv.foreach_get("vector", loops)
    stats["read_back"] += 1
    loops = loops.reshape(-1, 2)
    lv = meshdata.loop_vertices(me)
    n = len(me.vertices)
    has = np.ones(n, bool) if has_name is None else _bool_attr(me, has_name, n)
    inside = _bool_attr(me, inside_name, n)
    if has is None or inside is None or inside.sum() < 3:
        return None
    # a move rewrites only the decal's loops in ``work`` (the rest of the map stays as it is)
    moved = np.flatnonzero(has[lv])
    per_vertex = np.zeros((n, 2))
    per_vertex[lv[moved]] = loops[moved]  # the inside vertices are among the decal's
    idx = np.flatnonzero(inside)
    return _keep(key, same, me, uv_name, loops, moved, (_world(ob, idx), per_vertex[idx]), rec)


def _keep(key, same, me, uv_name, loops, moved, inside, rec):
    """Keep the exact decal's ``loops`` (L, 2) float32 UV map of ``me``, ``moved`` its face corners
    with decal UVs, ``inside``: (world positions (N, 3), UVs (N, 2)) of its inside vertices."""
    got = {
        "loops": loops,
        "moved": moved,
        "exact": loops[moved].astype(np.float64),
        "fit": fit_map(*inside, *axes(rec)),
        "same": same,
        "mesh": me,
        "uv": uv_name,
    }
    _EXACT[key] = got
    return got


def keep_written(owner, k, rec, loops, moved, inside) -> None:
    """Keep what decal ``k`` of ``owner`` (a material layer, its record ``rec``) was just written with,
    so that its next preview need not read it back: ``loops`` (L, 2) float32 its UV map as written,
    ``moved`` (K,) the face corners with decal UVs, ``inside``: (world positions (N, 3), UVs (N, 2))
    of its inside vertices. A mesh decal's own small mesh is read back instead."""
    where = target(owner, k, rec)
    if where is None or where[0] is not owner:
        return
    me = owner.data
    _keep((owner.as_pointer(), int(k)), _same_key(rec, me), me, where[1], loops, moved, inside, rec)


def _bool_attr(me, name, n):
    a = me.attributes.get(name)
    if a is None or len(a.data) != n:
        return None
    buf = np.empty(n, bool)
    a.data.foreach_get("value", buf)
    return buf


def _world(obj, idx):
    """(k, 3) world positions of the vertices ``idx`` (k,) of ``obj``'s mesh."""
    co = meshdata.positions(obj.data).reshape(-1, 3)[idx].astype(np.float64)
    m = np.array(obj.matrix_world, np.float64)
    return co @ m[:3, :3].T + m[:3, 3]


def transform_of(rec, matrix):
    """(shift (2,), turn, scale (2,)) that take the placed decal ``rec`` to the handle's world matrix
    ``matrix`` (4, 4): the new centre and X axis in the old tangent plane, the sizes' ratios."""
    c0, x0, y0 = axes(rec)
    m = np.asarray(matrix, np.float64)
    d = m[:3, 3] - c0
    x1 = m[:3, 0]
    w1, h1 = np.linalg.norm(m[:3, 0]), np.linalg.norm(m[:3, 1])
    scale = np.array([w1 / rec["width"], h1 / rec["height"]])
    return np.array([d @ x0, d @ y0]), float(np.arctan2(x1 @ y0, x1 @ x0)), scale


def show(owner, k, rec, matrix) -> bool:
    """Write the preview of decal ``k`` of ``owner`` for the handle at ``matrix`` into its UV map
    (Object Mode); False when there is nothing to preview (no UV map or inside mask)."""
    got = _capture(owner, k, rec)
    if got is None:
        return False
    if "work" not in got:  # the map the previews are drawn in (the rest of it stays as written)
        got["work"] = got["loops"].copy()
    work = got["work"]
    work[got["moved"]] = moved_uv(got["exact"], got["fit"], *transform_of(rec, matrix))
    meshdata.write_uv_map(got["mesh"], got["uv"], work)
    return True


def restore(owner, k, rec) -> None:
    """Put decal ``k``'s exact UVs back (a preview whose exact update failed must not stay)."""
    got = _EXACT.get((owner.as_pointer(), int(k)))
    where = target(owner, k, rec)
    if got is not None and where is not None:
        me = where[0].data
        if me.session_uid == got["same"][2] and me.uv_layers.get(got["uv"]) is not None:
            meshdata.write_uv_map(me, got["uv"], got["loops"])
    forget(owner, k)


def state_text(owner, k) -> str:
    """For the panel: 'Preview ...' while decal ``k`` of ``owner`` shows its handle's preview,
    'Exact' when it has a handle and no preview, '' without a handle."""
    got = ""
    for e in decal_handle.handles(owner):
        if int(e.get(names.DECAL_ID_PROP, 0)) == int(k):
            if e.get(PREVIEW_PROP):
                return "Preview (exact when the Control Empty rests)"
            got = "Exact"
    return got
