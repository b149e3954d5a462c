#!/usr/bin/env python3
"""Retry rounds of the certified regions on random convex polygons more than 15 edges across.

Polygons drawn with a fixed seed on shared meshes, built two ways: regular geodesic n-gons around a
random vertex (``core.geodesic_polygon``, n in 4, 5, 6, 8), and polygons inscribed in a geodesic
circle at random sorted angles (``bench/polygons.ring_polygon_at``, 5 to 9 corners). Each polygon
is computed with the rim certificate's chord bound alone and with the section bound
(``core.region.growth.SECTIONS``), alternating which goes first; per polygon: corners propagated
again (retries), faces propagated (retries included) and wall time (one pass each). Measured for
bench/RESULTS.md, not a test.

Usage: python scripts/region_retry_sweep.py [--per-mesh N] [--seed S]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "bench")]

from polygons import load, ring_polygon_at  # noqa: E402

import core  # noqa: E402
import core.region.growth as region  # noqa: E402

MESHES = ["stanford-bunny.obj", "ogre.obj", "cheburashka.obj"]


def across(V, corners, h):
    P = V[corners]
    return float(np.sqrt(((P[:, None] - P[None]) ** 2).sum(-1)).max()) / h


def draw(V, F, rng, kind):
    """Corners of one random convex polygon 16-40 median edges across (None: refused or outside)."""
    h = float(np.median(np.linalg.norm(V[F[:, 1]] - V[F[:, 0]], axis=1)))
    c, edges = int(rng.choice(np.unique(F))), rng.uniform(16, 40)
    try:
        if kind == "n-gon":
            corners = core.geodesic_polygon(V, F, c, edges * h / 2, int(rng.choice([4, 5, 6, 8])), snap=True)
        else:
            n = int(rng.integers(5, 10))
            ang = np.sort(rng.uniform(0, 2 * np.pi, n))
            if np.diff(np.r_[ang, ang[0] + 2 * np.pi]).max() >= np.pi:
                return None  # the centre outside: not the polygon wanted
            corners = ring_polygon_at(V, F, c, edges * h / 2, ang)
            if len(np.unique(corners)) < n:
                return None
        pol = core.SurfacePolygon(V, F, corners, workers=1)
    except (core.SurfaceCoordsError, ValueError):  # refused, or no ring vertex at that radius
        return None
    if pol.region_kind != "certified" or across(V, corners, pol.h) <= 15:
        return None
    return corners


def run(V, F, corners, sections: bool):
    region.SECTIONS = sections
    t = time.perf_counter()
    pol = core.SurfacePolygon(V, F, corners, workers=1)
    pol.coordinates()
    return len(pol.propagated) - len(corners), sum(pol.propagated), time.perf_counter() - t, pol


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-mesh", type=int, default=4, help="polygons per mesh and construction")
    ap.add_argument("--seed", type=int, default=23)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    print("| mesh | built as | corners | edges across | retries: chord → sections | faces propagated | s |")
    print("|---|---|---|---|---|---|---|")
    tot = np.zeros((2, 3))
    k = 0
    for mesh in MESHES:
        V, F = load(mesh)
        for kind in ("n-gon", "inscribed"):
            got = 0
            while got < args.per_mesh:
                corners = draw(V, F, rng, kind)
                if corners is None:
                    continue
                got += 1
                order = (False, True) if k % 2 == 0 else (True, False)
                res = {s: run(V, F, corners, s) for s in order}
                k += 1
                (r0, f0, t0, pol), (r1, f1, t1, _) = res[False], res[True]
                tot += [[r0, f0, t0], [r1, f1, t1]]
                print(
                    f"| {mesh} | {kind} | {len(corners)} | {across(V, corners, pol.h):.1f} | {r0} → {r1} "
                    f"| {f0:,} → {f1:,} | {t0:.2f} → {t1:.2f} |",
                    flush=True,
                )
    region.SECTIONS = True
    print(
        f"\n{k} polygons: retries {tot[0, 0]:.0f} → {tot[1, 0]:.0f}, faces propagated "
        f"{tot[0, 1]:,.0f} → {tot[1, 1]:,.0f}, time {tot[0, 2]:.1f} → {tot[1, 2]:.1f} s"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
