# SPDX-License-Identifier: GPL-3.0-or-later
"""The placed decals' records on the mesh (``surface_coords_decals``: each decal's placement, layers and
image, by number) and what follows from them: the decal material's layers, removing one decal.
"""

import bpy
import numpy as np

from .. import meshdata, names, ownership
from ..errors import UserError
from . import decal_handle, materials, mesh_decal, uv_map


def face_normal(geom, face):
    """Unit normal (3,) of triangle ``face`` of ``geom`` (world space)."""
    a, b, c = geom.vertices[geom.triangles[face]]
    n = np.cross(b - a, c - a)
    return n / (np.linalg.norm(n) or 1.0)


def write_decal(obj, geom, k, corners, res, center, record, uv, has_uv, set_active, ready=None) -> list:
    """Write placed decal ``k`` of ``obj`` (Object Mode): its UV map ``uv`` (V, 2), its inside mask, the
    mask of vertices with decal UVs ``has_uv`` (V,), and its record (``record``'s settings with the
    placement: center, normal, corners, layers); it becomes the last placement. ``uv`` None: a mesh
    decal, no layer is written on the object (only the record). ``ready``: the write's arrays computed
    beforehand (``.corner_uv``: the UV map per face corner), or None. Returns report notes."""
    me = obj.data
    uv_name, mask_name, has_name = names.decal_layers(k)
    notes = []
    if uv is not None:
        known = np.zeros(geom.n_verts, bool)
        known[res.vertices] = True
        corner_uv = None if ready is None else ready.corner_uv
        notes = uv_map.write_owned_uv(me, uv_name, uv, set_active, mask_name, has_name, corner_uv=corner_uv)
        # the decal's own inside mask: the coordinates' mask (surface_coord_inside) belongs to the
        # stored polygon's computed coordinates, which a placement leaves alone
        meshdata.write_point_attribute(me, mask_name, "BOOLEAN", known)
        meshdata.write_point_attribute(me, has_name, "BOOLEAN", has_uv)
    look = {"image": record.pop("image"), "material": record.pop("material")}
    record.update(
        {
            "center": [int(center.face)] + [float(b) for b in center.barycentric],
            "center_xyz": [float(x) for x in center.position(geom.vertices, geom.triangles)],
            "normal": [float(x) for x in face_normal(geom, center.face)],
            "corners": [[int(p.face)] + [float(b) for b in p.barycentric] for p in corners],
            "corner_xyz": [float(x) for p in corners for x in p.xyz],
            "inside": int(len(res.vertices)),
            "fingerprint": geom.fingerprint(),
            "decal": k,
            "uv": uv_name,
            "mask": mask_name,
            "has_uv": has_name,
            "n": len(corners),
        }
    )
    record.update(look)
    recs = decals_of(me)
    recs[k] = record
    me[names.DECALS_PROP] = {str(j): r for j, r in sorted(recs.items())}
    me[names.PLACEMENT_PROP] = record
    return notes


def placement_of(me):
    """The last placement stored on a mesh (dict) or None."""
    st = me.get(names.PLACEMENT_PROP)
    return st.to_dict() if hasattr(st, "to_dict") else None


def decals_of(me) -> dict:
    """Every placed decal of a mesh: {number: record} (the record as :func:`placement_of` gives it)."""
    st = me.get(names.DECALS_PROP)
    if st is None or not hasattr(st, "to_dict"):
        last = placement_of(me)  # a file from before several decals
        return {} if last is None else {int(last.get("decal", 0)): last}
    return {int(k): v for k, v in st.to_dict().items()}


def decal_record(me, k):
    return decals_of(me).get(int(k))


def material_layers(recs, images=None) -> list:
    """The decal material's layers ((image, UV map, mask, shape), see ``materials.build_decal_material``)
    of the decals in ``recs`` that show an image, in decal order (a later decal lies over an earlier
    one where they overlap). ``images``: {decal: image} for images not looked up by name."""
    images = images or {}
    layers = []
    for j, r in sorted(recs.items()):
        img = images.get(j) or bpy.data.images.get(r.get("image", ""))
        if r.get("material") and img is not None:
            uv_name, _, has_name = names.decal_layers(j)
            layers.append(
                (
                    img,
                    r.get("uv", uv_name),
                    r.get("has_uv", has_name),
                    (int(r.get("n", len(r.get("corners", [])))), 0.0, bool(r.get("flip")), 1.0),
                )
            )
    return layers


def forget_decal(obj, k):
    """Drop placed decal ``k``'s record and handle (its layers were taken over: Surface Decal writes
    decal 0's UV map from the stored polygon)."""
    me = obj.data
    recs = decals_of(me)
    if k not in recs:
        return
    del recs[k]
    me[names.DECALS_PROP] = {str(j): r for j, r in sorted(recs.items())}
    last = placement_of(me)
    if last is not None and int(last.get("decal", 0)) == k:
        del me[names.PLACEMENT_PROP]
    mesh_decal.remove(obj, k, images=False)  # Surface Decal may show the same image next
    decal_handle.remove_handle(obj, k)


def drop_layers(me, layer_names) -> None:
    """Remove our layers of a decal that is now a mesh decal (a user's layer of that name stays)."""
    uvs = me.uv_layers
    active = uvs.active.name if uvs.active is not None else ""
    for name in layer_names:
        ownership.remove_ours(me, name)
    if active and uvs.get(active) is None:
        ownership.give_back_uv(me)


