"""``make fuzz``, second part: a sweep of about 340 operator calls through the installed extension.

Builds the extension zip (scripts/build_extension.py), installs it into a sandboxed Blender
(tests/addon/sc_harness.py's worker, as the extension suite does) and runs the calls of
tests/addon/sc_fuzz.py there: Place Decal, decal handles, Remove Decal, Seamless Layout UV,
Set Polygon and Compute with corners from scripts, other operators' numeric properties, Bake Decals
and Bake Colors, the image drop and the click mode from scripts (tests/addon/sc_fuzz_apps.py); valid,
unusual and bad values. Each call is ok, refused (our own report, nothing changed) or a DEFECT
(a silently wrong result, a bad value accepted, a foreign exception, data changed on failure, a
Blender crash). Prints a table; exits 1 on any defect. Run it with an extension environment:

    .venv-5.3/bin/python scripts/fuzz_operators.py [--cases N] [--seed S] [--chunk K] [--show CLASS]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from collections import Counter, defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ADDON_TESTS = ROOT / "tests" / "addon"
sys.path.insert(0, str(ADDON_TESTS))

import sc_harness  # noqa: E402


def build_zip(out: Path) -> Path:
    r = subprocess.run(
        [
            sys.executable,
            str(ROOT / "scripts" / "build_extension.py"),
            "--platform",
            "linux-x64",
            "--output-dir",
            str(out),
        ],
        capture_output=True,
        text=True,
        cwd=str(ROOT),
        check=False,
    )
    if r.returncode != 0:
        sys.exit(f"build_extension.py failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
    return min(out.glob("surface_coords-*-linux_x64.zip"))


def count_calls(worker, n: int, seed: int, out: Path) -> int:
    """How many calls sc_fuzz.build_calls(n, seed) makes, asked of the Blender worker (it imports bpy)."""
    worker.start()
    sc_harness.send(
        worker.proc.stdin,
        ("call", str(ADDON_TESTS / "sc_fuzz.py"), "count_to_file", {"out": str(out), "n": n, "seed": seed}),
    )
    kind, payload = worker._recv()
    if kind != "ok":
        sys.exit(f"the Blender worker could not count the calls ({kind}): {str(payload)[-600:]}")
    return int(out.read_text())


def run(n: int, seed: int, chunk: int, tmp: Path) -> list:
    """Every call's row; the worker restarts after a crash, which counts for the call it died in."""
    worker = sc_harness.BlenderWorker(build_zip(tmp), tmp / "user", tmp / "worker.log")
    (tmp / "user").mkdir()
    out = tmp / "rows.jsonl"
    rows, start = {}, 0
    try:
        total = count_calls(worker, n, seed, tmp / "n")
        while start < total:
            stop = min(start + chunk, total)
            if worker.proc is None:
                worker.start()
            sc_harness.send(
                worker.proc.stdin,
                (
                    "call",
                    str(ADDON_TESTS / "sc_fuzz.py"),
                    "sweep_to_file",
                    {"out": str(out), "start": start, "stop": stop, "n": n, "seed": seed},
                ),
            )
            kind, payload = worker._recv()
            if out.exists():
                for line in out.read_text().splitlines():
                    r = json.loads(line)
                    rows[r["i"]] = r
            done = [i for i in range(start, stop) if i in rows]
            if kind == "ok":
                start = stop
            else:
                bad = max(done) + 1 if done else start
                rows[bad] = {
                    "i": bad,
                    "cls": "?",
                    "mesh": "?",
                    "what": f"call {bad}",
                    "verdict": "DEFECT",
                    "detail": f"the worker failed ({kind}): {str(payload)[-600:]}",
                }
                worker.proc = None if kind == "crash" else worker.proc
                start = bad + 1
            print(f"  {len(rows)}/{total} calls", file=sys.stderr, flush=True)
    finally:
        worker.stop()
    return [rows[i] for i in sorted(rows)]


def report(rows, show: str = "") -> int:
    by = defaultdict(Counter)
    for r in rows:
        by[r["cls"]][r["verdict"]] += 1
    width = max(len(c) for c in by) + 2
    print(f"\n{'operator class':<{width}} {'calls':>6} {'ok':>6} {'refused':>8} {'DEFECT':>7}")
    tot = Counter()
    for cls in sorted(by):
        c = by[cls]
        tot.update(c)
        print(f"{cls:<{width}} {sum(c.values()):>6} {c['ok']:>6} {c['refused']:>8} {c['DEFECT']:>7}")
    print(f"{'all':<{width}} {sum(tot.values()):>6} {tot['ok']:>6} {tot['refused']:>8} {tot['DEFECT']:>7}")
    for r in rows:
        if show and show in r["cls"] and r["verdict"] != "DEFECT":
            print(f"\n{r['verdict']} [{r['cls']}] {r['mesh']}: {r['what']}\n  {r['detail']}")
    defects = [r for r in rows if r["verdict"] == "DEFECT"]
    for r in defects:
        print(f"\nDEFECT [{r['cls']}] {r['mesh']}: {r['what']}\n  {r['detail']}")
    print(f"\n{len(defects)} defects in {len(rows)} operator calls")
    return 1 if defects else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=340, help="about this many calls (a multiple of 34)")
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--chunk", type=int, default=40, help="calls per request to the Blender worker")
    ap.add_argument(
        "--show", default="", help="also print the ok and refused calls of classes containing this"
    )
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="sc_fuzz_ops_") as tmp:
        rows = run(args.cases, args.seed, args.chunk, Path(tmp))
    code = report(rows, args.show)
    print(f"total {time.perf_counter() - t0:.0f} s")
    return code


if __name__ == "__main__":
    sys.exit(main())
