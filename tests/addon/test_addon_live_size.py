"""What keeps a live decal handle's UI-thread work small on a large mesh: the geometry kept between
reads while the mesh does not change (checked against a fresh read after every kind of change), the
preview rewriting only the decal's own loops, and the snap done in the background job (a handle
moved off the surface fails at rest and gives the decal its exact UVs back). The handler and the
timer functions are called directly (headless Blender has no event loop)."""

from contextlib import contextmanager

from sc_harness import in_blender


def _same_geometry(a, b):
    import numpy as np

    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.triangles, b.triangles)


@in_blender
def test_the_kept_geometry_is_a_fresh_read_after_every_change():
    import bmesh
    import bpy
    import numpy as np
    import sc_blender as B

    G = B.ext("addon.geometry_cache")
    M = B.ext("addon.meshdata")
    ob = B.grid(12, 12, name="Kept")
    first = G.read(ob)
    assert G.read(ob) is first, "an unchanged mesh is read again"
    _same_geometry(first, M.Geometry(ob))

    me = ob.data
    co = np.empty(len(me.vertices) * 3, np.float32)
    me.vertices.foreach_get("co", co)
    co[3 * 40 + 2] += 0.05  # one vertex moved
    me.vertices.foreach_set("co", co)
    me.update()
    moved = G.read(ob)
    assert moved is not first
    _same_geometry(moved, M.Geometry(ob))

    ob.location.x += 0.5  # the object moved: world positions change
    bpy.context.view_layer.update()
    _same_geometry(G.read(ob), M.Geometry(ob))

    bm = bmesh.new()  # the same vertices, other faces (a quad split into two triangles)
    bm.from_mesh(me)
    bm.faces.ensure_lookup_table()
    bmesh.ops.triangulate(bm, faces=[bm.faces[7]])
    bm.to_mesh(me)
    bm.free()
    _same_geometry(G.read(ob), M.Geometry(ob))

    mod = ob.modifiers.new("Lift", "DISPLACE")  # a shape the mesh arrays do not show: never kept
    mod.strength = 0.2
    bpy.context.view_layer.update()
    _same_geometry(G.read(ob), M.Geometry(ob, bpy.context.evaluated_depsgraph_get()))
    mod.strength = 0.4
    bpy.context.view_layer.update()
    _same_geometry(G.read(ob), M.Geometry(ob, bpy.context.evaluated_depsgraph_get()))


def _large_decal(B, output):
    """A sheet with a decal and its handle, taken as large (previews, exact at rest)."""
    import bpy

    ob = B.grid(40, 40, size=2.0, name="Live")
    bpy.context.view_layer.update()
    assert bpy.ops.mesh.surface_coords_place_decal(
        use_cursor=False, location=(0.05, -0.03, 0.0), width=0.8, height=0.5, handle=True, output=output
    ) == {"FINISHED"}
    return ob


@contextmanager
def _large_live_decal(B, output, **settings):
    """(object, its placement record, its handle) of :func:`_large_decal` with Update Decals' live
    limit lowered so it previews, and Update Decals' ``settings`` (e.g. RESTING_S) set; all given back
    after."""
    U = B.ext("addon.ops.update_decals")
    saved = {k: getattr(U, k) for k in ("LIVE_LIMIT", *settings)}
    B.ext("addon.ops.placing").clear_cache()
    try:
        for k, v in {"LIVE_LIMIT": 10, **settings}.items():
            setattr(U, k, v)
        ob = _large_decal(B, output)
        (e,) = B.ext("addon.outputs.decal_handle").handles(ob)
        yield ob, ob.data["surface_coords_placement"].to_dict(), e
    finally:
        for k, v in saved.items():
            setattr(U, k, v)


def _move(e, by):
    import bpy
    import mathutils
    import numpy as np

    m = np.array(e.matrix_world)
    m[:3, 3] += by
    e.matrix_world = mathutils.Matrix(m.tolist())
    bpy.context.view_layer.update()


def _loops(ob, name):
    import numpy as np

    out = np.empty(len(ob.data.loops) * 2, np.float32)
    ob.data.uv_layers[name].uv.foreach_get("vector", out)
    return out.reshape(-1, 2)


