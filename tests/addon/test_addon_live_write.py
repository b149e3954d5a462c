"""A live decal's exact update (the job prepares the write, the main thread copies it in) writes bit
for bit what Place Decal writes with the same parameters, computed afresh: the decal's UV map and
masks, or its mesh decal object, its record (mesh checksum included) and the stored polygon; the
user's layers stay as they were; a mesh edited while the job runs, and a save while it runs, still
get the exact decal of the mesh as it is. The handler and the timer functions are called directly
(headless Blender has no event loop)."""

import contextlib

import pytest
from sc_harness import in_blender


def _sheet(B, name):
    """A wavy sheet, moved and turned (its local space is not the world's), half of it shaded flat,
    with a user attribute, and a large decal with its handle placed on it."""
    import bpy
    import numpy as np

    ob = B.grid(40, 40, size=2.0, name=name)
    me = ob.data
    co = np.empty(len(me.vertices) * 3, np.float32)
    me.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    co[:, 2] = 0.15 * np.sin(3 * co[:, 0]) * np.cos(2 * co[:, 1])
    me.vertices.foreach_set("co", co.ravel())
    mid = np.empty(len(me.polygons) * 3)
    me.polygons.foreach_get("center", mid)
    me.polygons.foreach_set("use_smooth", mid.reshape(-1, 3)[:, 0] > 0.1)
    mine = me.attributes.new("mine", "FLOAT", "POINT")
    mine.data.foreach_set("value", np.arange(len(me.vertices), dtype=np.float32))
    me.update()
    ob.location = (0.3, -0.2, 0.1)
    ob.rotation_euler = (0.0, 0.0, 0.4)
    bpy.context.view_layer.update()
    return ob


def _place(bpy, output):
    assert bpy.ops.mesh.surface_coords_place_decal(
        use_cursor=False, location=(0.35, -0.23, 0.1), width=0.8, height=0.5, handle=True, output=output
    ) == {"FINISHED"}


@contextlib.contextmanager
def _moved_live_decal(B, output, rest=None):
    """A decal placed with ``output`` on the sheet "Live", counted as large (a preview while its
    Control Empty moves, the exact decal at rest), its Control Empty moved once and the preview
    drawn: yields (update_decals, the object, the Control Empty, a snapshot of the user's data taken
    before the move); the live limits are given back after (``rest``: the resting time meanwhile,
    else as it is)."""
    import bpy
    import mathutils

    U = B.ext("addon.ops.update_decals")
    limit, resting = U.LIVE_LIMIT, U.RESTING_S
    try:
        U.LIVE_LIMIT = 10  # this decal counts as large: preview, then exact at rest
        if rest is not None:
            U.RESTING_S = rest
        B.reset_scene()
        ob = _sheet(B, "Live")
        _place(bpy, output)
        (e,) = B.ext("addon.outputs.decal_handle").handles(ob)
        mine = B.snapshot(ob)
        e.matrix_world = mathutils.Matrix(_moved_matrix(e).tolist())
        bpy.context.view_layer.update()  # the handler draws the preview
        yield U, ob, e, mine
    finally:
        U.LIVE_LIMIT, U.RESTING_S = limit, resting


def _moved_matrix(e):
    """The handle's matrix turned by 20 degrees about its normal, moved and its width scaled."""
    import sc_blender as B

    return B.handle_turned(e, 20, 1.15, (0.08, 0.05, 0.0))


