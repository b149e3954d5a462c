#!/usr/bin/env python3
"""Benchmark rows: a decal handle moved live, its preview and its exact update at rest.

The ~100K-vertex wavy sheet of bench_operator.py; decals of about 3K and 20K vertices placed with a
handle, every decal taken as large (the preview path). Per size: the depsgraph handler's time for a
move of the handle (the preview: its exact UVs moved, turned and scaled; no geodesic), then the exact
update at rest (the background job's placement and the main thread's write), best of ``STEPS`` moves each.
Target for the preview: under 0.1 s (a depsgraph update must not block the UI longer). Run alone
(``python bench/bench_live_handle.py`` in .venv).
"""

import time

PREVIEW_TARGET_S = 0.1
SIZES = ((0.42, 0.3), (1.05, 0.8))  # ~3K and ~20K vertices on the wavy sheet
STEPS = 2


def main():
    from blender_sheet import register_extension, wavy_sheet

    surface_coords = register_extension()  # sets Blender's user folder first: before bpy
    from importlib import import_module

    import bpy
    import mathutils
    import numpy as np

    U = import_module(surface_coords.__name__ + ".addon.ops.update_decals")
    H = import_module(surface_coords.__name__ + ".addon.outputs.decal_handle")
    ob, me, _co = wavy_sheet()
    U.LIVE_LIMIT = 0  # every decal previews while its handle moves
    print(f"### Live decal handle — headless bpy {bpy.app.version_string}\n")
    print(
        f"Wavy grid 316x316 ({len(me.vertices):,} vertices); a handle moved 0.011 along the surface, "
        f"best of {STEPS}. Preview: the depsgraph update that draws it; exact: the update at rest "
        "(background placement and its write).\n"
    )
    print("| decal vertices | preview (s) | target | exact at rest (s) |")
    print("|---:|---:|---:|---:|", flush=True)
    for k, (w, h) in enumerate(SIZES):
        assert bpy.ops.mesh.surface_coords_place_decal(
            use_cursor=False, location=(0.0, 0.0, 0.3), width=w, height=h, handle=True
        ) == {"FINISHED"}
        inside = int(me["surface_coords_placement"]["inside"])
        (e,) = [x for x in H.handles(ob) if int(x.get("surface_coords_decal_id", 0)) == k]
        previews, exacts = [], []
        for step in range(STEPS):
            m = np.array(e.matrix_world)
            m[:3, 3] += (0.01, 0.005, 0.0)
            t = time.perf_counter()
            e.matrix_world = mathutils.Matrix(m.tolist())
            bpy.context.view_layer.update()  # the depsgraph handler draws the preview
            previews.append(time.perf_counter() - t)
            U.RESTING_S = 0.0
            t = time.perf_counter()
            while U.settle() is not None:
                time.sleep(0.01)
            exacts.append(time.perf_counter() - t)
            assert not e.get("surface_coords_preview"), f"step {step} did not end exact"
        tp, te = min(previews), min(exacts)
        print(f"| {inside:,} | {tp:.3f} | < {PREVIEW_TARGET_S} | {te:.2f} |", flush=True)

    print()


if __name__ == "__main__":
    main()
