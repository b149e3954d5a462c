#!/usr/bin/env python3
"""Benchmark rows: ``mesh.surface_coords_place_decal`` through ``bpy.ops``.

The ~100K-vertex wavy sheet of bench_operator.py, a 0.34 x 0.24 rectangle (~2K vertices inside)
at the 3D cursor. Rows: the first placement (snap + corners + coordinates + UV map + material),
then one redo step per property kind (what the redo panel runs after its undo): image-only
(flip: reuses the placement), size, rotation and offset (re-place the corners and recompute).
Targets for one redo step: under 0.2 s, and at most FLOOR_RATIO times the floor this script
measures in the same run (the certified region's four corner propagations, shared by two cores).
Run alone or from ``bench/run.py``; ``--breakdown`` also prints where each kind's fastest step spends
its time, stage by stage, in ratios of the floor (:mod:`redo_breakdown`).
"""

import argparse
import contextlib
import sys
import time

TARGET_S = 0.2
#: a size, angle or offset step: at most this many times the floor measured in the same run
FLOOR_RATIO = 1.5


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--breakdown", action="store_true", help="also time each redo step's stages")
    args = ap.parse_args(argv)
    from blender_sheet import register_extension, wavy_sheet
    from redo_breakdown import StageClock, print_breakdown

    surface_coords = register_extension()  # sets Blender's user folder first: before bpy
    from importlib import import_module

    import bpy
    import numpy as np

    P = import_module(surface_coords.__name__ + ".addon.ops.placing")
    ob, me, co = wavy_sheet()
    bpy.context.scene.cursor.location = (0.05, -0.03, 0.3)

    def op(**kw):  # the layered material, as the earlier runs measured it
        return bpy.ops.mesh.surface_coords_place_decal(output="MATERIAL", **kw)

    base = dict(width=0.34, height=0.24, rotation=0.2)

    def timed(**kw):
        t = time.perf_counter()
        assert op(**kw) == {"FINISHED"}
        return time.perf_counter() - t

    first = timed(**base)
    inside = int(me["surface_coords_placement"]["inside"])
    loc = tuple(me["surface_coords_placement"]["location"])
    fixed = dict(base, use_cursor=False, location=loc, decal=0)  # a redo re-places the same decal
    rows = [("first placement (snap, corners, coordinates, UV map, material)", first, None)]
    # each kind of tweak as a slider drag: three steps, each to a new value (a step never repeats the
    # one before, so nothing is answered from the placement cache)
    steps = [
        ("redo: flip (image only, placement reused)", [dict(flip=True)] * 3, False),
        ("redo: width 0.34 -> 0.35 -> 0.36 -> 0.37", [dict(width=w) for w in (0.35, 0.36, 0.37)], False),
        ("redo: rotation 0.2 -> 0.25 -> 0.3 -> 0.35", [dict(rotation=r) for r in (0.25, 0.3, 0.35)], False),
        (
            "redo: offset 0 -> 0.01 -> 0.02 -> 0.03",
            [dict(offset=(o, 0.0)) for o in (0.01, 0.02, 0.03)],
            False,
        ),
        (
            "redo: width, the placer's memory dropped (cold solve)",
            [dict(width=w) for w in (0.35, 0.36, 0.37)],
            True,
        ),
    ]
    stages = []  # (kind, seconds, stage seconds) of each kind's fastest step
    for label, changes, cold in steps:
        ts = []
        if not changes[0].get("flip"):
            P.PLACED.clear()
            assert op(**fixed) == {"FINISHED"}  # back to the base placement (not timed)
        for change in changes:
            if "flip" not in change:
                P.PLACED.clear()  # a genuine recompute each time (not the cached one)
            if cold and hasattr(P, "PLACERS"):
                P.PLACERS.clear()
            bpy.ops.ed.undo_push(message="bench")
            clock = StageClock(surface_coords.__name__) if args.breakdown else contextlib.nullcontext()
            with clock:
                ts.append(timed(**dict(fixed, **change)))
            if args.breakdown and "flip" not in change and ts[-1] == min(ts):
                kind = label.split(":")[1].split()[0] + (" (cold)" if cold else "")
                stages = [st for st in stages if st[0] != kind] + [(kind, ts[-1], dict(clock.seconds))]
        rows.append((label, min(ts), TARGET_S))
    # the engine alone for the size step, to split the time
    core = surface_coords.core
    geomod = import_module(surface_coords.__name__ + ".addon.meshdata")
    geom = geomod.Geometry(ob)
    c = core.closest_points(geom.vertices, geom.triangles, [loc]).points()[0]
    ref = np.array(ob.matrix_world)[:3, 0]
    t = time.perf_counter()
    corners = core.geodesic_polygon(
        geom.vertices, geom.triangles, c, width=0.35, height=0.24, rotation=0.2, reference=ref
    )
    t_corners = time.perf_counter() - t
    t = time.perf_counter()
    core.surface_coordinates(geom.vertices, geom.triangles, corners)
    t_coords = time.perf_counter() - t
    floor = propagation_floor(core, geom.vertices, geom.triangles, corners)

    print(
        "### Place Decal — `bpy.ops.mesh.surface_coords_place_decal()`, headless bpy "
        f"{bpy.app.version_string}\n"
    )
    print(
        f"Wavy grid 316x316 ({len(me.vertices):,} vertices), rectangle 0.34 x 0.24 holding {inside:,} "
        "vertices. "
        f"Core alone for the size step: corners {t_corners:.3f} s (rectangle with exact geodesic sides), "
        f"coordinates {t_coords:.3f} s.\n"
    )
    print(
        "**What one redo step cannot go below** (the coordinates need one exact propagation per corner, each "
        "reaching the far side of the decal; same sheet, serial, best of 3):\n"
    )
    print("| propagations from the 4 corners | faces | per corner (s) | 4 corners on 2 cores (s) |")
    print("|---|---|---|---|")
    for label, faces, per in floor:
        print(f"| {label} | {faces:,} | {' / '.join(f'{x:.3f}' for x in per)} | {sum(per) / 2:.3f} |")
    print()
    # the floor of a redo step: the certified region's four propagations shared by two cores
    low = sum(floor[0][2]) / 2
    print(f"| step | time (s, best of 3 steps) | target | step / floor ({low:.3f} s) | target |")
    print("|---|---|---|---|---|")
    for label, tt, target in rows:
        tgt = "—" if target is None else f"< {target:g} s ({'ok' if tt < target else 'MISSED'})"
        redo = target is not None and "flip" not in label
        ratio = f"{tt / low:.2f}" if redo else "—"
        goal = f"≤ {FLOOR_RATIO:g} ({'met' if tt <= FLOOR_RATIO * low else 'MISSED'})" if redo else "—"
        print(f"| {label} | {tt:.3f} | {tgt} | {ratio} | {goal} |")
    print()
    if stages:
        print_breakdown(stages, low)
    return 0


