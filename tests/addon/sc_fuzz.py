"""The operator sweep of ``make fuzz`` (scripts/fuzz_operators.py), run inside the Blender worker
with the installed extension: Place Decal, decal handles, Remove Decal, Unwrap Seamless Quads, Set
Polygon and Compute with corners from scripts, and the other operators' numeric properties, with
valid, unusual and bad values (the calls: sc_fuzz_calls.py).

Each call is judged:

* ``ok``      FINISHED, and what it wrote is what was asked, checked against what the call's own
              arguments imply (the record holds the size asked and the rotation modulo 2 pi, an
              offset moved the centre, a decal covers vertices with finite UVs in [0, 1], the
              stored corners are the given ones, the point was within the allowed distance);
* ``refused`` our own clear report (RuntimeError from ``bpy.ops`` carrying it), and nothing of the
              user's data (nor ours) changed (:func:`sc_userdata.user_data` before and after);
* ``DEFECT``  a silently wrong result, a bad value accepted (FINISHED where it must be refused), a
              foreign exception (anything but our report: a bug report, a TypeError from inside),
              or data changed by a refused call.
"""

from __future__ import annotations

import math
from collections import Counter

import bpy
import numpy as np
import sc_blender as B
import sc_fuzz_apps
import sc_fuzz_calls as C
import sc_userdata as U

#: words of a report that is not our own clear refusal
FOREIGN = ("please report this bug", "failed unexpectedly", "traceback", "error converting")


# --------------------------------------------------------------------------- scenes
def _mesh(name):
    if name == "grid":
        return B.grid(C.GRID_N, C.GRID_N, 2.0)
    return B.uv_sphere(24, 12)


def _prepare(call):
    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)  # new meshes are made at the cursor
    ob = _mesh(call.mesh)
    B.activate(ob)
    bpy.context.scene.cursor.location = call.cursor
    if call.setup in ("two decals", "handle"):
        bpy.ops.mesh.surface_coords_place_decal(width=0.3, height=0.2, handle=call.setup == "handle")
        if call.setup == "two decals":
            bpy.context.scene.cursor.location = (0.35 * np.sign(call.cursor[0] or 1), 0.1, call.cursor[2])
            bpy.ops.mesh.surface_coords_place_decal(width=0.2, height=0.2)
    elif call.setup == "polygon":
        n = C.GRID_N + 1
        c = [3 * n + 3, 3 * n + 8, 8 * n + 8, 8 * n + 3] if call.mesh == "grid" else [100, 104, 152, 148]
        bpy.ops.mesh.surface_coords_set_polygon(corner_vertices=[{"name": "", "index": i} for i in c])
    elif call.setup and not sc_fuzz_apps.prepare(call.setup, ob):
        raise ValueError(f"no setup {call.setup!r}")
    return ob


# --------------------------------------------------------------------------- checks of a result
def _nearest_surface_bound(ob, p):
    """(lower, upper) bounds of the distance from ``p`` to the mesh from its vertices alone: the
    nearest vertex is an upper bound; less the longest edge, a lower one."""
    co = B.positions(ob, world=True)
    d = float(np.linalg.norm(co - np.asarray(p, float), axis=1).min())
    me = ob.data
    ev = np.empty(len(me.edges) * 2, np.int32)
    me.edges.foreach_get("vertices", ev)
    ev = ev.reshape(-1, 2)
    longest = float(np.linalg.norm(co[ev[:, 0]] - co[ev[:, 1]], axis=1).max())
    return d - longest, d


