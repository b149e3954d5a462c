# SPDX-License-Identifier: GPL-3.0-or-later
"""Mesh decals in a bake: which ones are baked, each one's UVs on the target's own face corners, and
how their passes are laid over the target's look.

A mesh decal object (:mod:`.mesh_decal`) holds copies of the target's faces under the decal, in the
target's face order, and records the target vertex of each of its vertices: each of its face corners is
one of the target's, so its UVs can be written on the target's own corners. Cycles then bakes the target
itself (no ray cast from one object to another, so no cage or extrusion to tune): once showing the decal
material's colour and once its alpha, both read through that temporary UV map. The passes are laid
"over" the target's look in scene-linear values, in decal order: a later decal over an earlier one, and
every mesh decal over the material decals, as the lifted objects lie over the surface. The target's
corners outside the decal get UVs far outside the image, where the decal's clipped image is transparent.
"""

import numpy as np

from .. import names
from ..errors import UserError
from . import bake_material, decal_records, mesh_decal

#: the temporary UV map on the target while a bake runs (no leading dot: Blender would hide a leftover)
TEMP_UV = "SurfaceBake Decals"
OUTSIDE_UV = -4.0  # UV of the target's corners outside a decal: the clipped image is transparent there


def baked_mesh_decals(owner) -> tuple:
    """The mesh decals a bake lays over ``owner``'s look: ([(object, material)] in decal order, notes for
    the report on those left out). One the user hid is left out; one our Replace Material hid is baked."""
    got, notes = [], []
    for k, rec in sorted(decal_records.decals_of(owner.data).items()):
        ob = mesh_decal.find(owner, k)
        if ob is None:
            if rec.get("output") == "MESH":
                notes.append(
                    f"decal {k}'s mesh decal object is gone (Update Decals cuts it again): not baked"
                )
            continue
        if not ob.visible_get() and bake_material.HIDDEN_PROP not in ob:
            notes.append(f"the mesh decal '{ob.name}' is hidden: not baked")
            continue
        mat = next((s.material for s in ob.material_slots if s.material is not None), None)
        if ob.type != "MESH" or mat is None:
            notes.append(f"the mesh decal '{ob.name}' shows no material: not baked")
            continue
        got.append((ob, mat))
    return got, notes


def _ints(coll, key, n):
    out = np.empty(n, np.int32)
    coll.foreach_get(key, out)
    return out.astype(np.int64)


def loop_uv(owner, ob) -> np.ndarray:
    """(L, 2) float32: mesh decal ``ob``'s UVs on each face corner of ``owner``'s mesh (``OUTSIDE_UV`` on
    the corners of faces the decal does not hold). UserError when ``ob`` was not cut from the mesh as it
    is now: each of its corners must be the matching corner of the same face of the target."""
    me, dm = owner.data, ob.data
    stale = UserError(
        f"Run Update Decals first: the mesh decal '{ob.name}' was not cut from '{owner.name}' as its mesh "
        "is now; nothing was baked"
    )
    rec = decal_records.decal_record(me, int(ob.get(names.DECAL_ID_PROP, -1))) or {}
    src_attr = dm.attributes.get(mesh_decal.SOURCE_VERTEX_ATTR)
    layer = dm.uv_layers.get(mesh_decal.UV_NAME)
    if (
        rec.get("local_fingerprint", mesh_decal.mesh_checksum(me)) != mesh_decal.mesh_checksum(me)
        or src_attr is None
        or layer is None
        or src_attr.domain != "POINT"
        or src_attr.data_type != "INT"
    ):
        raise stale
    src = _ints(src_attr.data, "value", len(dm.vertices))
    decal_lv = _ints(dm.loops, "vertex_index", len(dm.loops))
    decal_sizes = _ints(dm.polygons, "loop_total", len(dm.polygons))
    start, total, lv, _ = mesh_decal.read_faces(me)
    if len(src) and (src.min() < 0 or src.max() >= len(me.vertices)):
        raise stale
    has = np.zeros(len(me.vertices), bool)
    has[src] = True
    faces = mesh_decal.faces_under(start, total, lv, has)
    sizes = total[faces]
    loops = np.repeat(start[faces] - (np.cumsum(sizes) - sizes), sizes) + np.arange(sizes.sum())
    if not (np.array_equal(sizes, decal_sizes) and np.array_equal(lv[loops], src[decal_lv])):
        raise stale
    uv = np.empty(len(dm.loops) * 2, np.float32)
    layer.uv.foreach_get("vector", uv)
    out = np.full((len(me.loops), 2), OUTSIDE_UV, np.float32)
    out[loops] = uv.reshape(-1, 2)
    return out


def over(under: np.ndarray, color: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """``color`` (N, C) of coverage ``alpha`` (N,) in 0..1 laid over ``under`` (N, C), straight colours
    (what a blended surface in front of another shows)."""
    a = np.clip(alpha, 0.0, 1.0)[:, None]
    return under * (1.0 - a) + color * a


def add_temp_uv(me) -> str:
    """A new, empty UV map on ``me`` for the decals' UVs (the active and render maps stay as they were).
    Returns its name."""
    name, k = TEMP_UV, 0
    while me.uv_layers.get(name) is not None or me.attributes.get(name) is not None:
        k += 1
        name = f"{TEMP_UV}.{k:03d}"
    active = me.uv_layers.active.name if me.uv_layers.active is not None else ""
    render = next((u.name for u in me.uv_layers if u.active_render), "")
    me.uv_layers.new(name=name, do_init=False)
    _set_active(me, active, render)
    return name


def _set_active(me, active, render):
    if active and me.uv_layers.get(active) is not None:
        me.uv_layers.active = me.uv_layers[active]
    if render and me.uv_layers.get(render) is not None:
        me.uv_layers[render].active_render = True


def remove_temp_uv(me, name) -> None:
    """Remove the temporary UV map ``name`` (if there), the active and render maps as they were."""
    layer = me.uv_layers.get(name) if name else None
    if layer is None:
        return
    active = me.uv_layers.active.name if me.uv_layers.active is not None else ""
    render = next((u.name for u in me.uv_layers if u.active_render), "")
    me.uv_layers.remove(layer)
    _set_active(me, active, render)


def show_decal_pass(obj, temp_uv: str, uv: np.ndarray, material, image, look: str):
    """Show a mesh decal's pass on ``obj``: its UVs ``uv`` (L, 2) (:func:`loop_uv`) written into the
    temporary UV map ``temp_uv``, and in every slot an emission copy of its ``material`` (``look``
    'LOOK': its colour, 'OPACITY': its alpha) read through that map. Returns the temporary material."""
    me = obj.data
    me.uv_layers[temp_uv].uv.foreach_set("vector", np.ascontiguousarray(uv, np.float32).ravel())
    me.update()
    mat = bake_material.emission_copy(material, image, look, uv_maps={mesh_decal.UV_NAME: temp_uv})
    for slot in obj.material_slots:
        slot.link = "OBJECT"
        slot.material = mat
    return mat
