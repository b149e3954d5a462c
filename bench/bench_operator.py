#!/usr/bin/env python3
"""Benchmark row: ``mesh.surface_coords_compute`` end to end through ``bpy.ops`` (headless bpy).

A ~100K-vertex wavy sheet (Blender grid displaced with bumps and saddles: a sphere-like surface
with no saddle vertices is the exact-geodesic solver's worst case, see the README), an octagon holding
~5K vertices, coordinates written as attributes.
Measured in Object Mode (stored polygon) and from an Edit-Mode selection (includes the mode switches).
Target: under 1 s. Run alone (``python bench/bench_operator.py``) or from ``bench/run.py``.
"""

import math
import os
import sys
import time

TARGET_S = 1.0


def main():
    from blender_sheet import register_extension, wavy_sheet

    surface_coords = register_extension()  # sets Blender's user folder first: before bpy
    import bmesh
    import bpy
    import numpy as np

    ob, me, co = wavy_sheet()
    r = 0.27
    pts = [(r * math.cos(t), r * math.sin(t)) for t in np.arange(8) * math.pi / 4]
    corners = [int(np.argmin(np.linalg.norm(co[:, :2] - p, axis=1))) for p in pts]

    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_mode(type="VERT")
    bpy.ops.mesh.select_all(action="DESELECT")
    bm = bmesh.from_edit_mesh(me)
    bm.verts.ensure_lookup_table()
    for i in corners:
        bm.verts[i].select = True
        bm.select_history.add(bm.verts[i])
    bmesh.update_edit_mesh(me)

    from importlib import import_module

    cache = import_module(surface_coords.__name__ + ".addon.coords")  # the redo cache: empty it so each
    # timed compute really computes; serial first (Worker Processes 1): registered here without an
    # add-on entry, the operators read the built-in defaults: set those
    prefs = import_module(surface_coords.__name__ + ".addon.preferences")
    prefs._FALLBACK["workers_automatic"] = False
    prefs._FALLBACK["workers"] = 1
    rows = []
    edit = []
    for _ in range(3):
        cache.clear_cache()
        t = time.perf_counter()
        bpy.ops.mesh.surface_coords_compute()
        edit.append(time.perf_counter() - t)
    bpy.ops.object.mode_set(mode="OBJECT")
    obj_mode = []
    for _ in range(3):
        cache.clear_cache()
        t = time.perf_counter()
        bpy.ops.mesh.surface_coords_compute()
        obj_mode.append(time.perf_counter() - t)
    inside = int(me["surface_coords"]["inside"])
    # the engine alone on the same world-space arrays, to split the time
    core = surface_coords.core
    me.calc_loop_triangles()
    tris = np.empty(len(me.loop_triangles) * 3, np.int32)
    me.loop_triangles.foreach_get("vertices", tris)
    m = np.array(ob.matrix_world)
    wv = co.astype(np.float64) @ m[:3, :3].T + m[:3, 3]
    t = time.perf_counter()
    core.surface_coordinates(wv, tris.reshape(-1, 3), corners, workers=1)
    core_t = time.perf_counter() - t
    rows.append(("Object Mode (stored polygon)", min(obj_mode)))
    rows.append(("Edit Mode (clicked corners, incl. mode switches)", min(edit)))
    # the same with the default Worker Processes preference, Automatic (every core; the first call
    # also starts the pool, the later ones reuse it)
    cores = os.cpu_count() or 1
    if cores > 1:
        prefs._FALLBACK["workers_automatic"] = True
        par = []
        for _ in range(3):
            cache.clear_cache()
            t = time.perf_counter()
            bpy.ops.mesh.surface_coords_compute()
            par.append(time.perf_counter() - t)
        rows.append((f"Object Mode, Automatic ({cores} worker processes, pool running)", min(par)))
    # a redo-panel tweak of the decal: undo (here: Clear, the mesh as before the decal) and run again
    # with another rotation; the coordinates come from the cache
    bpy.ops.mesh.surface_coords_clear()
    cache.clear_cache()
    bpy.ops.object.mode_set(mode="EDIT")  # the clicked corners are still selected
    t = time.perf_counter()
    bpy.ops.mesh.surface_coords_decal(rotation=0.0, use_material=False)
    first_decal = time.perf_counter() - t
    redo = []
    for k in range(3):
        bpy.ops.object.mode_set(mode="OBJECT")
        bpy.ops.mesh.surface_coords_clear()
        bpy.ops.object.mode_set(mode="EDIT")
        t = time.perf_counter()
        bpy.ops.mesh.surface_coords_decal(rotation=0.1 * (k + 1), use_material=False)
        redo.append(time.perf_counter() - t)
    bpy.ops.object.mode_set(mode="OBJECT")
    rows.append(("Decal, first run (computes)", first_decal))
    rows.append(("Decal, redo-panel tweak (coordinates reused)", min(redo)))

    print(
        "### Compute operator end to end — `bpy.ops.mesh.surface_coords_compute()`, headless bpy "
        f"{bpy.app.version_string} (Python {sys.version.split()[0]}, NumPy {np.__version__})\n"
    )
    print("| mesh | \\|V\\| | corners | inside | mode | time (s, best of 3) | of which core | target |")
    print("|---|---|---|---|---|---|---|---|")
    for mode, t in rows:
        ok = "ok" if t < TARGET_S else "MISSED"
        print(
            f"| wavy grid 316x316 | {len(me.vertices):,} | {len(corners)} | {inside:,} | {mode} | {t:.3f} "
            f"| {core_t:.3f} | "
            f"< {TARGET_S:.0f} s ({ok}) |"
        )
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
