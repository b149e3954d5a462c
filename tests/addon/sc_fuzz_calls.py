"""The calls of ``make fuzz``'s operator sweep (sc_fuzz.py runs and judges them): Place Decal with
valid, unusual and bad values, decal handles, Remove Decal, Unwrap Seamless Quads, Set Polygon and
Compute with corners from scripts, and the other operators' numeric properties. Plain data: this
module needs neither bpy nor the extension."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

NAN, INF = float("nan"), float("inf")
GRID_N = 12  # subdivisions of the fuzzed grid: (GRID_N + 1)^2 vertices


@dataclass
class Call:
    """One operator call: ``bpy.ops.<op>(**kwargs)`` after ``setup`` on ``mesh``; ``expect``
    "any" (a result or our refusal) or "refuse"."""

    cls: str
    mesh: str
    op: str
    kwargs: dict = field(default_factory=dict)
    expect: str = "any"
    setup: str = ""
    cursor: tuple = (0.0, 0.0, 0.0)
    then: dict | None = None  # handles: where the handle is moved (location, scale)

    @property
    def what(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.kwargs.items())
        return f"{self.setup + ': ' if self.setup else ''}{self.op}({args})" + (
            f" then {self.then}" if self.then else ""
        )


def surface_point(mesh, rng):
    if mesh == "grid":
        return (float(rng.uniform(-0.6, 0.6)), float(rng.uniform(-0.6, 0.6)), 0.0)
    v = rng.normal(size=3)
    return tuple(float(x) for x in v / np.linalg.norm(v))


BAD_PLACE = {
    "width": [0.0, -1.0, NAN, INF, -INF, 1e30],
    "height": [0.0, -0.5, NAN, INF],
    "rotation": [NAN, INF, -INF],
    "offset": [(NAN, 0.0), (INF, 0.0), (0.0, -INF), (1e30, 0.0)],
    "max_distance": [NAN, -1.0, INF],
    "sides": [2, 0, -3, 65, 1000],
    "decal": [-2, -100],
    "location": [(NAN, 0.0, 0.0), (0.0, INF, 0.0), (0.0, 0.0, 29.0)],
}
ODD_PLACE = {
    "rotation": [1e12, 1e15, -7.5, 2 * math.pi, 100.0],
    "width": [1e-6, 3.0, 100.0],
    "offset": [(0.1, 0.0), (0.0, -0.15), (0.05, 0.05)],
    "max_distance": [1e-9, 0.01, 10.0],
}


def place_calls(rng, n_valid, n_bad):
    calls = []
    for _ in range(n_valid):
        mesh = str(rng.choice(["grid", "sphere"]))
        kw = dict(
            width=float(rng.uniform(0.08, 0.5)),
            height=float(rng.uniform(0.08, 0.5)),
            rotation=float(rng.uniform(-4, 4)),
        )
        if rng.random() < 0.3:
            kw["shape"], kw["sides"] = "POLYGON", int(rng.integers(3, 9))
        if rng.random() < 0.5:
            key = str(rng.choice(list(ODD_PLACE)))
            vals = ODD_PLACE[key]
            kw[key] = vals[int(rng.integers(len(vals)))]
        calls.append(
            Call(
                "place: valid and odd",
                mesh,
                "mesh.surface_coords_place_decal",
                kw,
                cursor=surface_point(mesh, rng),
            )
        )
    keys = list(BAD_PLACE)
    for i in range(n_bad):
        key = keys[i % len(keys)]
        vals = BAD_PLACE[key]
        val = vals[int(rng.integers(len(vals)))]
        mesh = str(rng.choice(["grid", "sphere"]))
        kw = {key: val}
        if key == "location":
            kw["use_cursor"] = False
        if key == "sides":
            kw["shape"] = "POLYGON"
        expect = "any" if (key, val) in (("width", 1e30),) else "refuse"
        calls.append(
            Call(
                "place: bad argument",
                mesh,
                "mesh.surface_coords_place_decal",
                kw,
                expect=expect,
                cursor=surface_point(mesh, rng),
            )
        )
    # a NaN cursor
    calls.append(
        Call(
            "place: bad argument",
            "grid",
            "mesh.surface_coords_place_decal",
            {},
            "refuse",
            cursor=(NAN, 0.0, 0.0),
        )
    )
    return calls


def remove_calls(rng, n):
    out = []
    for _ in range(n):
        k = int(rng.choice([-3, -1, -1, 0, 1, 2, 7]))
        out.append(
            Call(
                "remove",
                "grid",
                "mesh.surface_coords_remove_decal",
                {"decal": k},
                "refuse" if k < -1 or k > 1 else "any",
                setup="two decals",
                cursor=surface_point("grid", rng),
            )
        )
    return out


def handle_calls(rng, n):
    out = []
    for _ in range(n):
        mesh = str(rng.choice(["grid", "sphere"]))
        start = surface_point(mesh, rng)
        r = rng.random()
        if r < 0.5:
            to = surface_point(mesh, rng)
        elif r < 0.75:
            to = tuple(float(x) for x in 40 * np.asarray(surface_point(mesh, rng)) + [0, 0, 40])
        else:
            to = start
        scale = [(1.0, 1.0, 1.0), (0.0, 1.0, 1.0), (1.5, 0.7, 1.0), (1e-7, 1e-7, 1.0), (80.0, 80.0, 1.0)][
            int(rng.integers(5))
        ]
        out.append(
            Call(
                "handles",
                mesh,
                "mesh.surface_coords_place_decal",
                {"width": 0.3, "height": 0.2, "handle": True},
                cursor=start,
                then={"location": to, "scale": scale},
            )
        )
    return out


def layout_calls(rng, n):
    m = GRID_N + 1
    out = []
    for _ in range(n):
        r = rng.random()
        s, cols = int(rng.integers(2, 5)), 1
        r0, c0 = int(rng.integers(0, GRID_N - 2 * s)), int(rng.integers(0, GRID_N - 2 * s))

        def quad(r, c, s=s):
            return f"{r * m + c} {r * m + c + s} {(r + s) * m + c + s} {(r + s) * m + c}"

        if r < 0.4:
            text, expect = quad(r0, c0) + "; " + quad(r0, c0 + s), "any"
            cols = 2
        elif r < 0.6:
            text, expect = quad(r0, c0), "any"
        else:
            text = str(
                rng.choice(
                    [
                        "1 2 3",
                        "a b c d",
                        "-1 0 14 13",
                        f"0 1 {m * m + 5} {m}",
                        "0 0 0 0",
                        "1.5 2 3 4",
                        "0 1 2 3",
                        "nan 1 2 3",
                    ]
                )
            )
            expect = "refuse"
        if rng.random() < 0.2:
            cols, expect = int(rng.choice([0, -1, 1001])), "refuse"
        out.append(
            Call("layout", "grid", "mesh.surface_coords_layout", {"polygons": text, "columns": cols}, expect)
        )
    return out


def corner_calls(rng, n):
    m = GRID_N + 1
    out = []
    for _ in range(n):
        op = str(rng.choice(["mesh.surface_coords_set_polygon", "mesh.surface_coords_compute"]))
        r = rng.random()
        if r < 0.35:
            c = [3 * m + 3, 3 * m + 8, 8 * m + 8, 8 * m + 3][: int(rng.integers(3, 5))]
            kw, expect = {"corner_vertices": [{"name": "", "index": i} for i in c]}, "any"
        elif r < 0.7:
            c = [int(x) for x in rng.integers(0, m * m, 4)]
            c[int(rng.integers(4))] = int(rng.choice([-1, -50, m * m, 10**6, c[0]]))
            kw, expect = {"corner_vertices": [{"name": "", "index": i} for i in c]}, "refuse"
        else:
            pts = [(-0.4, -0.4, 0.0), (0.4, -0.4, 0.0), (0.4, 0.4, 0.0), (-0.4, 0.4, 0.0)]
            expect = "any"
            if rng.random() < 0.6:
                pts[int(rng.integers(4))] = [(NAN, 0.0, 0.0), (0.0, 0.0, 50.0), (0.0, INF, 0.0)][
                    int(rng.integers(3))
                ]
                expect = "refuse"
            kw = {"corner_locations": [{"name": "", "co": p} for p in pts]}
        out.append(Call("corners from scripts", "grid", op, kw, expect))
    return out


def property_calls(rng, n):
    table = [
        ("mesh.surface_coords_show", "index", [0, 3, -1, 4, 99]),
        ("mesh.surface_coords_show", "iso_lines", [0, 10, -1, 201]),
        ("mesh.surface_coords_reorder", "first", [0, 2, -1, 4]),
        ("mesh.surface_coords_decal", "rotation", [0.5, 1e12, NAN, INF]),
        ("mesh.surface_coords_decal", "scale", [1.0, 0.5, 0.0, -1.0, NAN]),
    ]
    bad = {
        ("index", -1),
        ("index", 4),
        ("index", 99),
        ("iso_lines", -1),
        ("iso_lines", 201),
        ("first", -1),
        ("first", 4),
        ("rotation", NAN),
        ("rotation", INF),
        ("scale", 0.0),
        ("scale", -1.0),
    }
    out = []
    for i in range(n):
        op, prop, vals = table[i % len(table)]
        v = vals[int(rng.integers(len(vals)))]
        refuse = (prop, v) in bad or (isinstance(v, float) and math.isnan(v))
        out.append(
            Call("other properties", "grid", op, {prop: v}, "refuse" if refuse else "any", setup="polygon")
        )
    return out