def propagation_floor(core, V, F, corners):
    """[(label, faces, per-corner seconds)]: one exact propagation from each corner to its farthest
    inside vertex, on the certified region the coordinates use and on nothing but the polygon's own
    faces (those with an inside vertex: any exact method must cover them); the time of the second,
    shared by two cores, is a floor for a redo step's coordinates before anything else is done."""
    from importlib import import_module

    import numpy as np

    geodesic = import_module(core.__name__ + ".distances.geodesic")
    mesh = import_module(core.__name__ + ".mesh.tables")
    pol = core.SurfacePolygon(V, F, corners, workers=1, ring_depth=2)
    R, ins = pol.region, pol.inside_local
    far = [float(pol.dist[ins, k].max()) for k in range(len(corners))]
    keep = np.zeros(len(R.vertices), dtype=bool)
    keep[ins] = True
    keep[pol.local_corners] = True
    sub = mesh.extract_region(R.vertices, R.faces, keep[R.faces].any(1))
    rows = []
    for label, VV, FF, src in (
        ("certified region (what the coordinates propagate on)", R.vertices, R.faces, pol.local_corners),
        (
            "the polygon's own faces only",
            sub.vertices,
            sub.faces,
            np.searchsorted(sub.to_global, pol.local_corners),
        ),
    ):
        solver = geodesic.GeodesicSolver(VV, FF)
        per = []
        for k, s in enumerate(src):
            best = np.inf
            for _ in range(3):
                t = time.perf_counter()
                solver.distances(int(s), far[k])
                best = min(best, time.perf_counter() - t)
            per.append(best)
        rows.append((label, len(FF), per))
    return rows


if __name__ == "__main__":
    sys.exit(main())