def _written(B, ob):
    """Everything a placement wrote on ``ob`` and its mesh decal, as exact values."""
    import numpy as np

    me = ob.data
    names = B.ext("addon.names")
    rec = me[names.DECALS_PROP].to_dict()
    out = {
        "records": rec,
        "placement": me[names.PLACEMENT_PROP].to_dict(),
        "polygon": me[names.CORNER_POINTS_PROP].to_dict(),
        "source": me.get(names.POLYGON_SOURCE_PROP),
        "active_uv": me.uv_layers.active.name,
        "owned": sorted(me.get(names.OWNED_PROP, [])),
    }
    r = rec["0"]
    if r["output"] != "MESH":
        loops = np.empty(len(me.loops) * 2, np.float32)
        me.uv_layers[r["uv"]].uv.foreach_get("vector", loops)
        out.update(uv=loops, mask=B.attr(ob, r["mask"])[0], has_uv=B.attr(ob, r["has_uv"])[0])
        return out
    M = B.ext("addon.outputs.mesh_decal")
    dob = M.find(ob, 0)
    dm = dob.data
    co = np.empty(len(dm.vertices) * 3, np.float32)
    dm.vertices.foreach_get("co", co)
    lv = np.empty(len(dm.loops), np.int32)
    dm.loops.foreach_get("vertex_index", lv)
    starts = np.empty(len(dm.polygons), np.int32)
    dm.polygons.foreach_get("loop_start", starts)
    smooth = np.empty(len(dm.polygons), bool)
    dm.polygons.foreach_get("use_smooth", smooth)
    uv = np.empty(len(dm.loops) * 2, np.float32)
    dm.uv_layers[M.UV_NAME].uv.foreach_get("vector", uv)
    out.update(
        co=co,
        loops=lv,
        starts=starts,
        smooth=smooth,
        decal_uv=uv,
        source=B.attr(dob, M.SOURCE_VERTEX_ATTR)[0],
        inside=B.attr(dob, M.INSIDE_ATTR)[0],
        offset=dm["surface_coords_offset"],
        modifiers=[(m.name, m.type) for m in dob.modifiers],
        materials=[m.name.split(" (")[0] for m in dm.materials],
        matrix=np.array(dob.matrix_world),
    )
    return out


def _assert_same_writes(a, b):
    import numpy as np

    assert set(a) == set(b)
    for key in a:
        if isinstance(a[key], np.ndarray):
            assert a[key].dtype == b[key].dtype and np.array_equal(a[key], b[key]), key
        elif isinstance(a[key], dict):
            assert a[key] == b[key], (key, _differing(a[key], b[key]))
        else:
            assert a[key] == b[key], key


def _differing(a, b, path=""):
    """The paths where nested dicts ``a`` and ``b`` differ, with both values."""
    if isinstance(a, dict) and isinstance(b, dict):
        return [d for k in sorted(set(a) | set(b)) for d in _differing(a.get(k), b.get(k), f"{path}/{k}")]
    return [] if a == b else [(path, a, b)]


def _fresh(B, U, name, output, m, edit=None):
    """What Place Decal writes afresh for the handle at ``m`` on a new sheet (``edit``ed first)."""
    import bpy
    import mathutils

    B.ext("addon.ops.placing").clear_cache()
    B.ext("addon.geometry_cache").forget()
    ref = _sheet(B, name)
    _place(bpy, output)
    if edit is not None:
        edit(ref)
    (f,) = B.ext("addon.outputs.decal_handle").handles(ref)
    f.matrix_world = mathutils.Matrix(m.tolist())
    U.follow(bpy.context, f, B.ext("addon.preferences").read(bpy.context).workers)
    return _written(B, ref), [float(x) for row in f.matrix_world for x in row]


def _lift(ob):
    """An edit of the mesh: the sheet tilted a little (its shape, so the decal's fit, kept)."""
    import numpy as np

    me = ob.data
    co = np.empty(len(me.vertices) * 3, np.float32)
    me.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    co[:, 2] += 0.02 * co[:, 0]
    me.vertices.foreach_set("co", co.ravel())
    me.update()


@pytest.mark.parametrize("output", ["MESH", "MATERIAL"])
@in_blender
def test_the_live_exact_update_writes_bit_for_bit_what_place_decal_writes(output):
    import numpy as np
    import sc_blender as B

    P = B.ext("addon.outputs.decal_preview")
    placing = B.ext("addon.ops.placing")
    with _moved_live_decal(B, output) as (U, ob, e, mine):
        assert P.state_text(ob, 0).startswith("Preview")
        # the handle as the update left it (its matrix is read back from its parts)
        want, handle = _fresh(B, U, "Fresh", output, np.array(e.matrix_world))
        placing.clear_cache()  # the job computes the placement again
        U.RESTING_S = 0.0
        writes, placed = U.stats["exact_writes"], placing.stats["placed"]
        B.settle_live(U)
        assert U.stats["exact_writes"] == writes + 1, "the job's arrays were not written"
        assert placing.stats["placed"] == placed + 1, "placed again on the main thread"
        assert P.state_text(ob, 0) == "Exact"
        _assert_same_writes(_written(B, ob), want)
        # the handle is put at the record's frame (bit for bit the same record): to float32 rounding
        np.testing.assert_allclose([x for row in e.matrix_world for x in row], handle, atol=1e-6)
        B.assert_untouched(ob, mine)