def rebuild_decal_material(obj, recs, images=None, drop=()):
    """The decal material of ``obj`` with a layer for every decal in ``recs`` that shows an image, and
    Surface Decal's layer (decal 0 from the stored polygon) unless a placed decal 0 replaced it or its
    UV map is in ``drop``; removed when none is left. Returns notes for the report."""
    # Surface Decal's layer has no record to rebuild it from: it is taken as the material shows it
    # (a material from before the layers were tagged shows none, and the layer goes as it did then)
    kept = [
        lay
        for lay in materials.shown_layers(obj)
        if lay[1] == names.DECAL_UV
        and 0 not in recs
        and lay[1] not in drop
        and obj.data.uv_layers.get(lay[1]) is not None
    ]
    layers = kept + material_layers(recs, images)
    if not layers:
        materials.remove_decal(obj)
        return []
    return materials.apply_decal(obj, None, layers=layers)[1]


def last_decal(me):
    """The number of the decal placed last (the last placement, else the highest number), or None."""
    recs = decals_of(me)
    last = placement_of(me)
    if last is not None and int(last.get("decal", 0)) in recs:
        return int(last.get("decal", 0))
    return max(recs) if recs else None


def _numbers(ks) -> str:
    ks = [str(k) for k in sorted(ks)]
    return ks[0] if len(ks) == 1 else ", ".join(ks[:-1]) + " or " + ks[-1]


def _stores_polygon_of(me, rec) -> bool:
    """Whether the stored polygon is this placement's corners (Place Decal stored it, nothing since)."""
    st = me.get(names.CORNER_POINTS_PROP)
    if st is None or me.get(names.POLYGON_SOURCE_PROP) != "PLACEMENT":
        return False
    try:
        stored = np.asarray(list(st["points"]), np.float64)
    except (KeyError, TypeError, ValueError):
        return False
    return np.array_equal(stored, np.asarray(rec.get("corners", []), np.float64).ravel())


def remove_decal(obj, k=None):
    """Remove placed decal ``k`` of ``obj`` (None: the last placed): its UV map and masks (when ours),
    record, handle and material layer; the other decals stay bit for bit. Returns (k, report text).
    Raises UserError, nothing written, when there is no such decal."""
    me = obj.data
    recs = decals_of(me)
    if k is None:
        k = last_decal(me)
    if not recs:
        raise UserError(f"Place a decal first: '{obj.name}' has no placed decal to remove")
    if k not in recs:
        raise UserError(f"Pick decal {_numbers(recs)}: '{obj.name}' has no decal {k}")
    rec = recs.pop(k)
    uv_name, mask_name, has_name = names.decal_layers(k)
    uv_name, mask_name, has_name = (
        rec.get("uv", uv_name),
        rec.get("mask", mask_name),
        rec.get("has_uv", has_name),
    )
    said, notes = [], []
    uvs = me.uv_layers
    active = uvs.active.name if uvs.active is not None else ""
    render = next((u.name for u in uvs if u.active_render), "")
    with meshdata.object_mode(obj):
        for name in (uv_name, mask_name, has_name) if rec.get("output") != "MESH" else ():
            if ownership.remove_ours(me, name):
                said.append(f"'{name}'")
            elif me.attributes.get(name) is not None:
                notes.append(f"'{name}' is yours (not made by Surface Coords) and stays")
        said += [f"'{n}'" for n in mesh_decal.remove(obj, k)]
        forget_decal(obj, k)  # its record (and the last placement, if it was this one) and handle
        if rec.get("material") or any(lay[1] == uv_name for lay in materials.shown_layers(obj)):
            notes += rebuild_decal_material(obj, recs, drop={uv_name})
        # whatever Blender makes active or render when a layer goes: the ones that were stay so
        if uvs.get(active) is not None:
            uvs.active = uvs[active]
        elif active:  # the removed map was active: the user's own map, as before ours
            back = ownership.give_back_uv(me)
            if back:
                notes.append(f"'{back}' is the active UV map again")
        if uvs.get(render) is not None:
            uvs[render].active_render = True
    if _stores_polygon_of(me, rec):
        # The stored polygon is what Compute, Show, Colors, Surface Decal and Correspond work on, not
        # part of the decal: it stays, and so do coordinates computed on it (still right for it, and
        # Colors or Correspond results may have been made from them). Clear or Set Polygon replaces it.
        notes.append(
            f"the stored polygon is still decal {k}'s corners (Show, Colors, Decal use it; "
            "Set Polygon or Clear replaces it)"
        )
    return k, _removal_text(obj.name, k, recs, said, notes)


def _removal_text(obj_name: str, k: int, recs: dict, said: list, notes: list) -> str:
    """The report of decal ``k``'s removal: what went (``said``), which decals stay (``recs``), and
    the ``notes``."""
    left = (
        f"decals {', '.join(str(j) for j in sorted(recs))} stay"
        if len(recs) > 1
        else (f"decal {next(iter(recs))} stays" if recs else "no decal left")
    )
    return (
        f"Decal {k} removed from '{obj_name}'"
        + (f" ({', '.join(said)})" if said else "")
        + f"; {left}"
        + "".join(f"; {n}" for n in notes)
    )
