# SPDX-License-Identifier: GPL-3.0-or-later
"""Baking what an object shows (decals over its look, interpolated colours, the heat map) into a texture.

A :class:`Bake` holds one bake of one object, in steps the operators (:mod:`..ops.bake`) drive:
``begin`` (what Cycles needs: render engine, samples, the object alone selected, a UV map; every
change remembered), one ``start_pass`` per pass (the slots show temporary emission copies,
:mod:`.bake_material`): each look of the object's own materials, then each mesh decal's colour and
alpha read through a temporary UV map on the object (:mod:`.bake_decals`); Cycles' own ``object.bake``
of Emit in between, ``end_pass`` (the pixels kept), then ``finish`` (the passes composited and written
into the output image, everything given back) or ``abort`` (everything given back, nothing written).
Cycles bakes into temporary float images; only a finished bake touches the output image, so a failed
or cancelled one leaves the last result as it was.

The output image "<object> SurfaceBake" is ours (tagged): a bake of the same object writes it again;
a user's image of that name is never touched (Blender numbers ours). It is saved as PNG next to the
.blend when the file has been saved (never over a user's file), otherwise packed into it.
"""

import os

import bpy
import numpy as np

from .. import names, ownership
from ..errors import UserError
from . import bake_decals, bake_material, bake_uv

BAKE_UV = "SurfaceBake"
IMAGE_SUFFIX = " SurfaceBake"
IMAGE_OBJECT_PROP = "surface_coords_bake_object"  # on our output image: the object it was baked from
MAX_RESOLUTION = 16384
_BAKE_SETTINGS = ("margin", "margin_type", "use_clear", "target", "use_selected_to_active", "use_cage")


def uv_triangles(me, uv_name: str) -> np.ndarray:
    """(T, 3, 2) float: the UV corners of the mesh's triangles on UV map ``uv_name``."""
    me.calc_loop_triangles()
    tri_loops = np.empty(len(me.loop_triangles) * 3, np.int32)
    me.loop_triangles.foreach_get("loops", tri_loops)
    uv = np.empty(len(me.loops) * 2, np.float32)
    me.uv_layers[uv_name].uv.foreach_get("vector", uv)
    return uv.reshape(-1, 2)[tri_loops].reshape(-1, 3, 2)


def _bakeable(me, name) -> bool:
    """A UV map of the user's (or a bake map of ours): not a decal's or the layout's, which cover a region."""
    ours = name in ownership.owned(me)
    if ours:
        return name.startswith(BAKE_UV)
    return not (names.is_reserved(name) or name == names.LAYOUT_UV)


def choose_uv(obj, uv_map: str = "") -> tuple:
    """The UV map to bake on: (name or '' when a new one must be made, why the default was not usable).

    ``uv_map`` given: that map, refused (UserError) when missing or unusable. Otherwise the active
    render map, else the first of the user's maps; '' when none is usable (the reason is returned)."""
    me = obj.data
    uvs = me.uv_layers
    if uv_map:
        if uvs.get(uv_map) is None:
            have = ", ".join(f"'{u.name}'" for u in uvs) or "none"
            raise UserError(f"uv_map must name a UV map of '{obj.name}' (it has {have}), or be empty")
        why = bake_uv.problem(uv_triangles(me, uv_map))
        if why:
            raise UserError(
                f"Pick another uv_map, or leave it empty for a new one: '{uv_map}' cannot carry a bake "
                f"({why})"
            )
        return uv_map, ""
    render = next((u.name for u in uvs if u.active_render and _bakeable(me, u.name)), "")
    name = render or next((u.name for u in uvs if _bakeable(me, u.name)), "")
    if not name:
        return "", f"'{obj.name}' has no UV map of its own"
    why = bake_uv.problem(uv_triangles(me, name))
    if why:
        ours = next((u.name for u in uvs if u.name.startswith(BAKE_UV) and u.name in ownership.owned(me)), "")
        if ours and not bake_uv.problem(uv_triangles(me, ours)):
            return ours, ""
        return "", f"its UV map '{name}' cannot carry a bake ({why})"
    return name, ""


def free_layer_name(me, base: str) -> str:
    """``base``, or ``base.001``... the first name no attribute or UV map of ``me`` has."""
    name, k = base, 0
    while me.attributes.get(name) is not None or me.uv_layers.get(name) is not None:
        k += 1
        name = f"{base}.{k:03d}"
    return name


