"""More operator-fuzz calls for sc_fuzz.py (``make fuzz``'s operator sweep): Bake Decals and Bake
Colors, the image drop (``mesh.surface_coords_drop_image`` with a file path and a location) and the
click mode's placement from a script (``mesh.surface_coords_place_decal_click``), with valid, unusual
and bad values. The calls are plain dicts (sc_fuzz makes them its ``Call``); this module also makes
their scenes and checks their results against what the call's own arguments imply: a bake's image
has the asked resolution and leaves no temporary UV map behind, a dropped or clicked decal lies where
it was asked with the size asked."""

from __future__ import annotations

import os
import tempfile

import bpy
import numpy as np

NAN = float("nan")
FAR = (0.0, 0.0, 29.0)  # far above the fuzzed meshes: no surface point within any automatic limit
BAKE_OPS = ("object.surface_coords_bake_decals", "object.surface_coords_bake_colors")


def image_paths() -> tuple:
    """(a readable PNG, a text file named .png, a missing file): the drop's files."""
    tmp = tempfile.gettempdir()
    return tuple(os.path.join(tmp, f"sc_fuzz_{n}") for n in ("drop.png", "not_an_image.png", "missing.png"))


def _bake_call(rng):
    op = BAKE_OPS[int(rng.integers(2))]
    kw = {"resolution": 32, "samples": 1, "margin": 1}
    refuse = False
    if op.endswith("decals"):
        setup = str(rng.choice(["mesh decal", "material decal", "mesh decal", ""]))
        kw["background"] = str(rng.choice(["LOOK", "TRANSPARENT"]))
        refuse = setup == ""
    else:
        setup = str(rng.choice(["colors", "colors", ""]))
        kw["attribute"] = str(rng.choice(["", "", "Nope"]))
        refuse = setup == "" or kw["attribute"] == "Nope"
        if rng.random() < 0.2:
            kw["source"], refuse = "HEAT_MAP", True  # no heat map shown
    kw["replace_material"] = bool(rng.random() < 0.4)
    if rng.random() < 0.5:
        key, val = [
            ("resolution", 0),
            ("resolution", -3),
            ("resolution", 100000),
            ("margin", -1),
            ("samples", 0),
            ("uv_map", "Nope"),
            ("uv_map", "SurfaceDecal"),
            ("resolution", 16),
            ("uv_map", "UVMap"),
        ][int(rng.integers(9))]
        kw[key] = val
        refuse = refuse or (key, val) not in (("resolution", 16), ("uv_map", "UVMap"))
    return dict(
        cls="bake", mesh="sphere", op=op, kwargs=kw, expect="refuse" if refuse else "any", setup=setup
    )


def _drop_call(rng, point):
    png, text, missing = image_paths()
    kw = {"filepath": png, "location": point, "size": float(rng.choice([0.0, 0.3, 0.5]))}
    refuse = False
    r = rng.random()
    if r < 0.15:
        kw["filepath"], refuse = str(rng.choice(["", text, missing, tempfile.gettempdir()])), True
    elif r < 0.3:
        kw["location"], refuse = FAR if rng.random() < 0.5 else (NAN, 0.0, 0.0), True
    elif r < 0.4:
        kw["size"], refuse = NAN, True
    elif r < 0.45:
        del kw["location"]  # a drop without the point under the mouse
        refuse = True
    return dict(cls="drop image", mesh="grid", op="mesh.surface_coords_drop_image", kwargs=kw,
                expect="refuse" if refuse else "any", setup="image file")  # fmt: skip


def _click_call(rng, point):
    kw = {"location": point, "width": 0.3, "height": 0.25}
    refuse = False
    r = rng.random()
    if r < 0.5:
        key, val = [
            ("location", FAR),
            ("location", (NAN, 0.0, 0.0)),
            ("width", -1.0),
            ("width", NAN),
            ("height", 0.0),
            ("image_name", "Nope"),
        ][int(rng.integers(6))]
        kw[key], refuse = val, True
    elif r < 0.7:
        kw["output"] = "MATERIAL"
    return dict(cls="click mode (script)", mesh="grid", op="mesh.surface_coords_place_decal_click",
                kwargs=kw, expect="refuse" if refuse else "any")  # fmt: skip


def calls(rng, k: int, surface_point) -> list:
    """``4 k`` calls (two bakes, a drop and a click per ``k``) as dicts of sc_fuzz's ``Call`` fields;
    ``surface_point(mesh, rng)`` gives a point on a fuzzed mesh."""
    out = []
    for _ in range(k):
        out += [_bake_call(rng), _bake_call(rng)]
        out.append(_drop_call(rng, surface_point("grid", rng)))
        out.append(_click_call(rng, surface_point("grid", rng)))
    return out


def _write_files():
    png, text, _ = image_paths()
    if not os.path.exists(png):
        img = bpy.data.images.new("sc_fuzz_drop", 16, 16, alpha=True)
        img.pixels.foreach_set(np.tile([0.9, 0.2, 0.1, 1.0], 256).astype(np.float32))
        img.filepath_raw, img.file_format = png, "PNG"
        img.save()
        bpy.data.images.remove(img)
    with open(text, "w") as fh:
        fh.write("not a picture\n")


def prepare(setup: str, ob) -> bool:
    """Make the scene of ``setup`` on ``ob``; False when the setup is not one of these."""
    if setup in ("mesh decal", "material decal"):
        out = "MESH" if setup == "mesh decal" else "MATERIAL"
        bpy.ops.mesh.surface_coords_place_decal(use_cursor=False, location=(0, 0, 1.2), width=0.6, height=0.5,
                                                output=out)  # fmt: skip
    elif setup == "colors":
        bpy.ops.mesh.surface_coords_set_polygon(
            corner_vertices=[{"name": "", "index": i} for i in (100, 104, 152, 148)]
        )
        bpy.ops.mesh.surface_coords_colors()
    elif setup == "image file":
        _write_files()
    else:
        return False
    return True


def _check_bake(ob, call):
    imgs = [i for i in bpy.data.images if i.name.startswith(ob.name) and "SurfaceBake" in i.name]
    res = int(call.kwargs.get("resolution", 2048))
    if not imgs or any(tuple(i.size) != (res, res) for i in imgs):
        return f"baked images {[(i.name, tuple(i.size)) for i in imgs]} for resolution={res}"
    left = [u.name for u in ob.data.uv_layers if u.name.startswith("SurfaceBake Decals")]
    if left:
        return f"the bake's temporary UV map {left} left behind"
    baked = [s.material.name for s in ob.material_slots if s.material is not None]
    if call.kwargs.get("replace_material") != (bool(baked) and all(n.endswith("(Baked)") for n in baked)):
        return f"slots show {baked} with replace_material={call.kwargs.get('replace_material')}"
    return None


def _check_placed(ob, call):
    obj = bpy.context.active_object
    rec = obj.data.get("surface_coords_placement")
    if rec is None:
        return "no decal placed"
    rec = rec.to_dict()
    if np.linalg.norm(np.asarray(rec["location"]) - np.asarray(call.kwargs["location"])) > 1e-5:
        return f"decal placed at {rec['location']}, asked at {call.kwargs['location']}"
    want = call.kwargs.get("width") or call.kwargs.get("size") or 0.2
    if abs(rec["width"] - want) > 1e-6 * max(1.0, want):
        return f"decal width {rec['width']} for {want}"
    return None


CHECKS = {op: _check_bake for op in BAKE_OPS} | {
    "mesh.surface_coords_drop_image": _check_placed,
    "mesh.surface_coords_place_decal_click": _check_placed,
}
