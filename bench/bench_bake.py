#!/usr/bin/env python3
"""Benchmark rows: ``object.surface_coords_bake_decals`` through ``bpy.ops``, headless, Cycles on the CPU.

One UV sphere (128 x 64 segments, 8,066 vertices, its own UV map) with three decals placed at the
3D cursor (0.5 x 0.5 each, 64 x 64 images), then baked at 2048 x 2048 with the default margin (16
px): rows for the default samples (4) and for 1. Beside each bake, the three placements' time, and
texels per second (texels of the image / bake time). Target for the default bake: under 30 s. Run
alone or from ``bench/run.py`` (table ``bake``).
"""

import sys
import time

TARGET_S = 30.0
RESOLUTION = 2048


def _image(bpy, np, name, k):
    img = bpy.data.images.new(name, 64, 64, alpha=True)
    u, v = np.meshgrid(np.linspace(0, 1, 64), np.linspace(0, 1, 64))
    px = np.stack([u, v, np.full_like(u, 0.3 * k), np.ones_like(u)], -1)
    img.pixels.foreach_set(px.astype(np.float32).ravel())
    img.pack()
    return img


def main():
    from blender_sheet import register_extension

    register_extension()  # sets Blender's user folder first: before bpy
    import bpy
    import numpy as np

    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=128, ring_count=64)
    ob = bpy.context.active_object
    sc = bpy.context.scene
    sc.cycles.device = "CPU"
    places = []
    for k, loc in enumerate(((0, 0, 1.2), (1.2, 0, 0.2), (0, -1.2, -0.3))):
        img = _image(bpy, np, f"Decal{k}", k)
        t = time.perf_counter()
        got = bpy.ops.mesh.surface_coords_place_decal(
            output="MATERIAL", use_cursor=False, location=loc, width=0.5, height=0.5, image_name=img.name
        )
        places.append(time.perf_counter() - t)
        assert got == {"FINISHED"}
    rows = []
    for samples in (4, 1):
        t = time.perf_counter()
        got = bpy.ops.object.surface_coords_bake_decals(resolution=RESOLUTION, samples=samples, margin=16)
        rows.append((samples, time.perf_counter() - t))
        assert got == {"FINISHED"}
    print(
        "### Bake Decals — `bpy.ops.object.surface_coords_bake_decals()`, headless bpy "
        f"{bpy.app.version_string}, Cycles on the CPU\n"
    )
    print(
        f"UV sphere ({len(ob.data.vertices):,} vertices) with three 0.5 x 0.5 decals; placing them took "
        f"{' + '.join(f'{p:.2f}' for p in places)} = {sum(places):.2f} s. Bake into {RESOLUTION} x "
        f"{RESOLUTION}, margin 16 px (extend).\n"
    )
    print("| samples | bake (s) | texels / s | placement of the 3 decals (s) | target |")
    print("|---|---|---|---|---|")
    for samples, t in rows:
        tgt = f"< {TARGET_S:g} s ({'ok' if t < TARGET_S else 'MISSED'})" if samples == 4 else "—"
        print(f"| {samples} | {t:.2f} | {RESOLUTION**2 / t:,.0f} | {sum(places):.2f} | {tgt} |")
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
