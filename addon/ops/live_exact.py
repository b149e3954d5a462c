# SPDX-License-Identifier: GPL-3.0-or-later
"""A live decal's exact update in two parts: a background job, then one short write.

Place Decal (:func:`.place_decal.apply`) computes the placement and, from the mesh, arrays over all of
it; on a large mesh those arrays, not their copy into the mesh, are most of its write. Here the job
computes everything that needs no Blender data from the geometry read when it starts: the snap, the
placement and the write's arrays (:mod:`..outputs.decal_arrays`). The main thread then checks that
the decal and the mesh are still the ones the job worked on (:func:`..geometry_cache.is_current`)
and writes the arrays with Place Decal's own writers, in one step: a render or a save never sees a
half-written decal. When it cannot (Edit Mode, the mesh or the decal changed meanwhile, a shape the
viewport changes), :func:`write` says so and the caller places the decal with Place Decal itself.
"""

import numpy as np

from .. import arguments, coords, geometry_cache
from ..errors import UserError
from ..outputs import decal_arrays, decal_preview, decal_records
from . import place_decal


def _asked(kw) -> tuple:
    """What the placement depends on among Place Decal's arguments ``kw`` (compared before a write)."""
    return (
        kw["shape"],
        int(kw["sides"]),
        float(kw["width"]),
        float(kw["height"]),
        tuple(float(x) for x in kw["location"]),
        tuple(float(x) for x in kw["reference"]),
        float(kw["rotation"]),
        tuple(float(x) for x in kw["offset"]),
        bool(kw["exact"]),
        bool(kw["flip"]),
        kw.get("output", "MATERIAL"),
        kw["decal"],
    )


def start(context, kw):
    """``work(progress)`` for a background job that places decal ``kw["decal"]`` of ``kw["obj"]`` as
    :func:`.place_decal.apply` would with the arguments ``kw``, and prepares its write (the result
    :func:`write` takes), as ``work.geom`` the geometry it works on. The geometry, its edges and
    faces are read here, on the main thread."""
    obj = kw["obj"]
    as_mesh = kw.get("output") == "MESH"
    # the kept geometry is checked in full before the job's result is written (not twice)
    geom, on_base = geometry_cache.kept(obj), False
    if geom is None:
        geom, on_base = place_decal.read_geometry(context, obj, as_mesh)
    shot = place_decal.checked_shot(
        kw["shape"],
        kw["width"],
        kw["height"],
        kw["sides"],
        kw["rotation"],
        kw["offset"],
        kw["reference"],
        kw["exact"],
    )
    location = arguments.vector(kw["location"], f"the location of {kw['what']}")
    # read from the mesh now: the job reads no Blender data
    _ = geom.edges, geom.face_starts if as_mesh else None
    # only a geometry kept for this mesh can be checked unchanged at the write
    ready = not on_base and geometry_cache.is_kept(obj, geom)
    name, matrix, asked = obj.name, np.array(obj.matrix_world, np.float64), _asked(kw)

    def work(progress):
        if len(geom.triangles) == 0:
            raise UserError(f"'{name}' has no faces to place a decal on")
        limit = max(2 * max(shot[1], shot[2]), 0.05 * geom.size())
        center = place_decal.snapped_center(geom, location, limit, kw["what"], shot[5], name)
        placed = place_decal.place_or_refuse(geom, center, shot, kw["workers"])
        corners, res, _ = placed
        coords.check_encloses_a_vertex(geom, res.vertices, res.corners, corners, decal=True)
        arrays = decal_arrays.prepare(geom, res, kw["flip"], as_mesh, matrix) if ready else None
        return {
            "geom": geom,
            "shot": shot,
            "location": location,
            "placed": placed,
            "ready": arrays,
            "asked": asked,
        }

    work.geom = geom
    return work


def stale(obj, geom) -> bool:
    """Whether a job's geometry ``geom`` is no longer ``obj``'s mesh as it is (then it is forgotten:
    the next job reads it again); a job that failed on it is computed again instead of reported."""
    if obj is not None and geometry_cache.is_current(obj, geom):
        return False
    geometry_cache.forget()
    return True


def write(context, kw, done) -> str:
    """Write the decal a :func:`start` job placed (its result ``done``) with Place Decal's writers and
    the job's arrays, for Place Decal's arguments ``kw`` as they are now. Returns "written"; "again",
    nothing written, when the mesh or the decal changed while the job ran (its result is another
    mesh's: to compute again); "direct", nothing written, when the job has no arrays for this mesh
    or it is in Edit Mode (for Place Decal itself to write). Raises as Place Decal does (a user's
    layer of one of our names), nothing written."""
    obj, geom, ready = kw["obj"], done["geom"], done["ready"]
    if ready is None or obj.mode != "OBJECT":
        return "direct"
    if done["asked"] != _asked(kw) or stale(obj, geom):
        return "again"
    as_mesh = kw.get("output") == "MESH"
    k = place_decal.claim_decal(obj, kw["decal"], as_mesh)
    image = kw["image"]
    record = place_decal.settings_record(
        done["shot"], done["location"], kw["flip"], image, kw["use_material"] and not as_mesh
    )
    record["output"] = "MESH" if as_mesh else "MATERIAL"
    uvs = (ready.uv, ready.has_uv)
    placed = done["placed"]
    place_decal.write_placed(
        context, obj, geom, k, placed, record, uvs, image, kw["set_active"], kw["rebuild_material"], ready
    )
    place_decal.remember_placed(geom, placed[0], placed[1])
    return "written"


def keep_for_preview(obj, k, done) -> None:
    """After :func:`write`: decal ``k`` of ``obj``'s next preview starts from the job's arrays instead
    of reading its UV map back (a material layer)."""
    ready = done["ready"]
    if ready is not None and ready.seen is not None:
        rec = decal_records.decal_record(obj.data, k)
        decal_preview.keep_written(obj, k, rec, ready.corner_uv, *ready.seen)
