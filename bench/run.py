"""`make bench`: the paper's Table 1 (octagon, meshes from 2K to 62K vertices and a 655K one),
against the paper's figures and a baseline measured in the same run, plus the scaling and memory
targets, correspondence refinement against the brute-force minimiser, and the compute operator end
to end. Prints Markdown tables.

Baseline (the paper's preprocessing): one full single-source exact propagation from each corner
over the whole connected mesh, with pygeodesic.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from polygons import SPEED_CASES, TABLE1, load, make_corners, octagon  # noqa: E402

import core  # noqa: E402
from core.distances.geodesic import GeodesicSolver  # noqa: E402
from core.mesh import shapes  # noqa: E402
from core.mesh.tables import connected_components, extract_region, face_edges, index_mask  # noqa: E402

PAPER = [
    (2e3, 0.81, 0.0018),
    (4e3, 1.25, 0.0018),
    (8e3, 5.46, 0.0019),
    (17e3, 7.12, 0.0021),
    (27e3, 12.71, 0.0024),
    (53e3, 28.04, 0.0027),
]


def baseline(V, F, corners, n_measured=None) -> float:
    """Full propagation from every corner over the corners' connected component."""
    lab = connected_components(len(V), face_edges(F))
    keep = lab[F[:, 0]] == lab[corners[0]]
    region = extract_region(V, F, index_mask(len(F), np.flatnonzero(keep)))
    loc = region.local(corners)
    t = time.perf_counter()
    solver = GeodesicSolver(region.vertices, region.faces)
    k = len(loc) if n_measured is None else n_measured
    for i in range(k):
        solver.distances(loc[i])
    return (time.perf_counter() - t) * len(loc) / k


def measure(V, F, corners):
    """Wall time of the whole computation, and the marginal cost of one point given the
    preprocessed data (first segments, gradient polygon, mean value coordinates), as the paper's
    "per point" column."""
    from core.exp_map.log_map import exp_map_inverse, first_segments

    total = np.inf
    for _ in range(2 if len(V) > 2e5 else 3):  # best of a few: the machine is shared
        t = time.perf_counter()
        pol = core.SurfacePolygon(V, F, corners, workers=1)
        res = pol.coordinates()
        total = min(total, time.perf_counter() - t)
    pts = pol.inside_local

    def timed(p):
        best = np.inf
        for _ in range(5):
            t = time.perf_counter()
            g = exp_map_inverse(pol.ct, pol.frames, pol.dist, p, first_segments(pol.ct, pol.dist, p))
            core.mean_value(g)
            best = min(best, time.perf_counter() - t)
        return best

    best = timed(pts)
    # the marginal cost: the slope between the polygon's points and twice as many (the same points
    # again), which leaves out the fixed cost of the NumPy calls (what dominates small polygons)
    many = timed(np.tile(pts, 2))
    marginal = max(many - best, 0.0) / len(pts)
    return dict(
        total=total,
        pre=total - best,
        per_point=best / len(pts),
        marginal=marginal,
        fixed=max(best - marginal * len(pts), 0.0),
        inside=len(res.vertices),
        region=len(pol.region.vertices),
    )


def paper_row(nv):
    return min(PAPER, key=lambda r: abs(np.log(r[0] / nv)))


