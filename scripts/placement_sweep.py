#!/usr/bin/env python3
"""Place a 3% x 2% rectangle (of the bounding-box diagonal) at random surface points of the shared
meshes and print what happened at each (placed, or the refusal's own words), then a table.

    .venv/bin/python scripts/placement_sweep.py [points per mesh (6)] [mesh,mesh,...]

Points are drawn with seed 0 (triangle by area, uniform barycentrics, rotation in [0, pi)), so a
run is reproducible; corners and coordinates as ``mesh.surface_coords_place_decal`` computes them.
"""

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import core  # noqa: E402
from core.mesh.io import load_mesh  # noqa: E402
from core.mesh.triangulation import triangulate  # noqa: E402

MESHES = [
    "spot.obj",
    "stanford-bunny.obj",
    "cheburashka.obj",
    "beast.obj",
    "camel-gallop-01.off",
    "cat-00.off",
    "lion-00.off",
    "ogre.obj",
]


def meshes_dir() -> Path:
    for cand in (ROOT.parent / "shared" / "meshes", Path("/work/shared/meshes")):
        if cand.is_dir():
            return cand
    sys.exit("shared meshes not found (../shared/meshes beside the checkout)")


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 6
    names = sys.argv[2].split(",") if len(sys.argv) > 2 else MESHES
    rows = []
    for name in names:
        V, faces = load_mesh(meshes_dir() / name)
        F, _ = triangulate(faces, V)
        diag = float(np.linalg.norm(np.nanmax(V, 0) - np.nanmin(V, 0)))
        rng = np.random.default_rng(0)
        A = np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
        A = np.where(np.isfinite(A), A, 0.0)
        placed = 0
        for k in range(n):
            f = int(rng.choice(len(F), p=A / A.sum()))
            b = rng.dirichlet([1, 1, 1])
            rot = float(rng.uniform(0, np.pi))
            t = time.perf_counter()
            try:
                pts = core.geodesic_polygon(
                    V, F, core.SurfacePoint(f, b), width=0.03 * diag, height=0.02 * diag, rotation=rot
                )
                res = core.surface_coordinates(V, F, pts, workers=1)
                placed += 1
                print(
                    f"{name} point {k} (face {f}, rotation {rot:.2f}): placed, {len(res.vertices)} "
                    "vertices inside, "
                    f"{time.perf_counter() - t:.2f} s",
                    flush=True,
                )
            except core.SurfaceCoordsError as ex:
                print(
                    f"{name} point {k} (face {f}, rotation {rot:.2f}): REFUSED {type(ex).__name__}: {ex}",
                    flush=True,
                )
        rows.append((name, placed, n))
    print("\n| mesh | placed |\n|---|---|")
    for name, placed, m in rows:
        print(f"| {name} | {placed} of {m} |")


if __name__ == "__main__":
    main()