def _check_decal(ob, call):
    kw = call.kwargs
    rec = ob.data["surface_coords_placement"].to_dict()
    f32 = lambda x: float(np.float32(x))  # noqa: E731 - what a float property holds
    if abs(rec["width"] - f32(kw.get("width", 0.2))) > 1e-6 * max(1.0, abs(rec["width"])):
        return f"record width {rec['width']} for width={kw.get('width', 0.2)!r}"
    if rec["shape"] == "RECTANGLE" and abs(rec["height"] - f32(kw.get("height", 0.2))) > 1e-6:
        return f"record height {rec['height']} for height={kw.get('height', 0.2)!r}"
    rot = math.remainder(f32(kw.get("rotation", 0.0)), 2 * math.pi)
    if abs(math.remainder(rec["rotation"] - rot, 2 * math.pi)) > 1e-6:
        return f"record rotation {rec['rotation']} is not rotation={kw.get('rotation')!r} modulo 2 pi"
    if rec["inside"] <= 0:
        return f"a decal on {rec['inside']} vertices reported as placed"
    off = np.asarray(kw.get("offset", (0.0, 0.0)), float)
    loc = np.asarray(rec["location"], float)
    lo, _ = _nearest_surface_bound(ob, loc)
    moved = float(np.linalg.norm(np.asarray(rec["center_xyz"]) - loc))
    if np.hypot(*off) > 0 and moved + max(lo, 0.0) < 0.5 * np.hypot(*off) - 1e-6:
        return f"the centre moved {moved:.4g} for an offset of {np.hypot(*off):.4g}"
    limit = kw.get("max_distance", 0.0) or max(2 * max(rec["width"], rec["height"]), 0.05 * 2.0)
    if lo > limit + 1e-9:
        return f"placed although the location is at least {lo:.4g} from the mesh (limit {limit:.4g})"
    if rec.get("output") == "MESH":  # the decal's own object carries its UVs and inside mask
        holder = next(
            (
                o
                for o in bpy.data.objects
                if o.get("surface_coords_helper") == "mesh_decal"
                and o.get("surface_coords_owner") == ob
                and o.get("surface_coords_decal_id") == rec["decal"]
            ),
            None,
        )
        if holder is None:
            return f"no mesh decal object for decal {rec['decal']}"
        uv, inside = B.attr(holder, "SurfaceDecal")[0], B.attr(holder, "surface_coord_decal_inside")[0]
    else:
        holder = ob
        uv, _, _ = B.attr(ob, rec["uv"])
        inside = B.attr(ob, rec["mask"])[0]
    inside = inside.ravel().astype(bool)
    lv = np.empty(len(holder.data.loops), np.int32)
    holder.data.loops.foreach_get("vertex_index", lv)
    at = uv[inside[lv]]
    if not np.isfinite(at).all() or (at < -1e-5).any() or (at > 1 + 1e-5).any():
        return f"inside UVs not finite or outside [0, 1]: range {np.nanmin(at):.4g}..{np.nanmax(at):.4g}"
    return None


def _check_corners(ob, call):
    sel = B.ext("addon.selection")
    stored = sel.stored_corners(ob.data)
    given = call.kwargs.get("corner_vertices")
    if given is not None and [int(i) for i in stored] != [d["index"] for d in given]:
        return f"stored corners {list(stored)} are not the given {[d['index'] for d in given]}"
    if call.op.endswith("compute"):
        inside = B.attr(ob, "surface_coord_inside")[0].ravel()
        if inside.sum() == 0:
            return "coordinates reported on 0 vertices"
    return None


def _check_layout(ob, call):
    uv = ob.data.uv_layers.get("SurfaceLayout")
    if uv is None:
        return "no 'SurfaceLayout' UV map after a FINISHED layout"
    buf = np.empty(len(uv.data) * 2, np.float32)
    uv.data.foreach_get("uv", buf)
    if not np.isfinite(buf).all():
        return "non-finite layout UVs"
    return None


def _check_remove(ob, call, before):
    k = call.kwargs.get("decal", -1)
    left = set(ob.data.get("surface_coords_decals", {}).keys())
    had = set(before["meshes"][ob.data.name]["props"].get("surface_coords_decals", {}).keys())
    if k >= 0 and str(k) in left:
        return f"decal {k} still recorded after Remove Decal"
    if len(had - left) != 1:
        return f"Remove Decal removed {sorted(had - left)} of {sorted(had)}"
    return None


def _check_handles(ob, call):
    for e in [o for o in bpy.data.objects if o.get("surface_coords_owner") is ob]:
        if e.get("surface_coords_error"):
            continue  # refused on the handle: said there
        rec = ob.data["surface_coords_placement"].to_dict()
        if np.linalg.norm(np.asarray(rec["location"]) - np.asarray(call.then["location"])) > 1e-4:
            return (
                f"decal at {rec['location']} although its handle is at {call.then['location']} with no error"
            )
    return None


