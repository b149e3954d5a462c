#!/usr/bin/env python3
"""How a polygon's certified regions start, on random small polygons: faces propagated, retries, CPU.

35 random geodesic n-gons (n in 4, 5, 8; radius 2-10 median edges) on five shared meshes, each
computed with one and with two outer rings of coordinates, under two start policies of
``core/region/local.py`` (both with the same rim certificate):

* "large start": every polygon starts from MIN_RINGS rings and ESTIMATE_SLACK edges of slack (the
  start before small polygons had their own);
* "small start": polygons under SMALL_EDGES edges across start from SMALL_RINGS rings (or the rings
  read) and a slack of (D / SMALL_EDGES)^SLACK_POWER (the default).

Prints one table; CPU is process time, best of ``--repeat`` passes, alternating the policies.
Measured once for the README and the constants' comment, not a test.

Usage: python scripts/region_start_sweep.py [--repeat N]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "bench")]

from polygons import load  # noqa: E402

import core  # noqa: E402
import core.region.growth as region  # noqa: E402

MESHES = ["spot.obj", "cheburashka.obj", "stanford-bunny.obj", "cat-00.off", "ogre.obj"]
POLICIES = {
    "large start": dict(SMALL_EDGES=1e-9),
    "small start (default)": dict(SMALL_EDGES=region.SMALL_EDGES),
}


def polygons(seed: int = 3, per_mesh: int = 10):
    """[(V, F, corners)]: the random polygons that are valid (refused ones are skipped)."""
    rng = np.random.default_rng(seed)
    out = []
    for mesh in MESHES:
        V, F = load(mesh)
        h = float(np.median(np.linalg.norm(V[F[:, 1]] - V[F[:, 0]], axis=1)))
        used = np.unique(F)
        for _ in range(per_mesh):
            c, edges, n = int(rng.choice(used)), rng.uniform(2, 10), int(rng.choice([4, 5, 8]))
            try:
                corners = core.geodesic_polygon(V, F, c, edges * h, n, snap=True)
                core.SurfacePolygon(V, F, corners, workers=1)
            except core.SurfaceCoordsError:
                continue
            out.append((V, F, corners))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    growths = []
    real_init = region.RegionGrowth.__init__

    def record(self, *a, **kw):  # keep each growth to read what it propagated
        real_init(self, *a, **kw)
        growths.append(self)

    region.RegionGrowth.__init__ = record
    cases = polygons()
    default = region.SMALL_EDGES
    rows = {}
    for _ in range(args.repeat):
        for name, cfg in POLICIES.items():
            for k, v in cfg.items():
                setattr(region, k, v)
            for depth in (1, 2):
                growths.clear()
                work = faces = retries = 0
                cpu = 0.0
                for V, F, corners in cases:
                    t = time.process_time()
                    pol = core.SurfacePolygon(V, F, corners, workers=1, ring_depth=depth)
                    pol.coordinates(outer_ring=depth)
                    cpu += time.process_time() - t
                    cert = growths[-1]._cert
                    inside = np.zeros(len(V), dtype=bool)
                    inside[pol.inside] = True
                    work += sum(cert.propagated)
                    faces += int(inside[F].any(1).sum())
                    retries += cert.rounds - 1
                best = rows.get((name, depth), (0, 0, 0, np.inf))[3]
                rows[(name, depth)] = (work, faces, retries, min(best, cpu))
    region.SMALL_EDGES = default
    region.RegionGrowth.__init__ = real_init
    print(f"{len(cases)} random polygons on {', '.join(MESHES)}\n")
    print(
        "| start | outer rings | faces propagated / polygon faces (retries included) | retry rounds | CPU "
        "(s, best of "
        f"{args.repeat}) |"
    )
    print("|---|---|---|---|---|")
    for (name, depth), (work, faces, retries, cpu) in rows.items():
        print(f"| {name} | {depth} | {work / faces:.1f} | {retries} | {cpu:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