def smart_uv(obj, margin: float) -> str:
    """A new UV map of ours (``SurfaceBake``, or the next free name) from Smart UV Project of every face;
    the mesh's selection, hidden faces and active UV map are given back exactly. Returns its name."""
    me = obj.data
    if len(me.uv_layers) >= names.MAX_UV_MAPS:
        raise UserError(
            f"Remove a UV map first, or name one in uv_map: '{obj.name}' has {len(me.uv_layers)} UV maps, "
            "Blender's most, and the bake needs a new one"
        )
    name = free_layer_name(me, BAKE_UV)
    active = me.uv_layers.active.name if me.uv_layers.active is not None else ""
    flags = {}
    for coll in ("vertices", "edges", "polygons"):
        items = getattr(me, coll)
        for key in ("select", "hide"):
            buf = np.empty(len(items), bool)
            items.foreach_get(key, buf)
            flags[coll, key] = buf
            items.foreach_set(key, np.full(len(items), key == "select"))
    ownership.record(me, name)
    layer = me.uv_layers.new(name=name, do_init=False)
    me.uv_layers.active = layer
    try:
        with bpy.context.temp_override(active_object=obj, object=obj):
            bpy.ops.object.mode_set(mode="EDIT")
            try:
                bpy.ops.uv.smart_project(island_margin=margin, area_weight=0.0, scale_to_bounds=False)
            finally:
                bpy.ops.object.mode_set(mode="OBJECT")
    finally:
        for (coll, key), buf in flags.items():
            getattr(me, coll).foreach_set(key, buf)
        if active and me.uv_layers.get(active) is not None:
            me.uv_layers.active = me.uv_layers[active]
        me.update()
    return name


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """The sRGB transfer function (what an 8-bit colour image stores) of scene-linear values in 0..1."""
    c = np.clip(linear, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


class Bake:
    """One bake of ``obj`` into the image "<object><suffix>" on UV map ``uv_map`` ('' : the default).

    ``sources``: one per material slot (or one when there is none): a material (its emission copy is
    baked), or a colour attribute's name. ``transparent``: the decals alone on a transparent background
    (two passes: colour over black, and coverage), else one pass of the whole look. ``mesh_decals``:
    [(decal object, its material)] laid over that in this order, two passes each (colour, alpha); each
    one's UVs on the object's corners are read here, so that a stale one is refused before anything
    changes."""

    def __init__(
        self,
        context,
        obj,
        sources,
        *,
        resolution,
        margin,
        samples,
        uv_map="",
        transparent=False,
        suffix=IMAGE_SUFFIX,
        mesh_decals=(),
    ):
        self.context, self.obj, self.sources = context, obj, list(sources)
        self.resolution, self.margin, self.samples = int(resolution), int(margin), int(samples)
        self.uv_map, self.transparent, self.suffix = uv_map, bool(transparent), suffix
        self.looks = ["PREMULT", "ALPHA"] if transparent else ["LOOK"]
        self.mesh_decals = list(mesh_decals)
        self.passes = [(look, None) for look in self.looks] + [
            (look, j) for j in range(len(self.mesh_decals)) for look in ("LOOK", "OPACITY")
        ]
        self.uv_name, self.uv_note, self.made_uv, self.temp_uv = "", "", "", ""
        self.pixels, self.notes = [], []
        self._saved = None
        self._temp_materials = []
        self._target = None
        self._added_slot = False
        self.uv_name, why = choose_uv(obj, uv_map)  # refused here, before anything is changed
        if not self.uv_name:
            self.uv_note = why
        self._decal_uv = [bake_decals.loop_uv(obj, ob) for ob, _ in self.mesh_decals]
        more = int(not self.uv_name) + int(bool(self.mesh_decals))
        if len(obj.data.uv_layers) + more > names.MAX_UV_MAPS:
            raise UserError(
                f"Remove a UV map first, or name one in uv_map: '{obj.name}' has {len(obj.data.uv_layers)} "
                f"UV maps, and the bake needs {more} more (Blender holds {names.MAX_UV_MAPS})"
            )

    # ---- what the bake changes, and gives back ----

    def begin(self) -> None:
        """Remember and change what Cycles' bake needs; make the bake's UV map when there is none."""
        ctx, obj, scene = self.context, self.obj, self.context.scene
        vl = ctx.view_layer
        self._saved = {
            "engine": scene.render.engine,
            "samples": scene.cycles.samples if hasattr(scene, "cycles") else None,
            "bake": {
                k: getattr(scene.render.bake, k) for k in _BAKE_SETTINGS if hasattr(scene.render.bake, k)
            },
            "selected": [o for o in vl.objects if o.select_get()],
            "active": vl.objects.active,
            "slots": bake_material.slot_state(obj),
        }
        for o in self._saved["selected"]:
            o.select_set(False)
        obj.select_set(True)
        vl.objects.active = obj
        scene.render.engine = "CYCLES"
        scene.cycles.samples = self.samples
        if not self.uv_name:
            self.uv_name = self.made_uv = smart_uv(obj, min(0.05, 2.0 * self.margin / self.resolution))
        if self.mesh_decals:
            self.temp_uv = bake_decals.add_temp_uv(obj.data)
        if len(obj.material_slots) == 0:  # the emission copies need a slot: one, taken away again after
            obj.data.materials.append(None)
            self._added_slot = True
            self._saved["slots"] = bake_material.slot_state(obj)
        self._bake_image = bpy.data.images.new(
            ".SurfaceBake pass", self.resolution, self.resolution, alpha=True, float_buffer=True
        )

    def start_pass(self, i: int) -> None:
        """Show pass ``i``'s emission copies (one per distinct source) in the slots."""
        bake_material.set_slot_state(self.obj, self._saved["slots"])  # the last pass's copies unused
        self._drop_temp_materials()
        look, j = self.passes[i]
        if j is not None:  # mesh decal j's colour, or its alpha (OPACITY)
            self._temp_materials.append(
                bake_decals.show_decal_pass(
                    self.obj, self.temp_uv, self._decal_uv[j], self.mesh_decals[j][1], self._bake_image, look
                )
            )
            return
        copies = {}
        for slot, src in zip(self.obj.material_slots, self._slot_sources(), strict=False):
            key = src.name if isinstance(src, bpy.types.Material) else f"attr:{src}"
            if key not in copies:
                copies[key] = bake_material.emission_copy(
                    src if isinstance(src, bpy.types.Material) else None,
                    self._bake_image,
                    look,
                    attribute="" if isinstance(src, bpy.types.Material) or src is None else src,
                )
                self._temp_materials.append(copies[key])
            slot.link = "OBJECT"
            slot.material = copies[key]

    def _slot_sources(self):
        n = len(self.obj.material_slots)
        if len(self.sources) <= 1 and n != 1:  # none: an object without materials (Blender's grey)
            return (self.sources or [None]) * n
        return self.sources or [None]

    def bake_args(self) -> dict:
        """The keyword arguments of ``bpy.ops.object.bake`` for a pass."""
        return dict(
            type="EMIT",
            margin=self.margin,
            margin_type="EXTEND",
            use_clear=True,
            target="IMAGE_TEXTURES",
            use_selected_to_active=False,
            uv_layer=self.uv_name,
        )

    def end_pass(self, i: int) -> None:
        px = np.empty(self.resolution * self.resolution * 4, np.float32)
        self._bake_image.pixels.foreach_get(px)
        self.pixels.append(px.reshape(-1, 4))

    def restore(self) -> None:
        """Give back everything :meth:`begin` changed (idempotent)."""
        saved, self._saved = self._saved, None
        if saved is None:
            return
        obj, scene = self.obj, self.context.scene
        bake_material.set_slot_state(obj, saved["slots"])
        self._drop_temp_materials()
        bake_decals.remove_temp_uv(obj.data, self.temp_uv)
        self.temp_uv = ""
        if self._added_slot:
            with bpy.context.temp_override(object=obj, active_object=obj):
                obj.active_material_index = 0
                bpy.ops.object.material_slot_remove()
            self._added_slot = False
        img = getattr(self, "_bake_image", None)
        if img is not None:
            bpy.data.images.remove(img)
            self._bake_image = None
        scene.render.engine = saved["engine"]
        if saved["samples"] is not None:
            scene.cycles.samples = saved["samples"]
        for k, v in saved["bake"].items():
            setattr(scene.render.bake, k, v)
        vl = self.context.view_layer
        for o in vl.objects:
            o.select_set(o in saved["selected"])
        vl.objects.active = saved["active"]

    def _drop_temp_materials(self):
        for m in self._temp_materials:
            if m.users == 0:
                bpy.data.materials.remove(m)
        self._temp_materials = []

    def abort(self) -> None:
        """Give everything back and remove what this bake made (its UV map): nothing written."""
        self.restore()
        me = self.obj.data
        if self.made_uv and ownership.remove_ours(me, self.made_uv):
            self.made_uv = ""

    # ---- the result ----

    def composed(self) -> np.ndarray:
        """(texels, 4) float: the output image's stored values (sRGB-encoded colour, straight alpha):
        the materials' passes, each mesh decal's colour laid over them with its alpha, in order."""
        n = len(self.looks)
        decals = [
            (self.pixels[n + 2 * j][:, :3], self.pixels[n + 2 * j + 1][:, 0])
            for j in range(len(self.mesh_decals))
        ]
        return compose(self.pixels[:n], decals, self.transparent)

    def finish(self):
        """Write the bake into the output image (new, or ours from the last bake), save or pack it, give
        everything back. Returns the image."""
        px = self.composed()
        self.restore()
        img = output_image(self.obj, self.suffix, self.resolution)
        img.pixels.foreach_set(px.ravel())
        img.update()
        save_or_pack(img)
        return img


def compose(looks: list, decals: list, transparent: bool) -> np.ndarray:
    """(texels, 4) float, the output image's stored values (sRGB-encoded colour, straight alpha), from
    the passes of the object's materials ``looks`` (each (texels, 4) float: [LOOK], or [PREMULT, ALPHA]
    when ``transparent``) and each mesh decal's (colour (texels, 3), alpha (texels,)) laid over them in
    order, in scene-linear values."""
    if transparent:
        premult, cover = looks[0][:, :3], np.clip(looks[1][:, 0], 0.0, 1.0)
        for color, alpha in decals:  # premultiplied colour and coverage, each laid "over"
            premult = bake_decals.over(premult, color, alpha)
            cover = bake_decals.over(cover[:, None], np.ones((len(cover), 1)), alpha)[:, 0]
        straight = np.where(cover[:, None] > 1e-4, premult / np.maximum(cover[:, None], 1e-4), 0.0)
        return np.column_stack([srgb_encode(straight), cover]).astype(np.float32)
    rgb = looks[0][:, :3]
    for color, alpha in decals:
        rgb = bake_decals.over(rgb, color, alpha)
    rgb = srgb_encode(rgb)
    return np.column_stack([rgb, np.ones(len(rgb))]).astype(np.float32)


def output_image(obj, suffix: str, resolution: int):
    """The image "<object><suffix>" a bake of ``obj`` writes: ours from its last bake (resized to
    ``resolution``), or a new one (a user's image of that name is never taken)."""
    name = obj.name + suffix
    img = bpy.data.images.get(name)
    if img is not None and ownership.created_by_us(img) and img.get(IMAGE_OBJECT_PROP) == obj.name:
        if tuple(img.size) != (resolution, resolution):
            img.scale(resolution, resolution)
        return img
    img = bpy.data.images.new(name, resolution, resolution, alpha=True)
    img.colorspace_settings.name = "sRGB"
    ownership.tag_created(img)
    img[IMAGE_OBJECT_PROP] = obj.name
    img.use_fake_user = True  # the bake is a result: kept in the file when no material shows it
    return img


def save_or_pack(img) -> str:
    """Save ``img`` as PNG next to the .blend (a free file name, or the one we saved it under before)
    when the file has been saved, else pack it. Returns where it went ('' when packed)."""
    if not bpy.data.is_saved:
        img.pack()
        return ""
    path = img.filepath_raw if img.get("surface_coords_bake_file") == img.filepath_raw else ""
    if not path:
        stem, k = bpy.path.clean_name(img.name), 0
        path = f"//{stem}.png"
        while os.path.exists(bpy.path.abspath(path)):
            k += 1
            path = f"//{stem}.{k:03d}.png"
    if img.packed_file is not None:
        img.unpack(method="REMOVE")
    img.filepath_raw = path
    img.file_format = "PNG"
    img.save()
    img["surface_coords_bake_file"] = path
    return path