# --------------------------------------------------------------------------- one call
def run_call(call):
    """(verdict, detail) of one call in a fresh scene."""
    B.reset_scene()
    try:
        ob = _prepare(call)
    except RuntimeError as ex:  # the setup's own placement refused here
        msg = str(ex)
        return (
            ("DEFECT", f"foreign report in the setup: {msg[:300]}")
            if any(w in msg.lower() for w in FOREIGN)
            else ("refused", f"setup: {msg}")
        )
    before = U.user_data()
    op = getattr(getattr(bpy.ops, call.op.split(".")[0]), call.op.split(".")[1])
    res, printed = U.capture_reports(lambda: op(**call.kwargs))
    if call.then is not None and not isinstance(res, Exception):
        placed = U.user_data()["meshes"]
        e = next(o for o in bpy.data.objects if o.get("surface_coords_owner") is ob)
        e.location = call.then["location"]
        e.scale = call.then["scale"]
        bpy.context.view_layer.update()
        res, printed = U.capture_reports(bpy.ops.object.surface_coords_update_decals)
        said = e.get("surface_coords_error", "")
        # refused on the handle (Update Decals tried it again and said why, or left it to the handle):
        # the decal stays as placed
        if said and (not isinstance(res, Exception) or isinstance(res, RuntimeError)):
            if any(w in said.lower() for w in FOREIGN):
                return "DEFECT", f"foreign report on the handle: {said[:300]}"
            if isinstance(res, RuntimeError) and any(w in str(res).lower() for w in FOREIGN):
                return "DEFECT", f"foreign report: {str(res)[:300]}"
            d = U.diff(placed, U.user_data()["meshes"])
            return (
                ("DEFECT", f"handle refused ({said[:120]}) but the mesh changed: {d[:3]}")
                if d
                else ("refused", said)
            )
    if isinstance(res, RuntimeError):
        msg = str(res)
        if any(w in msg.lower() for w in FOREIGN):
            return "DEFECT", f"foreign report: {msg[:300]}"
        if call.then is None:
            d = U.diff(before, U.user_data())
        else:  # the handle's own bookkeeping may change
            d = U.diff(before["meshes"], U.user_data()["meshes"])
        if d:
            return "DEFECT", f"refused ({msg[:120]}) but data changed: {d[:3]}"
        return "refused", msg
    if isinstance(res, Exception):
        return "DEFECT", f"foreign exception {type(res).__name__}: {str(res)[:300]}"
    if "FINISHED" not in res:
        d = U.diff(before, U.user_data())
        return ("DEFECT", f"{res} changed data: {d[:3]}") if d else ("refused", f"{res}: {printed[-200:]}")
    if call.expect == "refuse":
        return "DEFECT", f"accepted silently: {res}; {printed.strip()[-200:]}"
    check = {
        "mesh.surface_coords_place_decal": _check_decal,
        "mesh.surface_coords_layout": _check_layout,
        "mesh.surface_coords_set_polygon": _check_corners,
        "mesh.surface_coords_compute": _check_corners,
    } | sc_fuzz_apps.CHECKS
    if call.then is not None:
        wrong = _check_handles(ob, call)
    elif call.op == "mesh.surface_coords_remove_decal":
        wrong = _check_remove(ob, call, before)
    else:
        wrong = check.get(call.op, lambda o, c: None)(ob, call)
    return ("DEFECT", f"wrong result: {wrong}") if wrong else ("ok", None)


# --------------------------------------------------------------------------- the calls


def build_calls(n: int = 340, seed: int = 11) -> list:
    """About ``n`` calls (>= 300 by default) over every class, then the bakes, drops and clicks of
    sc_fuzz_apps (4 per ``n // 34``)."""
    rng = np.random.default_rng(seed)
    k = max(n // 34, 1)
    return (
        C.place_calls(rng, 8 * k, 8 * k)
        + C.remove_calls(rng, 3 * k)
        + C.handle_calls(rng, 3 * k)
        + C.layout_calls(rng, 4 * k)
        + C.corner_calls(rng, 5 * k)
        + C.property_calls(rng, 3 * k)
        + [C.Call(**d) for d in sc_fuzz_apps.calls(rng, k, C.surface_point)]
    )


def count_to_file(out: str, n: int = 340, seed: int = 11) -> None:
    """Write how many calls :func:`build_calls` makes into ``out`` (for the sweep's driver)."""
    with open(out, "w") as fh:
        fh.write(str(len(build_calls(n, seed))))


def sample_calls() -> list:
    """A small fixed sample of every class (the extension suite runs it); its valid placements are
    large enough to cover vertices on both meshes."""
    calls = build_calls(68, seed=5)
    by = {}
    for c in calls:
        if c.cls == "place: valid and odd" and min(c.kwargs["width"], c.kwargs["height"]) < 0.3:
            continue
        by.setdefault(c.cls, []).append(c)
    return [c for cs in by.values() for c in cs[:4]]


def run_calls(calls) -> list:
    """[(class, mesh, what, verdict, detail)] of every call (a Blender crash ends the worker: the
    caller counts the calls not answered)."""
    out = []
    for c in calls:
        verdict, detail = run_call(c)
        out.append((c.cls, c.mesh, c.what, verdict, detail))
    return out


def summary(rows) -> Counter:
    return Counter(v for *_, v, _ in rows)


def sweep_to_file(out: str, start: int, stop: int, n: int = 340, seed: int = 11) -> None:
    """Run calls[start:stop] of :func:`build_calls` and append one JSON line per call to ``out`` as
    it ends (a crash then shows which call it was: the first one missing)."""
    import json

    calls = build_calls(n, seed)[start:stop]
    for i, c in enumerate(calls):
        verdict, detail = run_call(c)
        with open(out, "a") as fh:
            fh.write(
                json.dumps(
                    {
                        "i": start + i,
                        "cls": c.cls,
                        "mesh": c.mesh,
                        "what": c.what,
                        "verdict": verdict,
                        "detail": detail,
                    }
                )
                + "\n"
            )
