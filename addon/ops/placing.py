# SPDX-License-Identifier: GPL-3.0-or-later
"""A decal's corners from its point, size and angle (:mod:`core.corners.placement`), with the redo caches.

Redo-panel tweaks reuse what was computed: the cursor's snap is cached per (geometry, location), the
corners and coordinates per placement, and the geometry's ``core.Placer`` (its regions and last solve),
so changing only the image, flip or material settings costs no geodesics; size, rotation or offset
re-place the corners and recompute, starting from the last placement.
"""

import numpy as np

from ... import core
from ...core.distances import pool
from .. import cache
from ..errors import UserError

SNAPS = cache.Recent(8)  # (geometry, location) -> the closest surface point
PLACED = cache.Recent(8)  # placement -> (corners, coordinates, center used)
PLACERS = cache.Recent(2)  # geometry -> core.Placer
#: a placement whose propagations took this long (seconds, in this process) starts the worker pool
#: for the redo steps after it (Automatic workers): one step gains more than the start costs
POOL_PAYS_S = 0.3
stats = {"placed": 0, "reused": 0, "snapped": 0, "last_seconds": 0.0}  # counters: what a run placed or reused


def clear_cache() -> None:
    SNAPS.clear()
    PLACED.clear()
    PLACERS.clear()


def placer(geom):
    """The core.Placer of this geometry (kept across redo steps: the center's region and the last
    rectangle's solution are reused, so a size or angle tweak starts next to its answer)."""
    key = geom.fingerprint()
    got = PLACERS.get(key)
    return got if got is not None else PLACERS.put(key, core.Placer(geom.vertices, geom.triangles))


OUTPUTS = [
    (
        "MESH",
        "Mesh Decal",
        "A child object holding the faces under the decal with its own UVs and material; "
        "the object's materials stay as they are",
    ),
    (
        "MATERIAL",
        "Material Layer",
        "A UV map on the object and decal copies of its materials, shown through object-linked slots",
    ),
]

SHAPES = [
    (
        "RECTANGLE",
        "Rectangle",
        "A width x height rectangle whose geodesic sides are measured along the surface",
    ),
    ("POLYGON", "Regular Polygon", "A regular n-gon whose corners lie at half the width from the center"),
]


def snap(geom, location, max_distance, what="the 3D cursor", hint=" (set Max Distance to allow more)"):
    """The closest surface point of a world location (cached per geometry and location); ``what``
    names what the user put there (the cursor, Location, a handle) in the refusal."""
    key = (geom.fingerprint(), tuple(round(float(x), 12) for x in location))
    got = SNAPS.get(key)
    if got is None:
        got = SNAPS.put(key, core.closest_points(geom.vertices, geom.triangles, [location]))
        stats["snapped"] += 1
    if got.distance[0] > max_distance:
        raise UserError(
            f"Put {what} on the surface: it is {got.distance[0]:.4g} from the mesh, farther than "
            f"{max_distance:.4g}{hint}"
        )
    return got.points()[0]


def place(geom, center, shape, width, height, sides, rotation, offset, reference, exact=False, workers=1):
    """Corners (surface points), their coordinates and the center actually used, for one placement
    (cached: the same placement on the same geometry is not recomputed)."""
    key = (
        geom.fingerprint(),
        center.face,
        center.barycentric,
        shape,
        round(width, 12),
        round(height, 12),
        int(sides),
        round(rotation, 12),
        tuple(round(float(o), 12) for o in offset),
        tuple(round(float(r), 9) for r in reference),
        bool(exact),
    )
    got = PLACED.get(key)
    if got is not None:
        stats["reused"] += 1
        return got
    pl = placer(geom)
    pl.workers = workers  # the rectangle's side measurements run on the pool too
    c = center
    off = np.asarray(offset, dtype=np.float64)
    if np.hypot(*off) > 0:
        # the offset is a geodesic step from the snapped point, in the decal's own axes
        ang = rotation + np.arctan2(off[1], off[0])
        c = pl.shoot(center, [ang], [float(np.hypot(*off))], reference=reference)[0]
    if shape == "RECTANGLE":
        # the corner propagations of the coordinates measure the solve's last sides too
        pol = pl.rectangle_polygon(c, width, height, rotation, reference=reference, exact=exact, ring_depth=2)
        corners = pol.corner_points
    else:  # a regular n-gon: corners at half the width (exact)
        a = rotation + 2 * np.pi * np.arange(int(sides)) / int(sides)
        corners = pl.shoot(c, a, np.full(int(sides), width / 2), reference=reference)
        pol = pl.polygon(corners, exact=exact, ring_depth=2)
    res = pol.coordinates(outer_ring=2)
    got = (corners, res, c)
    PLACED.put(key, got)
    stats["placed"] += 1
    if workers is None and pol.timings["geodesics"] >= POOL_PAYS_S:
        # redo steps follow: start the worker processes now (in the background) rather than in one
        pool.start_pool_soon(None)
    return got


#: sizes tried, as fractions of the refused one, for the size that fits (each a whole placement)
FIT_SCALES = (0.75, 0.5, 0.35, 0.25)


def _size_text(x: float) -> float:
    """``x`` rounded down to 3 significant digits, as the number the message prints (and a script or
    the redo panel types back: the same float, so the placement it was checked with is reused)."""
    e = np.floor(np.log10(x)) - 2
    return float(f"{np.floor(x / 10.0**e) * 10.0**e:.3g}")


def fitting_size(
    geom, center, shape, width, height, sides, rotation, offset, reference, exact=False, workers=1
):
    """After a refusal: the largest of :data:`FIT_SCALES` times the decal's size that places here
    (corners and coordinates, checked by placing it), as (width, height), or None."""
    for s in FIT_SCALES:
        w, h = _size_text(s * width), _size_text(s * height)
        try:
            place(geom, center, shape, w, h, sides, rotation, offset, reference, exact, workers=workers)
        except (core.PolygonError, core.MeshError):
            continue
        return w, h
    return None


def decal_error_text(ex, fits=None) -> str:
    """A placement's refusal for the status bar: what to change about the decal first (its size, its
    place, or the mesh), then the engine's own words (which speak of corners and polygons). ``fits``:
    (width, height) that was placed here instead."""
    text = str(ex)
    text = text[:1].lower() + text[1:]
    size = f"at most {fits[0]:g} x {fits[1]:g} (that size fits here)" if fits else "smaller"
    if isinstance(ex, core.MeshError):
        return (
            f"Repair the mesh near the decal, or move the decal or make it {size} so that it stays away "
            f"from the defect: {text}"
        )
    return f"Make the decal {size} or move it: {text}"
