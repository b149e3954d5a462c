#!/usr/bin/env python3
"""Benchmark rows: a decal handle moved live on a 1M-vertex mesh, its preview and its exact update.

A wavy 999 x 999 grid (1,000,000 vertices, a regular mesh: MMP's worst case); decals of about 3K
and 20K vertices placed with a handle, every decal taken as large (the preview path), for both
outputs: a mesh decal (the default: its own child object) and a material layer (a UV map on the
1M-vertex mesh). Per case, on the UI thread:

* preview, first move: the move of the handle right after an exact update (the preview reads the
  exact decal's UVs once), the depsgraph update that runs the handler plus the one its write
  triggers;
* preview, next moves: the same for the moves after it (what a drag repeats);
* exact, start: the timer's call that reads the geometry and starts the background job;
* exact, write: the timer's call that writes the finished job's decal;

and off it the exact job's time. Median of ``STEPS`` rest-and-move rounds each (the machine is
shared). Target: every UI-thread part under 0.1 s (no depsgraph update may block the UI longer).
Run alone (``python bench/bench_live_handle.py`` in .venv); ``--outputs mesh`` / ``--sizes large`` /
``--steps 1`` run fewer cases while iterating.
"""

import argparse
import statistics
import time

UI_TARGET_S = 0.1
SUBDIVISIONS = 999  # faces a side: (999 + 1)^2 = 1M vertices
SIZES = ((0.14, 0.10), (0.35, 0.26))  # 3K and 20K decal vertices on this sheet: the live target's sizes
OUTPUTS = ("MESH", "MATERIAL")
STEPS = 3
MOVES = 3  # moves per round: the first after the exact update, then the next ones


def _update(bpy):
    """(seconds) a depsgraph update and the one its handler's write triggers, as the UI runs them."""
    t = time.perf_counter()
    bpy.context.view_layer.update()
    bpy.context.view_layer.update()
    return time.perf_counter() - t


def _round(bpy, mathutils, np, U, e):
    """One round: MOVES moves of the handle, then its rest: (first move, [next moves], start, job,
    write) seconds."""
    moves = []
    for _ in range(MOVES):
        m = np.array(e.matrix_world)
        m[:3, 3] += (0.004, 0.002, 0.0)
        t = time.perf_counter()
        e.matrix_world = mathutils.Matrix(m.tolist())
        moves.append(time.perf_counter() - t + _update(bpy))
    assert e.get("surface_coords_preview"), "the move did not show a preview"
    U.RESTING_S = 0.0
    t = time.perf_counter()
    U.settle()  # rests: reads the geometry and starts the job
    start = time.perf_counter() - t
    job = U.exact_job()
    t = time.perf_counter()
    job.wait(3600.0)
    busy = time.perf_counter() - t
    t = time.perf_counter()
    U.settle()  # writes the job's decal
    write = time.perf_counter() - t + _update(bpy)
    ticks = [write]  # any later tick of the timer is UI-thread time too
    while True:
        t = time.perf_counter()
        nxt = U.settle()
        ticks.append(time.perf_counter() - t + _update(bpy))
        if nxt is None:
            break
        time.sleep(0.01)
    assert not e.get("surface_coords_preview"), "the round did not end exact"
    return moves[0], moves[1:], start, busy, write, max(ticks)


def _arguments(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--outputs", nargs="+", choices=("mesh", "material"), default=["mesh", "material"])
    ap.add_argument("--sizes", nargs="+", choices=("small", "large"), default=["small", "large"])
    ap.add_argument("--steps", type=int, default=STEPS, help="rest-and-move rounds per case")
    return ap.parse_args(argv)


def main(argv=None):
    args = _arguments(argv)
    from blender_sheet import register_extension, wavy_sheet

    surface_coords = register_extension()  # sets Blender's user folder first: before bpy
    from importlib import import_module

    import bpy
    import mathutils
    import numpy as np

    U = import_module(surface_coords.__name__ + ".addon.ops.update_decals")
    H = import_module(surface_coords.__name__ + ".addon.outputs.decal_handle")
    placing = import_module(surface_coords.__name__ + ".addon.ops.placing")
    ob, me, _co = wavy_sheet(SUBDIVISIONS)
    U.LIVE_LIMIT = 0  # every decal previews while its handle moves
    print(f"### Live decal handle on a 1M-vertex mesh — headless bpy {bpy.app.version_string}\n")
    print(
        f"Wavy grid {SUBDIVISIONS}x{SUBDIVISIONS} ({len(me.vertices):,} vertices); the handle moved "
        f"0.0045 along the surface, {MOVES} moves then a rest per round, median of {args.steps} rounds. UI "
        "thread: the preview's depsgraph updates (the first move after an exact update, and the next "
        "ones), the timer's start of the exact job and its write (every later tick of the timer counts "
        "in the worst); off it: the exact job.\n"
    )
    print(
        "| output | decal vertices | place (s) | preview, first move (s) | preview, next moves (s) "
        "| exact, start (s) | exact job, background (s) | exact, write (s) | UI thread < 0.1 s |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---|", flush=True)
    k = 0
    sizes = [s for name, s in zip(("small", "large"), SIZES) if name in args.sizes]
    for output in [o for o in OUTPUTS if o.lower() in args.outputs]:
        for w, h in sizes:
            placing.clear_cache()  # the other output placed the same decals: compute them again
            t = time.perf_counter()
            assert bpy.ops.mesh.surface_coords_place_decal(
                use_cursor=False, location=(0.0, 0.0, 0.02), width=w, height=h, handle=True, output=output
            ) == {"FINISHED"}
            place = time.perf_counter() - t
            inside = int(me["surface_coords_placement"]["inside"])
            (e,) = [x for x in H.handles(ob) if int(x.get("surface_coords_decal_id", 0)) == k]
            rounds = [_round(bpy, mathutils, np, U, e) for _ in range(args.steps)]
            first, nxt, start, busy, write = (
                statistics.median(r[0] for r in rounds),
                statistics.median(x for r in rounds for x in r[1]),
                statistics.median(r[2] for r in rounds),
                statistics.median(r[3] for r in rounds),
                statistics.median(r[4] for r in rounds),
            )
            worst = max(max(r[0], *r[1], r[2], r[4], r[5]) for r in rounds)
            met = "met" if worst < UI_TARGET_S else f"MISSED (worst {worst:.3f} s)"
            print(
                f"| {output.lower()} | {inside:,} | {place:.1f} | {first:.3f} | {nxt:.3f} | {start:.3f} "
                f"| {busy:.2f} | {write:.3f} | {met} |",
                flush=True,
            )
            # the next decal starts clean: this one's handle and layers stay, its moves are done
            k += 1
    print(
        f"\nExact jobs run: {U.stats['exact_jobs']}; written from the job's arrays: "
        f"{U.stats['exact_writes']} "
        "(a job whose mesh changed meanwhile is run again; the rest are Place Decal's own write)."
    )
    print()


if __name__ == "__main__":
    main()