def table1():
    names = ["spot.obj", "cheburashka.obj", "cat-00.off", "stanford-bunny.obj", "ogre.obj", "icosphere8"]
    print("### Table 1 — octagon of geodesic radius (% of the bounding-box diagonal), mean value\n")
    print(
        "| mesh | \\|V\\| | \\|F\\| | radius | inside | region | preprocess (s) | per point (µs) "
        "| per point, marginal (µs) | fixed per call (µs) | total (s) "
        "| paper preprocess (s) | paper / ours | baseline (s) | baseline / ours | exact=True total (s) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name in names:
        V, F = load(name)
        corners, rad = octagon(V, F)
        m = measure(V, F, corners)
        nv = len(np.unique(F))
        pv, pp, _ = paper_row(nv)
        if nv > 2e5:
            base, btxt = None, "not run (minutes)"
        else:
            base = baseline(V, F, corners)
            btxt = f"{base:.2f}"
        ratio = f"{base / m['total']:.0f}x" if base else "—"
        if nv > 2e5:
            etxt = "—"
        else:
            t = time.perf_counter()
            core.SurfacePolygon(V, F, corners, exact=True, workers=1).coordinates()
            etxt = f"{time.perf_counter() - t:.2f}"
        print(
            f"| {name} | {nv:,} | {len(F):,} | {rad:.0%} | {m['inside']:,} | {m['region']:,} | "
            f"{m['pre']:.3f} | "
            f"{m['per_point'] * 1e6:.1f} | {m['marginal'] * 1e6:.1f} | {m['fixed'] * 1e6:.0f} | "
            f"{m['total']:.3f} | {pp:.2f} ({pv / 1e3:.0f}K) | "
            f"{pp / m['total']:.0f}x | {btxt} | {ratio} | {etxt} |"
        )
    print()


def scaling():
    print("### Scaling — the same polygon (same inside vertex count) on a 16x larger mesh\n")
    print("| mesh | \\|V\\| | inside | total (s) | ratio to the small mesh |")
    print("|---|---|---|---|---|")
    first = None
    for sub, r in ((4, 0.2), (6, 0.05)):
        V, F = shapes.icosphere(sub)
        c = int(np.argmax(V[:, 2]))
        corners = core.geodesic_polygon(V, F, c, r, 8, snap=True)
        best = measure(V, F, corners)
        first = first or best["total"]
        print(
            f"| icosphere({sub}) | {len(V):,} | {best['inside']} | {best['total']:.4f} | "
            f"{best['total'] / first:.2f}x |"
        )
    print()


def parallel():
    """The operator's case in core alone: a 100K-vertex wavy sheet (regular meshes are MMP's worst
    case), an octagon holding ~5K vertices, the corners' propagations here and in the worker
    pool (started before the timed runs; its start-up is reported on its own)."""
    import math

    from core.distances import geodesic
    from core.distances import pool as workers

    n = 317
    V, F = shapes.grid(n, 2.0)
    V[:, 2] = 0.12 * np.sin(5 * V[:, 0]) * np.cos(4 * V[:, 1])
    pts = [(0.27 * math.cos(t), 0.27 * math.sin(t)) for t in np.arange(8) * math.pi / 4]
    corners = [int(np.argmin(np.linalg.norm(V[:, :2] - p, axis=1))) for p in pts]
    cores = workers.resolve_workers(None)
    workers.shutdown_workers()
    t = time.perf_counter()
    pool = workers.worker_pool(cores) if cores > 1 else None
    start = time.perf_counter() - t
    print("### Parallel propagations — 100K-vertex wavy sheet, octagon with ~5K inside vertices\n")
    if pool is not None:
        print(
            f"Worker pool start-up ({cores} spawned interpreters, once per session): {start:.2f} s "
            f"(workers ready after {pool.startup:.2f} s)\n"
        )
    print(
        "| workers | inside | region faces (largest corner) | rings k | geodesics (s) | total (s) | speed-up "
        "| parallel efficiency | target |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    first = None
    for w in sorted({1, cores}):
        best = None
        for _ in range(2):  # best of 2: the machine is shared
            t = time.perf_counter()
            pol = core.SurfacePolygon(V, F, corners, workers=w)
            pol.coordinates()
            total = time.perf_counter() - t
            if best is None or total < best[0]:
                best = (total, pol.timings["geodesics"], pol, dict(geodesic.LAST_RUN))
        total, geo, pol, run = best
        first = first or total
        eff = first / total / w
        ks = (
            " ".join(str(int(k)) for k in pol.local.rings) if pol.local.rings is not None else pol.region_kind
        )
        big = (
            int(pol.local.corner_faces.max()) if pol.local.corner_faces is not None else len(pol.region.faces)
        )
        goal = "—" if w == 1 else f"≥ 0.8: {'met' if eff >= 0.8 else 'MISSED'}"
        mode = f"{w} ({run['mode']})"
        print(
            f"| {mode} | {len(pol.inside):,} | {big:,} | {ks} | {geo:.2f} | {total:.2f} | "
            f"{first / total:.2f}x "
            f"| {eff:.2f} | {goal} |"
        )
    print()


#: convex polygons more than this many edges across propagate every corner once (no retry rounds)
NO_RETRY_EDGES = 15


def regions():
    """Certified tight regions against eight full propagations and against the Euclidean lens (the
    region method before; still the fallback), all in this run."""
    print("### Certified regions — speed against eight full propagations, region size against the polygon\n")
    print(
        "| polygon | edges across | inside | polygon faces | region faces (largest corner) "
        "| region / polygon | rings k per corner | retries "
        "| ours (s) | lens, before (s) | 8 full propagations (s) | full / ours | target |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    targets = {
        "bunny 0.08·√area octagon": 60,
        "bunny 0.08·√area octagon from ring vertices": 60,
        "bunny 0.10·√area octagon": 15,
        "ogre 5% octagon": 10,
    }
    # Table 1's octagons are bench polygons too (the ogre's is a row above; icosphere8: one run, and
    # no full propagations, which take minutes there)
    table1_octagons = [(f"{m} Table 1 octagon", m, ("octagon",), True) for m in TABLE1 if m != "ogre.obj"]
    for label, mesh, how, convex in SPEED_CASES + table1_octagons:
        huge = mesh == "icosphere8"
        V, F = load(mesh)
        corners = make_corners(V, F, how)
        ours = lens = np.inf
        for _ in range(1 if huge else 3):  # best of a few: the machine is shared
            t = time.perf_counter()
            pol = core.SurfacePolygon(V, F, corners, workers=1)
            pol.coordinates()
            ours = min(ours, time.perf_counter() - t)
            t = time.perf_counter()
            core.SurfacePolygon(V, F, corners, workers=1, _certified=False).coordinates()
            lens = min(lens, time.perf_counter() - t)
        full = None if huge else baseline(V, F, corners, None if label in targets else 2)
        inside = np.zeros(len(V), dtype=bool)
        inside[pol.inside] = True
        poly_faces = int(inside[F].any(1).sum())
        loc = pol.local
        big = int(loc.corner_faces.max()) if loc.corner_faces is not None else len(pol.region.faces)
        ks = " ".join(str(int(k)) for k in loc.rings) if loc.rings is not None else f"— ({pol.region_kind})"
        # corners propagated again after the first round (a region too small for its certificate)
        retries = len(pol.propagated) - len(corners)
        P = V[corners]
        across = float(np.sqrt(((P[:, None] - P[None]) ** 2).sum(-1)).max()) / pol.h  # in edges
        ratio = full / ours if full else None
        goals = []
        if label in targets:
            goals.append(f"≥ {targets[label]}x full: {'met' if ratio >= targets[label] else 'MISSED'}")
        if convex:
            goals.append(f"≤ 3x faces: {'met' if big <= 3 * poly_faces else 'MISSED'}")
        if convex and across > NO_RETRY_EDGES:
            goals.append(f"no retries: {'met' if retries == 0 else 'MISSED'}")
        goals.append(f"≤ lens: {'met' if ours <= lens else 'MISSED'}")
        print(
            f"| {label} | {across:.1f} | {len(pol.inside):,} | {poly_faces:,} | {big:,} "
            f"| {big / poly_faces:.1f}x | {ks} "
            f"| {retries} | {ours:.3f} "
            f"| {lens:.3f} | {f'{full:.2f}' if full else 'not run (minutes)'} | "
            f"{f'{ratio:.0f}x' if ratio else '—'} "
            f"| {'; '.join(goals)} |"
        )
    print(
        "\n8 full propagations: measured for the target rows, from 2 of the 8 for the others. Edges across: "
        "the largest distance between two corners in median edges near the polygon. Retries: "
        f"corner propagations run again after the first round; none wanted on convex polygons more than "
        f"{NO_RETRY_EDGES:g} edges across.\n"
    )


def memory_child():
    V, F = shapes.icosphere(8)
    corners, _ = octagon(V, F)
    m = measure(V, F, corners)
    m["maxrss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps(m))


def memory():
    out = subprocess.run(
        [sys.executable, __file__, "--memory-child"], capture_output=True, text=True, check=True
    )
    m = json.loads(out.stdout.strip().splitlines()[-1])
    print("### Memory — peak resident memory of a process computing the octagon on icosphere(8)\n")
    print("| \\|V\\| | inside | total (s) | peak RSS (MB, whole process incl. mesh) | target |")
    print("|---|---|---|---|---|")
    print(f"| 655,362 | {m['inside']:,} | {m['total']:.2f} | {m['maxrss_mb']:.0f} | < 1024 |")
    print()


def shooter():
    """Exact placement's shots: a few rays from the centre per call, many calls per redo step. The
    100K-vertex wavy sheet, the centre's region as Place Decal cuts it for a 0.34 x 0.24 rectangle,
    rays along its diagonals (length 0.21), through :class:`core.exp_map.shooter.Shooter`'s two paths
    (forced by its ray threshold), alternated in the same run; "scalar, first shot" includes
    converting the faces it touches to Python lists (kept for the next shots)."""
    from core.corners.frame import directions
    from core.corners.placement import Placer
    from core.exp_map.shooter import Shooter

    V, F = shapes.grid(317, 2.0)
    V[:, 2] = 0.12 * np.sin(5 * V[:, 0]) * np.cos(4 * V[:, 1])
    c = int(np.argmin(np.linalg.norm(V[:, :2] - (0.05, -0.03), axis=1)))
    r = float(np.hypot(0.34, 0.24) / 2)
    fr = Placer(V, F).frame(c, 2.6 * r + 0.05)
    rng = np.random.default_rng(0)
    print("### Shooter — rays on the wavy sheet (100K vertices), vectorised vs scalar path\n")
    print(
        f"Region {len(fr.region.faces):,} faces; rays of length {r:.3f} (~{r / (2 / 316):.0f} edge lengths). "
        f"The scalar path is taken for at most {Shooter.SCALAR_RAYS} rays.\n"
    )
    print(
        "| rays | vectorised (ms per shot) | scalar (ms per shot) | scalar, first shot (ms) | vectorised / "
        "scalar |"
    )
    print("|---|---|---|---|---|")
    for k in (1, 4, 8, 64):
        al = np.arctan2(0.24, 0.34)
        ang = 0.2 + np.array([np.pi + al, -al, al, np.pi - al]) if k == 4 else rng.uniform(0, 2 * np.pi, k)
        corner, phi = directions(fr, ang)
        L = np.full(k, r)
        vec, sca = Shooter(fr.region.vertices, fr.region.faces), Shooter(fr.region.vertices, fr.region.faces)
        vec.SCALAR_RAYS, sca.SCALAR_RAYS = 0, k
        t = time.perf_counter()
        sca.shoot(corner, phi, L, fr.ct)
        cold = time.perf_counter() - t
        tv = ts = np.inf
        for _ in range(5 if k < 64 else 3):  # best of a few, alternated: the machine is shared
            t = time.perf_counter()
            vec.shoot(corner, phi, L, fr.ct)
            tv = min(tv, time.perf_counter() - t)
            t = time.perf_counter()
            sca.shoot(corner, phi, L, fr.ct)
            ts = min(ts, time.perf_counter() - t)
        print(f"| {k} | {tv * 1e3:.1f} | {ts * 1e3:.2f} | {cold * 1e3:.2f} | {tv / ts:.1f}x |")
    print()


def correspondence():
    """Correspondence refinement between camel gallop poses (remeshed, near-isometric): polygons
    around random vertices of pose 07 (the corners of the other pose by position). Against U
    from whole-mesh exact distances: whether each point mapped inside is a local minimum of U
    (U at the point from its triangle, no vertex of its one-ring lower by more than MINIMUM_TOL
    edges squared), and its geodesic distance to the brute-force minimiser (the inside vertex of
    least U)."""
    print("### Correspondence — camel poses, against the brute-force minimiser of U\n")
    print(
        "| pair | polygons | points mapped inside | local minima of U | worst distance to the minimiser "
        "(edges) "
        "| median (edges) | correspond (s) |"
    )
    print("|---|---|---|---|---|---|---|")
    Vt, Ft = load("camel-gallop-07.off")  # no defects: whole-mesh propagations are safe
    solver = GeodesicSolver(Vt, Ft)
    h = float(np.median(np.linalg.norm(Vt[Ft[:, 1]] - Vt[Ft[:, 0]], axis=1)))
    ring = [[] for _ in Vt]
    for f, t in enumerate(Ft):
        for v in t:
            ring[v].append(f)
    for pose in ("10", "04"):
        Vs, Fs = load(f"camel-gallop-{pose}.off")
        shift = Vt.mean(0) - Vs.mean(0)
        rng = np.random.default_rng(0)
        polygons, minima, far, secs = 0, [], [], 0.0
        while polygons < 8:
            c, r, k = int(rng.integers(len(Vt))), rng.uniform(0.04, 0.12), int(rng.integers(3, 7))
            try:
                ct = [int(x) for x in core.geodesic_polygon(Vt, Ft, c, r, k, snap=True)]
                cs = [int(np.argmin(((Vs + shift - Vt[q]) ** 2).sum(1))) for q in ct]
                t = time.perf_counter()
                m = core.correspond(Vs, Fs, cs, Vt, Ft, ct, workers=1)
                secs += time.perf_counter() - t
            except core.SurfaceCoordsError:
                continue  # refused (not injective, a defect): skip
            polygons += 1
            _check_correspondence(m, Vt, Ft, ct, solver, ring, h, minima, far)
        far = np.array(far)
        print(
            f"| {pose} → 07 | {polygons} | {len(minima)} | {np.mean(minima):.1%} "
            f"| {far[:, 0].max():.2f} ({far[:, 1].max():.2f}) | {np.median(far[:, 0]):.2f} | {secs:.1f} |"
        )
    print(
        f"\nEdges: the target's median edge, {h:.4f} (in brackets: the longest edge of the point's "
        "triangle). Polygons that core refuses are skipped.\n"
    )


def _check_correspondence(m, Vt, Ft, ct, solver, ring, h, minima, far) -> None:
    """Append, per point of ``m`` mapped inside, whether it is a local minimum of U (to
    ``minima``) and its geodesic distance to the inside vertex of least U (to ``far``: in median
    edges and in the longest edge of the point's triangle)."""
    from core.reconstruct.center_of_mass import MINIMUM_TOL

    U = m.weights @ (np.stack([solver.distances(q) for q in ct], 1) ** 2).T  # (r, M)
    inside = core.SurfacePolygon(Vt, Ft, ct, workers=1).inside
    best = inside[np.argmin(U[:, inside], axis=1)]
    rows = np.flatnonzero(m.target_inside)
    from_best = {int(b): solver.distances(int(b), 20 * h) for b in np.unique(best[rows])}
    for row in rows:
        tri, lam, x = Ft[m.target_faces[row]], m.target_barycentric[row], m.target_points[row]
        P = Vt[tri]
        sq = ((P - x) ** 2).sum(1)
        # a squared distance at x from its triangle's corners, exact for one unfolded source
        ux = lam @ (U[row, tri] - sq)
        one_ring = np.unique(Ft[np.concatenate([ring[v] for v in tri])])
        e2 = ((P - np.roll(P, 1, axis=0)) ** 2).sum(1).max()
        minima.append(ux <= U[row, one_ring].min() + MINIMUM_TOL * e2)
        d = np.sqrt(max(0.0, lam @ (from_best[int(best[row])][tri] ** 2 - sq)))
        far.append((d / h, d / np.sqrt(e2)))


def operator():
    path = ROOT / "bench" / "bench_operator.py"
    if not path.exists():
        return
    run_table_script(path)


def place_decal():
    path = ROOT / "bench" / "bench_place_decal.py"
    if path.exists():
        run_table_script(path)


def bake():
    path = ROOT / "bench" / "bench_bake.py"
    if path.exists():
        run_table_script(path)


def live_handle():
    path = ROOT / "bench" / "bench_live_handle.py"
    if path.exists():
        run_table_script(path)


def run_table_script(path):
    """A table made in its own process (headless bpy): its tables join this run's output."""
    r = subprocess.run([sys.executable, str(path)], check=False, capture_output=True, text=True)
    sys.stderr.write(r.stderr)
    print(r.stdout, end="")


RESULTS = ROOT / "bench" / "RESULTS.md"
# RESULTS.md keeps everything from this line on when a new run rewrites the part above it
EARLIER = "<!-- earlier runs: kept by bench/run.py below this line -->"


class Tee:
    """Print as usual and keep a copy (what RESULTS.md gets)."""

    def __init__(self, out):
        self.out, self.parts = out, []

    def write(self, s):
        self.parts.append(s)
        return self.out.write(s)

    def flush(self):
        self.out.flush()


def machine():
    """The host: CPU model, cores, OS and architecture (the figures only compare within one run)."""
    import platform

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next((ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")), cpu)
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()} {platform.machine()}"


def commit():
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=False,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"
    return head + (" with uncommitted changes" if dirty else "")


def results_header(started, load_before, load_after, seconds, chosen, versions):
    return "\n".join(
        [
            "# Benchmark results",
            "",
            "Written by `make bench` (`bench/run.py`); do not edit by hand. Every ratio compares figures "
            "measured",
            "in the same run; compare runs only on the same machine and load. What each table measures and "
            "why:",
            "the docstrings of `bench/run.py`, `bench/bench_operator.py` and `bench/bench_place_decal.py`.",
            "",
            "| | |",
            "|---|---|",
            f"| date | {started} |",
            f"| commit | {commit()} |",
            f"| machine | {machine()} |",
            (
                f"| load average (1, 5, 15 min) | {' / '.join(f'{x:.2f}' for x in load_before)} at the "
                "start, "
                f"{' / '.join(f'{x:.2f}' for x in load_after)} at the end |"
            ),
            f"| software | {versions} |",
            f"| tables | {', '.join(chosen)} ({seconds:.0f} s) |",
            "",
            "",
        ]
    )


def write_results(text, header):
    """RESULTS.md: this run on top, the earlier runs' section (if any) kept below it."""
    old = RESULTS.read_text() if RESULTS.exists() else ""
    kept = old[old.index(EARLIER) :] if EARLIER in old else EARLIER + "\n"
    RESULTS.write_text(header + text.rstrip() + "\n\n" + kept)


if __name__ == "__main__":
    if "--memory-child" in sys.argv:
        memory_child()
        sys.exit(0)
    os.environ.setdefault("PYTHONHASHSEED", "0")
    import pygeodesic.version

    tables = {
        "table1": table1,
        "regions": regions,
        "scaling": scaling,
        "memory": memory,
        "parallel": parallel,
        "shooter": shooter,
        "correspondence": correspondence,
        "operator": operator,
        "place_decal": place_decal,
        "bake": bake,
        "live_handle": live_handle,
    }
    chosen = [a for a in sys.argv[1:] if a in tables] or list(tables)
    # the whole run rewrites RESULTS.md; a few tables only print, unless --write is given
    write = "--write" in sys.argv or chosen == list(tables)
    versions = (
        f"Python {sys.version.split()[0]}, NumPy {np.__version__}, "
        f"pygeodesic {pygeodesic.version.__version__}"
    )
    started, load_before, t0 = time.strftime("%Y-%m-%d %H:%M %Z"), os.getloadavg(), time.perf_counter()
    tee = sys.stdout = Tee(sys.stdout)
    print(f"# make bench — {started}, {versions}, {os.cpu_count()} cores\n")
    for name in chosen:
        tables[name]()
    sys.stdout = tee.out
    if write:
        body = "".join(tee.parts).split("\n", 2)[2]  # the first line is in the header instead
        write_results(
            body,
            results_header(started, load_before, os.getloadavg(), time.perf_counter() - t0, chosen, versions),
        )
        print(f"wrote {RESULTS.relative_to(ROOT)}")
