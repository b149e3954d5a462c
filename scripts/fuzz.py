"""``make fuzz``: a sweep of bad and unusual inputs through ``core``, each case in its own process.

Every case runs in a forked child with a time limit, so a segfault (pygeodesic's way of failing)
or a hang is counted, not fatal. Outcome per case:

* ``ok``      a result that is correct as far as can be checked without a reference: every row of
              coordinates finite and summing to 1, Lagrange at the corners (their rows are the
              Kronecker delta), corners returned as asked;
* ``refused`` our own clear error (:class:`core.SurfaceCoordsError`: ``MeshError``,
              ``PolygonError``, ...);
* ``DEFECT``  anything else: another exception, a crash, a hang, a wrong or non-finite result,
              invalid input accepted silently (a case that must be refused returned a result),
              the caller's arrays changed, or output printed to stdout (pygeodesic does that
              when it is handed what it cannot take).

Input classes: random geodesic polygons from tiny to huge on every shared mesh and on procedural
surfaces (every planar kind, both tangent modes), random and self-crossing corner orders,
corruptions near and away from the polygon (NaN, Inf, far-off, collapsed and needle vertices,
duplicate, flipped and fin faces), wrong types and shapes, bad ``geodesic_polygon`` and
``coordinates_at_point`` arguments, and planar coordinates of every kind on degenerate planar
polygons. Prints a table; exits 1 on any defect.

    python scripts/fuzz.py [--cases N] [--seed S] [--jobs J] [--timeout SECONDS] [--sample]
"""

from __future__ import annotations

import argparse
import copy
import multiprocessing as mp
import os
import sys
import tempfile
import time
import traceback
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from core.mesh import shapes  # noqa: E402
from core.mesh.io import load_mesh  # noqa: E402
from core.mesh.triangulation import triangulate  # noqa: E402

SHARED = [
    "spot.obj",
    "cheburashka.obj",
    "stanford-bunny.obj",
    "ogre.obj",
    "beast.obj",
    "camel-gallop-01.off",
    "camel-gallop-04.off",
    "camel-gallop-07.off",
    "camel-gallop-10.off",
    "cat-00.off",
    "lion-00.off",
]


def meshes_dir() -> Path | None:
    """The shared meshes, found as the tests find them (``../shared/meshes`` beside the checkout)."""
    for cand in (ROOT.parent / "shared" / "meshes", Path("/work/shared/meshes")):
        if cand.is_dir():
            return cand
    return None


@dataclass
class Case:
    """One call: ``fn(*args, **kwargs)``; ``expect`` "any" (a result or our error) or "refuse"
    (must be our error); ``check`` how to check a result."""

    cls: str
    mesh: str
    what: str
    fn: object
    args: tuple = ()
    kwargs: dict = field(default_factory=dict)
    expect: str = "any"
    check: str = "coordinates"


# --------------------------------------------------------------------------- surfaces
def load_surfaces(names) -> dict:
    out = {}
    d = meshes_dir()
    if d is None:
        if os.environ.get("CI"):
            raise SystemExit("error: shared meshes (../shared/meshes beside the checkout) not found")
        print("warning: shared meshes not found; procedural surfaces only", file=sys.stderr)
    else:
        for name in names:
            V, faces = load_mesh(d / name)
            out[name] = (V, faces)
    out["sphere"] = shapes.icosphere(4)
    out["saddle"] = shapes.height_field("saddle", n=41)
    out["sheet"] = shapes.grid(31, jitter=0.3, seed=1)
    return out


