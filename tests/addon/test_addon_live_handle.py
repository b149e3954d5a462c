"""A decal handle that follows live at any size: while it moves, a preview (the exact UVs moved, turned
and scaled); at rest the exact decal (a background job the timer starts and writes), the same as the
synchronous update; a save or a render while a preview shows gets the exact decal. The handler and
the timer functions are called directly (headless Blender has no event loop)."""

import pytest
from sc_harness import in_blender


def _sheet(B, name, output="MESH"):
    import bpy

    ob = B.grid(40, 40, size=2.0, name=name)
    bpy.context.view_layer.update()
    assert bpy.ops.mesh.surface_coords_place_decal(
        use_cursor=False, location=(0.05, -0.03, 0.0), width=0.8, height=0.5, handle=True, output=output
    ) == {"FINISHED"}
    return ob


def _turn_move_scale(e):
    """Turn the handle by 30 degrees about its normal, move it 0.1 along X and 0.05 along Y, scale its
    width by 1.2 (a new matrix: the depsgraph handler sees it on the next update)."""
    import bpy
    import mathutils
    import sc_blender as B

    m = B.handle_turned(e, 30, 1.2, (0.1, 0.05, 0.0))
    e.matrix_world = mathutils.Matrix(m.tolist())
    bpy.context.view_layer.update()


def _uv(B, ob):
    """(UV (M, 2), inside (M,) bool, record) of decal 0 per vertex of ``ob``: read from its UV map
    and mask on ``ob``, or from its mesh decal's object (mapped back through its source vertices)."""
    import numpy as np

    rec = ob.data["surface_coords_placement"].to_dict()
    if rec.get("output") != "MESH":
        return B.uv_by_vertex(ob, rec["uv"]), B.attr(ob, rec["mask"])[0].ravel().astype(bool), rec
    M = B.ext("addon.outputs.mesh_decal")
    dob = M.find(ob, 0)
    src = B.attr(dob, M.SOURCE_VERTEX_ATTR)[0].ravel()
    uv, inside = np.zeros((len(ob.data.vertices), 2)), np.zeros(len(ob.data.vertices), bool)
    uv[src] = B.uv_by_vertex(dob, M.UV_NAME)
    inside[src[B.attr(dob, M.INSIDE_ATTR)[0].ravel().astype(bool)]] = True
    return uv, inside, rec


@pytest.mark.parametrize("output", ["MESH", "MATERIAL"])
@in_blender
def test_a_large_decal_previews_while_its_handle_moves_and_is_exact_at_rest_as_the_direct_update(output):
    import bpy
    import numpy as np
    import sc_blender as B

    U = B.ext("addon.ops.update_decals")
    P = B.ext("addon.outputs.decal_preview")
    H = B.ext("addon.outputs.decal_handle")
    limit, rest = U.LIVE_LIMIT, U.RESTING_S
    B.ext("addon.ops.placing").clear_cache()  # the other output's run placed this same decal
    try:
        U.LIVE_LIMIT = 10  # this decal counts as large: preview, then exact at rest
        ob = _sheet(B, "Live", output)
        (e,) = H.handles(ob)
        uv0, in0, rec0 = _uv(B, ob)
        _turn_move_scale(e)  # the depsgraph handler draws the preview
        assert P.state_text(ob, 0).startswith("Preview")
        uv1, _, rec1 = _uv(B, ob)
        np.testing.assert_allclose(rec1["center_xyz"], rec0["center_xyz"])  # not placed yet
        assert not np.allclose(uv1[in0], uv0[in0]), "the preview did not move the decal"
        assert bpy.app.timers.is_registered(U.settle)  # the handler waits for the rest
        bpy.app.timers.unregister(U.settle)
        U.on_undo()  # an undo step back to a preview waits for the rest again
        assert bpy.app.timers.is_registered(U.settle)
        jobs0 = U.stats["exact_jobs"]
        U.RESTING_S = 30.0
        assert U.settle() > 0 and U.stats["exact_jobs"] == jobs0  # not resting yet: still the preview
        assert P.state_text(ob, 0).startswith("Preview")
        U.RESTING_S = 0.0
        placed, writes = B.ext("addon.ops.placing").stats["placed"], U.stats["exact_writes"]
        B.settle_live(U)
        # placed once, in the job; the main thread wrote the job's arrays (no placement of its own)
        assert B.ext("addon.ops.placing").stats["placed"] == placed + 1
        assert U.stats["exact_writes"] == writes + 1
        assert U.stats["exact_jobs"] == jobs0 + 1  # computed off the main thread, then written
        assert P.state_text(ob, 0) == "Exact"
        uv2, in2, rec2 = _uv(B, ob)
        np.testing.assert_allclose(
            rec2["center_xyz"], np.add(rec0["center_xyz"], (0.1, 0.05, 0.0)), atol=1e-6
        )
        np.testing.assert_allclose(rec2["width"], 1.2 * rec0["width"], rtol=1e-6)
        # a flat sheet: the exact decal's UVs are affine in position, which the preview reproduces
        both = in0 & in2
        assert both.sum() > 30
        np.testing.assert_allclose(uv1[both], uv2[both], atol=2e-3)

        # the same move on a second sheet, followed the old way (a small decal: at once, synchronously)
        U.LIVE_LIMIT = limit
        ref = _sheet(B, "Direct", output)
        (f,) = H.handles(ref)
        _turn_move_scale(f)
        uv3, in3, rec3 = _uv(B, ref)
        assert np.array_equal(in3, in2)
        np.testing.assert_allclose(uv3[in3], uv2[in2], atol=1e-7)  # exact results unchanged
        np.testing.assert_allclose(rec3["corner_xyz"], rec2["corner_xyz"], atol=1e-9)
    finally:
        U.LIVE_LIMIT, U.RESTING_S = limit, rest
    assert bpy.context.view_layer.objects.get("Live") is not None


