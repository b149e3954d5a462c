"""Where a Place Decal redo step's time goes, stage by stage (``bench_place_decal.py --breakdown``).

The stages are timed by wrapping the functions that run them (module attributes of the registered
extension) for the duration of a step; each is printed in seconds and as a ratio of the floor
measured in the same run. Runs inside headless bpy.
"""

import collections
import time
from importlib import import_module

#: (row label, module under the extension package (the first of several that has the attribute),
#: attribute, parent stage or None)
STAGES = (
    ("read the mesh (meshdata.Geometry)", "addon.ops.place_decal", "read_geometry", None),
    ("snap the location", "addon.ops.place_decal", "snapped_center", None),
    ("place: corners and coordinates", "addon.ops.place_decal", "place_or_refuse", None),
    (
        "  side rounds (exact side propagations, Newton)",
        "core.corners.rectangle_solve core.corners.placement",
        "measure",
        "place",
    ),
    ("  geodesic-ball refusal (Placer)", "core.corners.placement", "refuse_too_large", "place"),
    ("  coordinates() (planar weights, outer rings)", "core.pipeline", "SurfacePolygon.coordinates", "place"),
    ("decal UVs", "addon.ops.place_decal", "decal_edge.decal_uvs", None),
    ("write (UV map, masks, record, material)", "addon.ops.place_decal", "write_placed", None),
)
#: SurfacePolygon.timings keys, shown under the polygon's construction
POLYGON_PARTS = (
    ("geodesics", "    the coordinates' corner propagations (the floor's work)"),
    ("exp_map", "    log map and inside test (traced sides)"),
    ("region", "    region cut, validation, tables"),
)


class StageClock:
    """Wraps the :data:`STAGES` of the extension package ``pkg`` (its ``__name__``) while active:
    ``seconds`` collects the time per label, ``polygon`` that of SurfacePolygon's construction and
    its own timings. Stages the code does not have (an older checkout) are left out."""

    def __init__(self, pkg: str):
        self.pkg = pkg
        self.seconds: dict = collections.defaultdict(float)
        self._undo: list = []

    def _wrap(self, owner, name: str, label: str) -> None:
        real = getattr(owner, name)

        def timed(*args, **kwargs):
            t = time.perf_counter()
            try:
                return real(*args, **kwargs)
            finally:
                self.seconds[label] += time.perf_counter() - t

        setattr(owner, name, timed)
        self._undo.append((owner, name, real))

    def __enter__(self):
        for label, mods, attr, _ in STAGES:
            for mod in mods.split():
                try:
                    owner = import_module(f"{self.pkg}.{mod}")
                except ImportError:
                    continue
                *path, name = attr.split(".")
                for p in path:
                    owner = getattr(owner, p, None)
                if owner is not None and hasattr(owner, name):
                    self._wrap(owner, name, label)
                    break
        pipeline = import_module(f"{self.pkg}.core.pipeline")
        init = pipeline.SurfacePolygon.__init__
        clock = self

        def build(pol, *args, **kwargs):
            t = time.perf_counter()
            init(pol, *args, **kwargs)
            clock.seconds["  the coordinates' polygon (SurfacePolygon)"] += time.perf_counter() - t
            for key, label in POLYGON_PARTS:
                clock.seconds[label] += pol.timings.get(key, 0.0)

        pipeline.SurfacePolygon.__init__ = build
        self._undo.append((pipeline.SurfacePolygon, "__init__", init))
        return self

    def __exit__(self, *exc):
        for owner, name, real in reversed(self._undo):
            setattr(owner, name, real)
        self._undo.clear()


def print_breakdown(steps: list, floor: float) -> None:
    """One column per step kind: ``steps`` [(label, total seconds, StageClock.seconds)] of each kind's
    fastest step; ``floor`` (s) the certified-region floor of the same run."""
    print(f"**Where a redo step's time goes** (its fastest step per kind; s / floor, floor {floor:.3f} s):\n")
    print("| stage | " + " | ".join(label for label, _, _ in steps) + " |")
    print("|---|" + "---|" * len(steps))
    labels = [s[0] for s in STAGES[:3]] + [s[0] for s in STAGES[3:5]]
    labels += ["  the coordinates' polygon (SurfacePolygon)"] + [lb for _, lb in POLYGON_PARTS]
    labels += [STAGES[5][0]] + [s[0] for s in STAGES[6:]]
    for lb in labels:
        cells = [f"{sec.get(lb, 0.0):.3f} ({sec.get(lb, 0.0) / floor:.2f})" for _, _, sec in steps]
        print(f"| {lb.strip()} | " + " | ".join(cells) + " |")
    top = [s[0] for s in STAGES if s[3] is None]
    left = [t - sum(sec.get(lb, 0.0) for lb in top) for _, t, sec in steps]
    rest = [f"{x:.3f} ({x / floor:.2f})" for x in left]
    print("| the rest of the operator (undo step, checks, report) | " + " | ".join(rest) + " |")
    print(
        "| **the whole step** | " + " | ".join(f"**{t:.3f} ({t / floor:.2f})**" for _, t, _ in steps) + " |"
    )
    print()