@pytest.mark.parametrize("when", ["before the rest", "while the job runs"])
@in_blender
def test_a_mesh_edited_before_the_exact_update_gets_the_decal_of_the_edited_mesh_from_a_new_job(when):
    """The job starts from the kept geometry, checked in full only before its result is written: a
    mesh edited before the rest (the kept geometry is stale) or while the job runs gets its exact
    decal from a second job, on the mesh as it is."""
    import numpy as np
    import sc_blender as B

    with _moved_live_decal(B, "MESH") as (U, ob, e, _):
        want = _fresh(B, U, "Fresh", "MESH", np.array(e.matrix_world), edit=_lift)[0]
        B.ext("addon.ops.placing").clear_cache()
        B.ext("addon.geometry_cache").read(ob)  # kept as Place Decal left it
        if when == "before the rest":
            _lift(ob)  # the kept geometry is stale now (the same counts)
        U.RESTING_S = 0.0
        jobs, writes = U.stats["exact_jobs"], U.stats["exact_writes"]
        U.settle()  # starts the job on the kept geometry
        assert U.exact_job() is not None
        U.exact_job().wait(120.0)
        if when == "while the job runs":
            _lift(ob)  # edited before the job's result is written
        B.settle_live(U)
        # the first job's result was another mesh's: a second job placed it on the mesh as it is
        assert (U.stats["exact_jobs"], U.stats["exact_writes"]) == (jobs + 2, writes + 1)
        _assert_same_writes(_written(B, ob), want)


@in_blender
def test_a_save_while_the_exact_job_runs_writes_its_decal_first():
    import os
    import tempfile

    import bpy
    import numpy as np
    import sc_blender as B

    P = B.ext("addon.outputs.decal_preview")
    with _moved_live_decal(B, "MATERIAL") as (U, ob, e, _):
        want = _fresh(B, U, "Fresh", "MATERIAL", np.array(e.matrix_world))[0]
        B.ext("addon.ops.placing").clear_cache()
        U.RESTING_S = 0.0
        U.settle()  # the job starts; the save comes before its result is written
        assert U.exact_job() is not None
        writes = U.stats["exact_writes"]
        path = os.path.join(tempfile.mkdtemp(), "live.blend")
        assert bpy.ops.wm.save_as_mainfile(filepath=path, copy=True) == {"FINISHED"}
        assert U.stats["exact_writes"] == writes + 1
        assert P.state_text(ob, 0) == "Exact" and U.exact_job() is None
        _assert_same_writes(_written(B, ob), want)
        assert U.settle() is None  # nothing left for the timer


@in_blender
def test_the_first_preview_after_an_exact_update_is_the_one_drawn_from_the_uvs_read_back():
    """A material layer's first preview after the live exact update starts from the job's arrays
    instead of reading the UV map back: what it keeps is the map as written (bit for bit), and its
    preview is the one drawn from the map read back."""
    import bpy
    import mathutils
    import numpy as np
    import sc_blender as B

    P = B.ext("addon.outputs.decal_preview")
    with _moved_live_decal(B, "MATERIAL", rest=0.0) as (U, ob, e, _):
        writes = U.stats["exact_writes"]
        B.settle_live(U)
        assert U.stats["exact_writes"] == writes + 1
        rec = ob.data["surface_coords_placement"].to_dict()
        written = _written(B, ob)["uv"]
        m = np.array(e.matrix_world)
        m[:3, 3] += (0.03, -0.02, 0.0)
        e.matrix_world = mathutils.Matrix(m.tolist())
        read_back = P.stats["read_back"]
        bpy.context.view_layer.update()  # the first preview, from what the write kept
        assert P.state_text(ob, 0).startswith("Preview")
        assert P.stats["read_back"] == read_back, "the first preview read the UV map back"
        kept = _written(B, ob)["uv"]
        P.restore(ob, 0, rec)  # puts back the exact UVs it kept: the map as written
        np.testing.assert_array_equal(_written(B, ob)["uv"], written)
        P.show(ob, 0, rec, np.array(e.matrix_world))  # read back from the map this time
        assert P.stats["read_back"] == read_back + 1
        np.testing.assert_allclose(_written(B, ob)["uv"], kept, atol=1e-6)
        assert not np.array_equal(kept, written), "the preview did not move the decal"
        U.make_exact()