@in_blender
def test_a_save_or_render_while_a_preview_shows_gets_the_exact_decal():
    import os
    import tempfile

    import bpy
    import numpy as np
    import sc_blender as B

    U = B.ext("addon.ops.update_decals")
    P = B.ext("addon.outputs.decal_preview")
    H = B.ext("addon.outputs.decal_handle")
    limit = U.LIVE_LIMIT
    try:
        U.LIVE_LIMIT = 10
        for how in ("save", "render"):
            B.reset_scene()
            ob = _sheet(B, "Live")
            (e,) = H.handles(ob)
            rec0 = _uv(B, ob)[2]
            _turn_move_scale(e)
            assert P.state_text(ob, 0).startswith("Preview")
            if how == "save":  # through Blender's save_pre handler list
                path = os.path.join(tempfile.mkdtemp(), "live.blend")
                assert bpy.ops.wm.save_as_mainfile(filepath=path, copy=True) == {"FINISHED"}
            else:  # render_pre's function, called as Blender calls it
                assert U.on_save_or_render in bpy.app.handlers.render_pre
                U.on_save_or_render(bpy.context.scene)
            assert P.state_text(ob, 0) == "Exact", how
            rec = _uv(B, ob)[2]
            moved = np.add(rec0["center_xyz"], (0.1, 0.05, 0.0))
            np.testing.assert_allclose(rec["center_xyz"], moved, atol=1e-6, err_msg=how)
            assert U.settle() is None  # nothing left for the timer
    finally:
        U.LIVE_LIMIT = limit


@in_blender
def test_the_preview_map_moves_turns_and_scales_uvs_as_the_closed_form():
    import numpy as np
    import sc_blender as B

    P = B.ext("addon.outputs.decal_preview")
    rng = np.random.default_rng(3)
    # a decal 2 x 1 wide whose UVs are u = x / 2 + 0.5, v = y + 0.5 in its tangent plane (the z=0 plane)
    pts = np.c_[rng.uniform(-1, 1, 50), rng.uniform(-0.5, 0.5, 50), np.zeros(50)]
    uv = np.c_[pts[:, 0] / 2 + 0.5, pts[:, 1] + 0.5]
    fit = P.fit_map(pts, uv, np.zeros(3), np.array([1.0, 0, 0]), np.array([0, 1.0, 0]))
    np.testing.assert_allclose(fit[0], [[0.5, 0], [0, 1]], atol=1e-12)
    # the decal turned a quarter turn, moved to (0.3, 0.1), width doubled: the point at the new centre
    # plus the new width axis (0, 1) * half the new width (2) has u = 1 (its right edge), v = 0.5
    got = P.moved_uv(np.array([[0.5 + 0.3 / 2, 0.5 + 2.1]]), fit, np.array([0.3, 0.1]), np.pi / 2, (2.0, 1.0))
    np.testing.assert_allclose(got, [[1.0, 0.5]], atol=1e-12)