class Surface:
    """A mesh with what the case builders need: triangles, used vertices, the median edge length."""

    def __init__(self, name, V, faces):
        self.name, self.V, self.faces = name, V, faces
        self.F = triangulate(faces, V)[0]
        self.used = np.unique(self.F)
        e = V[self.F[:, 1]] - V[self.F[:, 0]]
        self.h = float(np.median(np.sqrt((e**2).sum(1))))
        self.diag = float(np.linalg.norm(np.ptp(V[self.used], axis=0)))

    def polygon(self, rng, radius_edges=(3, 8), n=None):
        """A geodesic polygon that computes (tries a few centres), or None."""
        for _ in range(4):
            c = int(rng.choice(self.used))
            r = float(rng.uniform(*radius_edges)) * self.h
            k = int(n or rng.integers(3, 9))
            try:
                corners = core.geodesic_polygon(self.V, self.F, c, r, k, snap=True)
                pol = core.SurfacePolygon(self.V, self.F, corners)
            except core.SurfaceCoordsError:
                continue
            if len(pol.inside) > len(corners):
                return c, r, [int(x) for x in corners], pol
        return None


# --------------------------------------------------------------------------- case builders
KINDS = core.PLANAR_KINDS
TANGENTS = core.TANGENT_MODES


def polygon_cases(s: Surface, rng, count: int) -> list[Case]:
    """Random geodesic polygons, tiny (below the mesh resolution) to huge (most of the surface)."""
    out = []
    big = max(20.0, 0.5 * s.diag / s.h)
    for k in range(count):
        u = rng.uniform()
        lo, hi = (0.3, 3.0) if u < 0.15 else (3.0, 15.0) if u < 0.85 else (15.0, big)  # tiny, usual, huge
        scale = float(np.exp(rng.uniform(np.log(lo), np.log(hi))))
        c = int(rng.choice(s.used))
        n = int(rng.integers(3, 13))
        kind, tangent = KINDS[k % len(KINDS)], TANGENTS[(k // len(KINDS)) % 2]

        def run(V, F, c=c, r=scale * s.h, n=n, kind=kind, tangent=tangent):
            corners = core.geodesic_polygon(V, F, c, r, n, tangent=tangent, snap=True)
            return corners, core.surface_coordinates(V, F, corners, planar=kind, tangent=tangent)

        out.append(
            Case(
                "random polygon",
                s.name,
                f"centre {c}, radius {scale:.3g} edges, n={n}, {kind}/{tangent}",
                run,
                (s.V, s.faces),
                check="placed",
            )
        )
    return out


def order_cases(s: Surface, rng, count: int) -> list[Case]:
    """Random, swapped and pentagram corner orders, and random vertex sets."""
    out = []
    got = s.polygon(rng, n=5)
    for k in range(count):
        kind = KINDS[k % len(KINDS)]
        if got is not None and k % 4 != 3:
            _, _, corners, _ = got
            if k % 4 == 0:
                order, what = [corners[i] for i in (0, 2, 4, 1, 3)], "pentagram order"
            elif k % 4 == 1:
                i = int(rng.integers(5))
                order = list(corners)
                order[i], order[(i + 1) % 5] = order[(i + 1) % 5], order[i]
                what = f"corners {i}, {(i + 1) % 5} swapped"
            else:
                order, what = [int(x) for x in rng.permutation(corners)], "random order"
            # a crossing order must be refused; a random permutation may be a rotation/reversal
            expect = "refuse" if k % 4 in (0, 1) else "any"
        else:
            # random vertices around a random centre (up to 25 edges away): plausible and bounded
            c = s.V[int(rng.choice(s.used))]
            near = s.used[np.linalg.norm(s.V[s.used] - c, axis=1) < 25 * s.h]
            order = [int(x) for x in rng.choice(near, min(len(near), int(rng.integers(3, 8))), replace=False)]
            what, expect = "random vertex set", "any"
        out.append(
            Case(
                "corner order",
                s.name,
                what,
                core.surface_coordinates,
                (s.V, s.faces, order),
                dict(planar=kind),
                expect=expect,
            )
        )
    return out


CORRUPTIONS = [
    "nan",
    "inf",
    "far-off",
    "collapsed",
    "needle",
    "duplicate face",
    "flipped face",
    "fin",
    "zero-area face",
]


def corrupt(s: Surface, kind: str, v: int):
    """(V, F) with one defect at vertex v (copies; the surface's own arrays stay intact)."""
    V, F = s.V.copy(), s.F.copy()
    ring = F[(F == v).any(1)]
    t = int(np.flatnonzero((F == v).any(1))[0])
    nb = [int(x) for x in np.unique(ring) if x != v]
    if kind == "nan":
        V[v] = np.nan
    elif kind == "inf":
        V[v, 0] = np.inf
    elif kind == "far-off":
        V[v] = 1e30
    elif kind == "collapsed":
        V[v] = V[nb[0]]
    elif kind == "needle":
        a, b = F[t][F[t] != v][:2]
        V[v] = V[a] + 1e-9 * (V[b] - V[a])
    elif kind == "duplicate face":
        F = np.r_[F, F[t : t + 1]]
    elif kind == "flipped face":
        F[t] = F[t, ::-1]
    elif kind == "fin":
        V = np.r_[V, [V[v] + (V[nb[0]] - V[v]) * 0.5 + s.h * np.array([0.1, 0.2, 0.7])]]
        F = np.r_[F, [[v, nb[0], len(V) - 1]]]
    elif kind == "zero-area face":
        V = np.r_[V, [0.5 * (V[F[t, 0]] + V[F[t, 1]])]]
        F = np.r_[F, [[F[t, 0], F[t, 1], len(V) - 1]]]  # a sliver on an edge: also a fin
    return V, F


def corruption_cases(s: Surface, rng) -> list[Case]:
    """Every corruption once inside the polygon (must be refused) and once far from it (must
    compute or be refused for another reason; never crash)."""
    got = s.polygon(rng)
    if got is None:
        return []
    c, r, corners, pol = got
    inside = [int(x) for x in pol.inside if x not in corners]
    if not inside:
        return []
    near = inside[len(inside) // 2]
    d = np.linalg.norm(s.V[s.used] - s.V[c], axis=1)
    far = int(s.used[np.argmax(d)])
    out = []
    for kind in CORRUPTIONS:
        for where, v, expect in (("inside the polygon", near, "refuse"), ("far from it", far, "any")):
            V, F = corrupt(s, kind, v)
            out.append(
                Case(
                    f"corruption {where}",
                    s.name,
                    f"{kind} at vertex {v}",
                    core.surface_coordinates,
                    (V, F, corners),
                    expect=expect,
                )
            )
    return out


def wrong_type_cases(s: Surface, rng) -> list[Case]:
    got = s.polygon(rng)
    if got is None:
        return []
    _, _, corners, _ = got
    V, F = s.V, s.F
    c = np.array(corners)
    faces = [
        ("None", None),
        ("flat 1-D array", F.ravel()),
        ("fractional", F + 0.25),
        ("strings", F.astype(str)),
        ("booleans", F > 3),
        ("two columns", F[:, :2]),
        ("a string", "0 1 2"),
        ("an int", 7),
        ("2**70 index", [list(map(int, f)) for f in F[:5]] + [[0, 1, 2**70]]),
        ("index out of range", np.r_[F, [[0, 1, len(V) + 5]]]),
        ("negative index", np.r_[F, [[0, 1, -3]]]),
        ("nested", [[[0, 1, 2]]]),
    ]
    corner_bad = [
        ("None", None),
        ("2**70", [corners[0], corners[1], 2**70]),
        ("fractional", (c + 0.6).tolist()),
        ("2-D", np.stack([c, c])),
        ("strings", [str(x) for x in c]),
        ("one string", " ".join(map(str, c))),
        ("booleans", [True, False, True]),
        ("an int", int(c[0])),
        ("NaN", [float(c[0]), float(c[1]), float("nan")]),
        ("two corners", c[:2]),
        ("repeated", [c[0], c[0], c[1]]),
        ("negative", [c[0], c[1], -1]),
        ("too many", s.used[:2000] if len(s.used) > 2000 else s.used),
    ]
    vert_bad = [
        ("None", None),
        ("strings", V.astype(str)),
        ("two columns", V[:, :2]),
        ("complex", V + 0j),
        ("flat", V.ravel()),
    ]
    out = []
    for what, f in faces:
        out.append(
            Case(
                "wrong type or shape",
                s.name,
                f"faces: {what}",
                core.surface_coordinates,
                (V, f, corners),
                expect="refuse",
            )
        )
    for what, cc in corner_bad:
        out.append(
            Case(
                "wrong type or shape",
                s.name,
                f"corners: {what}",
                core.surface_coordinates,
                (V, F, cc),
                expect="refuse",
            )
        )
    for what, vv in vert_bad:
        out.append(
            Case(
                "wrong type or shape",
                s.name,
                f"vertices: {what}",
                core.surface_coordinates,
                (vv, F, corners),
                expect="refuse",
            )
        )
    for what, kw in (
        ("planar kind", dict(planar="harmonic")),
        ("tangent mode", dict(tangent="exp")),
        ("workers 0", dict(workers=0)),
        ("planar as a list", dict(planar=["mean_value"])),
    ):
        out.append(
            Case(
                "wrong type or shape",
                s.name,
                what,
                core.surface_coordinates,
                (V, F, corners),
                kw,
                expect="refuse",
            )
        )
    # integer-valued floats are accepted
    out.append(
        Case(
            "wrong type or shape",
            s.name,
            "whole-float faces and corners",
            core.surface_coordinates,
            (V, F.astype(float), c.astype(float)),
        )
    )
    return out


def geodesic_polygon_cases(s: Surface, rng) -> list[Case]:
    c = int(rng.choice(s.used))
    loose = [i for i in range(len(s.V)) if i not in set(s.used.tolist())][:1]
    bad = [
        ("negative radius", dict(radius=-s.h)),
        ("NaN radius", dict(radius=float("nan"))),
        ("infinite radius", dict(radius=float("inf"))),
        ("zero radius", dict(radius=0.0)),
        ("string radius", dict(radius="1")),
        ("centre -1", dict(center=-1)),
        ("centre out of range", dict(center=len(s.V) + 10)),
        ("fractional centre", dict(center=c + 0.5)),
        ("boolean centre", dict(center=True)),
        ("n = 2", dict(n=2)),
        ("n = 0", dict(n=0)),
        ("n = 4.5", dict(n=4.5)),
        ("NaN rotation", dict(rotation=float("nan"))),
        ("bad tangent", dict(tangent="exp")),
    ]
    if loose:
        bad.append(("loose centre", dict(center=loose[0])))
    out = []
    for what, kw in bad:
        args = dict(center=c, radius=6 * s.h, n=6, snap=True) | kw
        out.append(
            Case(
                "geodesic_polygon arguments",
                s.name,
                what,
                core.geodesic_polygon,
                (s.V, s.F),
                args,
                expect="refuse",
                check="none",
            )
        )
    extra = [("radius of one edge", dict(radius=1.0 * s.h)), ("many corners", dict(n=40))]
    if len(s.used) < 8000:  # a whole-mesh propagation: small meshes only
        extra.append(("huge radius", dict(radius=10 * s.diag)))
    for what, kw in extra:
        out.append(
            Case(
                "geodesic_polygon arguments",
                s.name,
                what,
                core.geodesic_polygon,
                (s.V, s.F),
                dict(center=c, radius=6 * s.h, n=6, snap=True) | kw,
                check="corners",
            )
        )
    return out


def point_cases(s: Surface, rng) -> list[Case]:
    got = s.polygon(rng)
    if got is None:
        return []
    c, _, corners, pol = got
    p = int(pol.inside[len(pol.inside) // 2])
    out = [
        Case(
            "coordinates_at_point",
            s.name,
            "inside point, all kinds",
            core.coordinates_at_point,
            (s.V, s.F, p, [corners]),
            dict(planar=KINDS[int(rng.integers(4))]),
            check="point",
        )
    ]
    for what, args in (
        ("point -1", (-1, [corners])),
        ("fractional point", (p + 0.5, [corners])),
        ("fractional corners", (p, [[x + 0.5 for x in corners]])),
        ("3-D polygons", (p, [[corners]])),
    ):
        out.append(
            Case(
                "coordinates_at_point",
                s.name,
                what,
                core.coordinates_at_point,
                (s.V, s.F) + args,
                expect="refuse",
                check="none",
            )
        )
    return out


def planar_cases(rng, count: int) -> list[Case]:
    """Planar coordinates of every kind on random, degenerate and huge planar polygons."""
    out = []
    for k in range(count):
        kind = KINDS[k % 4]
        n = int(rng.integers(3, 12)) if k % 7 else 300
        a = np.sort(rng.uniform(0, 2 * np.pi, n))
        P = rng.uniform(0.3, 2, n)[:, None] * np.c_[np.cos(a), np.sin(a)]
        what = f"random star {n}-gon"
        if k % 5 == 1 and n > 3:  # three consecutive on a ray from the origin
            P[1], P[2] = 1.5 * P[0], 2.5 * P[0]
            what = f"{n}-gon with a ray run"
        elif k % 5 == 2:  # origin on a vertex
            P = P - P[int(rng.integers(n))]
            what = f"{n}-gon, origin on a vertex"
        elif k % 5 == 3:  # origin on a side
            P = P - (0.3 * P[0] + 0.7 * P[1])
            what = f"{n}-gon, origin on a side"
        elif k % 5 == 4:  # near-degenerate: jitter of 1e-12
            P = P + 1e-12 * rng.normal(size=P.shape)
            what = f"{n}-gon, jittered"
        out.append(
            Case(
                "planar coordinates",
                "plane",
                f"{kind}: {what}",
                core.planar_coordinates,
                (P[None] * float(np.exp(rng.uniform(-20, 20))), kind),
                check="rows",
            )
        )
    return out


def build_cases(surfaces: dict, n_cases: int, seed: int) -> list[Case]:
    rng = np.random.default_rng(seed)
    S = [Surface(name, *vf) for name, vf in surfaces.items()]
    cases = []
    for i, s in enumerate(S):
        cases += corruption_cases(s, rng)
        cases += order_cases(s, rng, 4)
        if i % 3 == 0:
            cases += geodesic_polygon_cases(s, rng)
            cases += point_cases(s, rng)
        if i % 5 == 0:
            cases += wrong_type_cases(s, rng)
    cases += planar_cases(rng, 60)
    # random polygons fill the rest
    per = max(1, (n_cases - len(cases)) // len(S) + 1)
    for s in S:
        cases += polygon_cases(s, rng, per)
    return cases


SAMPLE_MESHES = ["spot.obj", "beast.obj", "camel-gallop-01.off"]


def sample_cases(per_class: int = 4, seed: int = 3) -> list[Case]:
    """The fixed sample that runs inside ``make test``: ``per_class`` cases of every input class,
    on spot, beast (quads), a camel pose with defects and the procedural surfaces."""
    cases = build_cases(load_surfaces(SAMPLE_MESHES), 0, seed)
    by = defaultdict(list)
    for c in cases:
        by[c.cls].append(c)
    out = []
    for cls in sorted(by):
        group = by[cls]
        step = max(1, len(group) // per_class)
        out += group[::step][:per_class]
    return out


# --------------------------------------------------------------------------- running one case
def _snapshot(x):
    if isinstance(x, np.ndarray):
        return ("array", x.copy())
    try:
        return ("copy", copy.deepcopy(x))
    except Exception:  # pragma: no cover
        return ("none", None)


def _same(a, snap) -> bool:
    kind, b = snap
    if kind == "array":
        return (
            isinstance(a, np.ndarray)
            and a.shape == b.shape
            and a.dtype == b.dtype
            and bool(np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"))
        )
    if kind == "copy":
        try:
            return bool(np.all(a == b)) if isinstance(a, np.ndarray) else repr(a) == repr(b)
        except Exception:
            return True
    return True


def _check_result(case: Case, res) -> str | None:
    """None if the result is right as far as can be checked, else what is wrong."""

    def rows(w, where=""):
        w = np.asarray(w, dtype=np.float64)
        if not np.isfinite(w).all():
            return f"non-finite coordinates{where}"
        bad = np.abs(w.sum(-1) - 1) > 1e-9 * np.maximum(1, np.abs(w).max(-1))
        if bad.any():
            return f"{int(bad.sum())} rows{where} do not sum to 1 (e.g. {w.sum(-1)[bad][0]!r})"
        return None

    def coords(sc, corners=None):
        err = rows(sc.weights)
        if err:
            return err
        corners = list(sc.corners if corners is None else corners)
        at = {int(v): k for k, v in enumerate(sc.vertices)}
        for j, c in enumerate(corners):
            if int(c) in at and not np.allclose(sc.weights[at[int(c)]], np.eye(len(corners))[j], atol=1e-12):
                return f"Lagrange fails at corner {c}"
        if len(sc.vertices) and not set(int(c) for c in corners) <= set(at):
            return "a corner is not among the inside vertices"
        return None

    if case.check == "none":
        return "returned a result"
    if case.check == "coordinates":
        return coords(res)
    if case.check == "placed":
        corners, sc = res
        return coords(sc, corners)
    if case.check == "corners":
        c = np.asarray(res)
        n = case.kwargs.get("n", 6)
        if len(c) != n or len(np.unique(c)) != n:
            return f"asked for {n} distinct corners, got {c.tolist()}"
        return None
    if case.check == "point":
        w = res.weights[res.inside]
        return rows(w, " inside") if len(w) else None
    if case.check == "rows":
        return rows(res)
    return None  # pragma: no cover


def _child(case: Case, conn, out_path: str) -> None:
    import faulthandler
    import warnings

    faulthandler.disable()  # a crash is counted by the parent, not dumped
    warnings.simplefilter("ignore", RuntimeWarning)
    fd = os.open(out_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
    os.dup2(fd, 1)  # pygeodesic prints at the C level
    snaps = [_snapshot(a) for a in case.args] + [_snapshot(v) for v in case.kwargs.values()]
    try:
        res = case.fn(*case.args, **case.kwargs)
        outcome, detail = "ok", None
    except core.SurfaceCoordsError as e:
        outcome, detail = "refused", str(e)
    except Exception as e:  # noqa: BLE001 — a defect, reported
        outcome, detail = "exception", f"{type(e).__name__}: {e}\n{traceback.format_exc(limit=4)}"
    if outcome == "ok":
        problem = _check_result(case, res)
        if problem:
            outcome, detail = ("accepted" if case.expect == "refuse" else "wrong"), problem
        elif case.expect == "refuse":
            outcome, detail = "accepted", "returned a result for input that must be refused"
    changed = [
        i
        for i, (a, s) in enumerate(zip(list(case.args) + list(case.kwargs.values()), snaps))
        if not _same(a, s)
    ]
    sys.stdout.flush()
    conn.send((outcome, detail, changed))
    conn.close()


def run_cases(cases: list[Case], jobs: int, timeout: float, progress=True) -> list[tuple]:
    """Run every case in a forked child, ``jobs`` at a time: [(case, verdict, detail, seconds)]."""
    ctx = mp.get_context("fork")
    tmp = tempfile.mkdtemp(prefix="sc-fuzz-")
    results = [None] * len(cases)
    pending = list(range(len(cases)))[::-1]
    running = {}
    done = 0
    while pending or running:
        while pending and len(running) < jobs:
            k = pending.pop()
            a, b = ctx.Pipe(duplex=False)
            out = os.path.join(tmp, f"{k}.out")
            p = ctx.Process(target=_child, args=(cases[k], b, out), daemon=True)
            p.start()
            b.close()
            running[k] = (p, a, out, time.perf_counter())
        ready = mp.connection.wait([p.sentinel for p, *_ in running.values()], timeout=0.5)
        now = time.perf_counter()
        for k, (p, a, out, t0) in list(running.items()):
            if p.sentinel not in ready and now - t0 < timeout:
                continue
            msg = None
            if p.sentinel not in ready:
                p.kill()
                p.join()
                verdict, detail = "DEFECT", f"hang: no answer within {timeout:.0f} s"
            else:
                if a.poll():
                    try:
                        msg = a.recv()
                    except EOFError:
                        msg = None
                p.join()
                if msg is None:
                    verdict, detail = "DEFECT", f"crash: exit code {p.exitcode}"
                else:
                    verdict, detail = _verdict(cases[k], *msg, out)
            a.close()
            results[k] = (cases[k], verdict, detail, now - t0)
            del running[k]
            done += 1
            if progress and done % 50 == 0:
                print(f"  {done}/{len(cases)} cases", file=sys.stderr, flush=True)
    return results


def _verdict(case, outcome, detail, changed, out_path):
    printed = Path(out_path).read_text(errors="replace").strip()
    if changed:
        return "DEFECT", f"changed the caller's argument(s) {changed}"
    if printed:
        return "DEFECT", f"printed to stdout: {printed[:200]!r}"
    if outcome == "ok":
        return "ok", None
    if outcome == "refused":
        return "refused", detail
    if outcome == "accepted":
        return "DEFECT", f"silently accepted: {detail}"
    if outcome == "wrong":
        return "DEFECT", f"wrong result: {detail}"
    return "DEFECT", detail


# --------------------------------------------------------------------------- report
def report(results) -> int:
    by = defaultdict(Counter)
    for case, verdict, _, _ in results:
        by[case.cls][verdict] += 1
    width = max(len(c) for c in by) + 2
    print(f"\n{'input class':<{width}} {'cases':>6} {'ok':>6} {'refused':>8} {'DEFECT':>7}")
    tot = Counter()
    for cls in sorted(by):
        c = by[cls]
        tot.update(c)
        print(f"{cls:<{width}} {sum(c.values()):>6} {c['ok']:>6} {c['refused']:>8} {c['DEFECT']:>7}")
    print(f"{'all':<{width}} {sum(tot.values()):>6} {tot['ok']:>6} {tot['refused']:>8} {tot['DEFECT']:>7}")
    meshes = Counter(case.mesh for case, *_ in results)
    print("\nmeshes: " + ", ".join(f"{m} {k}" for m, k in sorted(meshes.items())))
    slow = sorted(results, key=lambda r: -r[3])[:3]
    print("slowest: " + "; ".join(f"{r[0].mesh} {r[0].what} {r[3]:.1f} s" for r in slow))
    defects = [r for r in results if r[1] == "DEFECT"]
    for case, _, detail, _ in defects:
        print(f"\nDEFECT [{case.cls}] {case.mesh}: {case.what}\n  {detail}")
    print(f"\n{len(defects)} defects in {len(results)} cases")
    return 1 if defects else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=700, help="about this many cases (at least 500 by default)")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument(
        "--timeout", type=float, default=120.0, help="seconds per case before it counts as a hang"
    )
    ap.add_argument("--sample", action="store_true", help="only the small fixed sample that make test runs")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    cases = sample_cases() if args.sample else build_cases(load_surfaces(SHARED), args.cases, args.seed)
    print(
        f"{len(cases)} cases built in {time.perf_counter() - t0:.1f} s; running, {args.jobs} at a time, "
        f"{args.timeout:.0f} s limit each",
        flush=True,
    )
    results = run_cases(cases, args.jobs, args.timeout)
    code = report(results)
    print(f"total {time.perf_counter() - t0:.0f} s")
    return code


if __name__ == "__main__":
    sys.exit(main())
