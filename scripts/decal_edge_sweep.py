#!/usr/bin/env python3
"""The decal edge on the shared real meshes (README, "The decal's edge"): rectangles of 6% x 4% and
12% x 8% of the bounding-box diagonal at random points (3 each, fixed seed); for each, the UV
interpolated in the input triangles at every point where a traced geodesic side crosses a mesh edge,
its distance to the target's side (decal size 1), and how many crossings fall in a face with a vertex
without coordinates (outside the outer ring). Run: .venv/bin/python scripts/decal_edge_sweep.py
(about a minute; --rings 1 for the first outer ring only). Prints one line per decal."""

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
import core  # noqa: E402
from core.mesh.io import load_mesh  # noqa: E402
from core.mesh.triangulation import triangulate  # noqa: E402


def meshes_dir():
    for cand in (ROOT.parent / "shared" / "meshes", Path("/work/shared/meshes")):
        if cand.is_dir():
            return cand
    raise SystemExit("shared meshes not found (../shared/meshes)")


def seg_dist(P, a, b):
    d = b - a
    t = np.clip(((P - a) @ d) / (d @ d), 0, 1)
    return np.linalg.norm(P - (a + t[:, None] * d), axis=1)


#: outer rings of coordinates (the add-on's Decal and Place Decal use 2); ``--rings 1`` for the first only
DEPTH = int(sys.argv[sys.argv.index("--rings") + 1]) if "--rings" in sys.argv else 2


def main():
    rng = np.random.default_rng(1)
    target = core.regular_polygon(4)
    for name in ["spot.obj", "cheburashka.obj", "stanford-bunny.obj"]:
        V, f = load_mesh(meshes_dir() / name)
        F = triangulate(f)[0]
        diag = np.linalg.norm(np.ptp(V, 0))
        h = np.median(np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1))
        for frac in (0.06, 0.12):
            for _ in range(3):
                p = core.closest_points(V, F, [V[rng.integers(len(V))]]).points()[0]
                try:
                    corners = core.geodesic_polygon(
                        V, F, p, width=frac * diag, height=frac * diag * 2 / 3, rotation=0.3
                    )
                    pol = core.SurfacePolygon(V, F, corners, ring_depth=DEPTH)
                    res = pol.coordinates(outer_ring=DEPTH)
                except core.SurfaceCoordsError as e:
                    print(f"{name} {frac:.2f}: refused ({str(e)[:60]}...)")
                    continue
                v, w, _ = res.with_ring()
                uv = np.full((len(V), 2), np.nan)
                uv[v] = core.decal_uv(w)
                worst, unc, tot = 0.0, 0, 0
                for i, s in enumerate(pol.sides):
                    cp = core.closest_points(V, F, s[1:-1])
                    q = np.einsum("kj,kjd->kd", cp.barycentric, uv[F[cp.face]])
                    dd = seg_dist(q, target[i], target[(i + 1) % 4])
                    unc += int(np.isnan(dd).sum())
                    tot += len(dd)
                    if np.isfinite(dd).any():
                        worst = max(worst, float(np.nanmax(dd)))
                print(
                    f"{name} {frac:.2f}: {frac * diag * 2 / 3 / h:.0f} edges across, worst {worst:.1e} of "
                    "the decal, "
                    f"{unc}/{tot} crossings in faces without coordinates, {len(res.ring.undefined)} undefined"
                )


if __name__ == "__main__":
    main()