@in_blender
def test_a_preview_rewrites_only_the_decals_loops_and_depends_only_on_the_handle():
    import numpy as np
    import sc_blender as B

    U = B.ext("addon.ops.update_decals")
    P = B.ext("addon.outputs.decal_preview")
    with _large_live_decal(B, "MATERIAL") as (ob, rec, e):
        exact = _loops(ob, rec["uv"])
        lv = B.ext("addon.meshdata").loop_vertices(ob.data)
        has = B.attr(ob, rec["has_uv"])[0].ravel().astype(bool)[lv]
        assert has.any() and (~has).any()
        # an odd value where the decal has no UVs: the preview must leave it exactly as it is
        marked = exact.copy()
        marked[~has] = (0.25, 0.75)
        ob.data.uv_layers[rec["uv"]].uv.foreach_set("vector", marked.ravel())
        P.forget(ob, 0)
        _move(e, (0.04, 0.0, 0.0))
        _move(e, (0.03, 0.02, 0.0))
        twice = _loops(ob, rec["uv"])
        np.testing.assert_array_equal(twice[~has], marked[~has])
        assert not np.allclose(twice[has], exact[has]), "the preview did not move the decal"
        # the same handle place reached in one move, from the exact decal: the same preview
        P.restore(ob, 0, rec)
        np.testing.assert_array_equal(_loops(ob, rec["uv"]), marked)
        e[P.PREVIEW_PROP] = []
        P.show(ob, 0, rec, np.array(e.matrix_world))
        np.testing.assert_allclose(_loops(ob, rec["uv"]), twice, atol=1e-7)
        U.make_exact()


@in_blender
def test_a_large_decal_moved_off_the_surface_fails_at_rest_and_gets_its_exact_uvs_back():
    import bpy
    import numpy as np
    import sc_blender as B

    U = B.ext("addon.ops.update_decals")
    H = B.ext("addon.outputs.decal_handle")
    P = B.ext("addon.outputs.decal_preview")
    with _large_live_decal(B, "MATERIAL", RESTING_S=U.RESTING_S) as (ob, rec0, e):
        exact = _loops(ob, rec0["uv"])
        _move(e, (0.0, 0.0, 30.0))  # far above the sheet: the preview shows, the snap must refuse
        assert P.state_text(ob, 0).startswith("Preview")
        U.RESTING_S = 0.0
        for _ in range(600):
            if U.settle() is None:
                break
            job = U.exact_job()
            if job is not None:
                job.wait(60.0)
        assert "surface" in e[H.ERROR_PROP].lower(), e[H.ERROR_PROP]
        assert P.state_text(ob, 0) == "Exact"
        np.testing.assert_array_equal(_loops(ob, rec0["uv"]), exact)
        rec = ob.data["surface_coords_placement"].to_dict()
        np.testing.assert_allclose(rec["center_xyz"], rec0["center_xyz"], atol=0)
    assert bpy.context.view_layer.objects.get("Live") is not None


@in_blender
def test_a_mesh_decal_keeps_the_shading_of_the_faces_it_is_cut_from():
    """Half the sheet shaded flat, half smooth: each face of the mesh decal is shaded as the face under
    it (read in bulk from the mesh's shading attribute)."""
    import bpy
    import numpy as np
    import sc_blender as B

    M = B.ext("addon.outputs.mesh_decal")
    ob = B.grid(40, 40, size=2.0, name="Shaded")
    me = ob.data
    centres = np.empty(len(me.polygons) * 3)
    me.polygons.foreach_get("center", centres)
    flat = centres.reshape(-1, 3)[:, 0] < 0.0
    me.polygons.foreach_set("use_smooth", ~flat)
    me.update()
    bpy.context.view_layer.update()
    assert bpy.ops.mesh.surface_coords_place_decal(
        use_cursor=False, location=(0.0, 0.0, 0.0), width=0.8, height=0.5, output="MESH"
    ) == {"FINISHED"}
    dm = M.find(ob, 0).data
    got = np.empty(len(dm.polygons), bool)
    dm.polygons.foreach_get("use_smooth", got)
    mid = np.empty(len(dm.polygons) * 3)
    dm.polygons.foreach_get("center", mid)
    want = mid.reshape(-1, 3)[:, 0] >= 0.0
    assert want.any() and (~want).any()
    np.testing.assert_array_equal(got, want)


@in_blender
def test_a_preview_is_drawn_on_the_mesh_the_object_shows_now():
    """The object's mesh replaced by a copy (same decal, same size) after a preview, its UVs outside
    the decal changed: the next preview moves the decal on the mesh the object shows and keeps that
    mesh's own UVs (the exact UVs kept for the old mesh are not written over them)."""
    import numpy as np
    import sc_blender as B

    U = B.ext("addon.ops.update_decals")
    with _large_live_decal(B, "MATERIAL") as (ob, rec, e):
        _move(e, (0.04, 0.0, 0.0))  # a preview: the exact UVs are kept for the next moves
        ob.data = ob.data.copy()
        lv = B.ext("addon.meshdata").loop_vertices(ob.data)
        has = B.attr(ob, rec["has_uv"])[0].ravel().astype(bool)[lv]
        before = _loops(ob, rec["uv"])
        before[~has] = (0.25, 0.75)  # the new mesh's own UVs where the decal is not
        ob.data.uv_layers[rec["uv"]].uv.foreach_set("vector", before.ravel())
        _move(e, (0.03, 0.02, 0.0))
        after = _loops(ob, rec["uv"])
        assert not np.allclose(after[has], before[has]), "the preview did not move the shown decal"
        np.testing.assert_array_equal(after[~has], before[~has])
        U.make_exact()
