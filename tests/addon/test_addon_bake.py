"""Bake Decals and Bake Colors inside Blender: seams, the transparent background, colours and the heat map,
what the bake changes and gives back, and the refusals. The references are the decal image's texels,
the vertex colours encoded to sRGB here, and snapshots of the user's data (sc_userdata)."""

from sc_harness import in_blender

TOL = 2.0 / 255.0


def _image_top(img):
    """(H, W, 4) stored values of a Blender image with row 0 at the top (as glTF and PNG have it)."""
    import numpy as np

    w, h = img.size
    px = np.empty(w * h * 4, np.float32)
    img.pixels.foreach_get(px)
    return px.reshape(h, w, 4)[::-1].astype(np.float64)


def sample_blender(img, uv):
    """Bilinear samples of Blender image ``img`` at Blender UVs ``uv`` (N, 2; v up)."""
    import numpy as np
    import sc_gltf

    return sc_gltf.sample(_image_top(img), np.column_stack([uv[:, 0], 1.0 - uv[:, 1]]))


def loop_data(ob, layer):
    """(loop UVs (L, 2) of UV map ``layer``, loop vertices (L,), loop triangles (T, 3) of loop indices)."""
    import numpy as np

    me = ob.data
    uv = np.empty(len(me.loops) * 2, np.float32)
    me.uv_layers[layer].uv.foreach_get("vector", uv)
    lv = np.empty(len(me.loops), np.int32)
    me.loops.foreach_get("vertex_index", lv)
    me.calc_loop_triangles()
    lt = np.empty(len(me.loop_triangles) * 3, np.int32)
    me.loop_triangles.foreach_get("loops", lt)
    return uv.reshape(-1, 2).astype(np.float64), lv, lt.reshape(-1, 3)


def _sphere_with_decal_on_its_seam(size=0.8):
    """A UV sphere with one decal centred on a vertex of its UV seam (the equator's), and that vertex."""
    import bpy
    import numpy as np
    import sc_blender as B
    import test_addon_bake_gltf as G

    ob = B.uv_sphere(48, 24)
    G._user_material(ob)
    uv, lv, _ = loop_data(ob, "UVMap")
    # the map's one island shrunk into the image: its seam is then inside the image, where a texel
    # just outside the island is one the bake must fill (at the image's border sampling clamps)
    uv = 0.1 + 0.8 * uv
    ob.data.uv_layers["UVMap"].uv.foreach_set("vector", uv.astype(np.float32).ravel())
    V = B.positions(ob)
    spread = np.zeros(len(V))
    np.maximum.at(spread, lv, uv[:, 0])
    low = np.full(len(V), 9.0)
    np.minimum.at(low, lv, uv[:, 0])
    seam = np.flatnonzero((spread - low > 0.5) & (np.abs(V[:, 2]) < 0.3))
    assert len(seam), "the UV sphere has no seam vertex on its equator"
    img = G._quad_image("Quads0", G.QUADS[0])
    B.activate(ob)
    p = V[seam[np.argmin(np.abs(V[seam, 2]))]] * 1.1
    assert bpy.ops.mesh.surface_coords_place_decal(
        output="MATERIAL",
        use_cursor=False,
        location=tuple(p),
        width=size,
        height=size,
        offset=(size / 8, size / 8),  # the seam then runs through a quadrant, away from its borders
        image_name=img.name,
    ) == {"FINISHED"}
    return ob, seam


@in_blender
def test_a_decal_crossing_a_uv_seam_loses_no_texel_on_either_side():
    import bpy
    import numpy as np
    import sc_blender as B
    import test_addon_bake_gltf as G

    ob, seam = _sphere_with_decal_on_its_seam()
    assert bpy.ops.object.surface_coords_bake_decals(resolution=256, samples=2, margin=4) == {"FINISHED"}
    img = bpy.data.images[f"{ob.name} SurfaceBake"]
    uv, lv, lt = loop_data(ob, "UVMap")
    duv = B.uv_by_vertex(ob, "SurfaceDecal")
    inside = B.attr(ob, "surface_coord_decal_inside")[0].ravel().astype(bool)
    whole = inside[lv[lt]].all(1)
    on_seam = np.isin(lv[lt], seam).any(1)
    tris = lt[whole & on_seam]
    # both sides of the seam: triangles with u near 0 and near 1
    us = uv[tris].mean(1)[:, 0]
    assert (us < 0.2).any() and (us > 0.8).any(), "the decal does not cross the seam"
    # corners included: a vertex on the seam lies on the island's border, where bilinear sampling
    # reads the margin's texels too
    W = np.array(
        [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1 / 3, 1 / 3, 1 / 3), (0.7, 0.15, 0.15), (0.15, 0.7, 0.15)]
    )
    pts_uv = np.einsum("sk,tkd->tsd", W, uv[tris]).reshape(-1, 2)
    pts_duv = np.einsum("sk,tkd->tsd", W, duv[lv[tris]]).reshape(-1, 2)
    want, away = G.expected_decal(pts_duv, 0)
    got = sample_blender(img, pts_uv)[:, :3]
    assert away.sum() >= 30
    err = np.abs(got[away] - want[away])
    assert err.mean() <= TOL, f"texels lost at the seam: MAE {err.mean() * 255:.2f}/255"
    assert err.max() <= 8 / 255, f"a texel at the seam is off by {err.max() * 255:.1f}/255"
    # just outside the island, on both sides of the seam, the margin carries the decal on: what a
    # mipmap or a bilinear lookup of a texel on the border reads
    loops = np.flatnonzero(np.isin(lv, seam) & inside[lv])
    out_uv = uv[loops] + np.column_stack(
        [np.where(uv[loops, 0] < 0.5, -2.0, 2.0) / 256, np.zeros(len(loops))]
    )
    want, away = G.expected_decal(duv[lv[loops]], 0)
    assert (away & (uv[loops, 0] < 0.5)).sum() >= 2 and (away & (uv[loops, 0] > 0.5)).sum() >= 2
    err = np.abs(sample_blender(img, out_uv)[:, :3][away] - want[away])
    assert err.max() <= 8 / 255, f"the margin past the seam misses the decal by {err.max() * 255:.1f}/255"


@in_blender
def test_decals_alone_bake_on_a_transparent_background():
    import bpy
    import numpy as np
    import sc_blender as B
    import test_addon_bake_gltf as G

    ob, _ = _sphere_with_decal_on_its_seam()
    got = bpy.ops.object.surface_coords_bake_decals(
        resolution=128, samples=2, margin=2, background="TRANSPARENT", replace_material=True
    )
    assert got == {"FINISHED"}
    img = bpy.data.images[f"{ob.name} SurfaceBake"]
    uv, lv, lt = loop_data(ob, "UVMap")
    duv = B.uv_by_vertex(ob, "SurfaceDecal")
    inside = B.attr(ob, "surface_coord_decal_inside")[0].ravel().astype(bool)
    has_uv = B.attr(ob, "surface_coord_decal_uv")[0].ravel().astype(bool)
    whole = lt[inside[lv[lt]].all(1)]
    c = uv[whole].mean(1)
    want, away = G.expected_decal(duv[lv[whole]].mean(1), 0)
    px = sample_blender(img, c)
    assert np.abs(px[away, :3] - want[away]).mean() <= TOL
    assert np.abs(px[away, 3] - 1.0).max() <= TOL, "the decal is not opaque"
    far = lt[~has_uv[lv[lt]].any(1)]
    alpha = sample_blender(img, uv[far].mean(1))[:, 3]
    assert len(alpha) > 100 and alpha.max() <= TOL, "the background is not transparent"
    mat = ob.material_slots[0].material
    assert mat.name == "Paint (Baked)"
    bsdf = next(n for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled")
    assert bsdf.inputs["Alpha"].is_linked


@in_blender
def test_bake_colors_writes_the_interpolated_vertex_colours_in_srgb():
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    ob = B.grid(12, 12)
    B.edit_select(ob, U.quad(ob))
    assert bpy.ops.mesh.surface_coords_colors() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    assert bpy.ops.object.surface_coords_bake_colors(resolution=128, samples=1, margin=2) == {"FINISHED"}
    img = bpy.data.images[f"{ob.name} SurfaceColors SurfaceBake"]
    cols = B.attr(ob, "SurfaceColors")[0].reshape(-1, 4)[:, :3]
    uv, lv, lt = loop_data(ob, "UVMap")
    W = np.array([(1 / 3, 1 / 3, 1 / 3), (0.6, 0.2, 0.2), (0.2, 0.6, 0.2), (0.2, 0.2, 0.6)])
    pts = np.einsum("sk,tkd->tsd", W, uv[lt]).reshape(-1, 2)
    lin = np.einsum("sk,tkd->tsd", W, cols[lv[lt]]).reshape(-1, 3)  # colour attributes are linear
    want = np.where(lin <= 0.0031308, 12.92 * lin, 1.055 * np.clip(lin, 0, 1) ** (1 / 2.4) - 0.055)
    got = sample_blender(img, pts)[:, :3]
    # a texel mixes the linear colours of its footprint: compare where the colour field is smooth
    err = np.abs(got - want)
    assert np.median(err) <= TOL and err.mean() <= 2 * TOL, f"MAE {err.mean() * 255:.2f}/255"


@in_blender
def test_bake_colors_bakes_the_heat_map_and_leaves_it_shown():
    import bpy
    import sc_blender as B
    import sc_userdata as U

    ob = B.grid(12, 12)
    B.edit_select(ob, U.quad(ob))
    assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}
    assert bpy.ops.mesh.surface_coords_show(index=0) == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    shown = [(s.link, s.material.name) for s in ob.material_slots]
    got = bpy.ops.object.surface_coords_bake_colors(source="HEAT_MAP", resolution=64, samples=1, margin=1)
    assert got == {"FINISHED"}
    img = bpy.data.images[f"{ob.name} HeatMap SurfaceBake"]
    px = _image_top(img)[..., :3]
    assert px.std(axis=(0, 1)).max() > 0.05, "the heat map baked to one flat colour"
    assert [(s.link, s.material.name) for s in ob.material_slots] == shown


def _snapshot_ignoring_bake():
    import sc_userdata as U

    return U.user_data(
        ignore=lambda kind, name: kind == "image" and name.endswith("SurfaceBake"), internal=False
    )


def _scene_state():
    import bpy

    sc = bpy.context.scene
    return (
        sc.render.engine,
        sc.cycles.samples,
        sc.render.bake.margin,
        sc.render.bake.margin_type,
        sorted(o.name for o in bpy.context.selected_objects),
        bpy.context.view_layer.objects.active.name,
    )


def _two_objects_with_a_decal():
    import bpy
    import sc_blender as B

    other = B.grid(4, 4, name="Other")
    ob, _ = _sphere_with_decal_on_its_seam()
    sc = bpy.context.scene
    sc.render.engine = "BLENDER_WORKBENCH"
    sc.cycles.samples = 77
    sc.render.bake.margin = 3
    sc.render.bake.margin_type = "ADJACENT_FACES"
    other.select_set(True)  # two selected, the sphere active
    return ob, other


@in_blender
def test_bake_gives_back_what_it_changed_and_touches_no_user_data():
    import bpy
    import sc_userdata as U

    ob, _ = _two_objects_with_a_decal()
    state, before = _scene_state(), _snapshot_ignoring_bake()
    assert bpy.ops.object.surface_coords_bake_decals(resolution=64, samples=1, margin=2) == {"FINISHED"}
    assert _scene_state() == state
    U.assert_same(before, _snapshot_ignoring_bake())
    assert f"{ob.name} SurfaceBake" in bpy.data.images
    # again: our image is baked again, not a second one
    assert bpy.ops.object.surface_coords_bake_decals(resolution=32, samples=1, margin=2) == {"FINISHED"}
    assert [i.name for i in bpy.data.images if "SurfaceBake" in i.name] == [f"{ob.name} SurfaceBake"]
    assert tuple(bpy.data.images[f"{ob.name} SurfaceBake"].size) == (32, 32)


@in_blender
def test_a_failed_bake_gives_back_everything_and_writes_nothing():
    import bpy
    import sc_blender as B
    import sc_userdata as U

    _two_objects_with_a_decal()
    state, before = _scene_state(), U.user_data(internal=False)
    Bake = B.ext("addon.outputs.bake").Bake
    real = Bake.end_pass

    def broken(self, i):
        raise RuntimeError("planted failure after Cycles' bake")

    Bake.end_pass = broken
    try:
        B.expect_error(
            lambda: bpy.ops.object.surface_coords_bake_decals(
                resolution=64, samples=1, replace_material=True
            ),
            "please report this bug",
        )
    finally:
        Bake.end_pass = real
    assert _scene_state() == state
    U.assert_same(before, U.user_data(internal=False))
    # on a mesh without a UV map of its own, the SurfaceBake map made for the bake goes again
    bare = B.uv_sphere(16, 8, name="Bare")
    bare.data.uv_layers.remove(bare.data.uv_layers["UVMap"])
    img = bpy.data.images["Quads0"]
    assert bpy.ops.mesh.surface_coords_place_decal(
        output="MATERIAL", use_cursor=False, location=(0, 0, 1.1), width=0.6, height=0.6, image_name=img.name
    ) == {"FINISHED"}
    before = U.user_data(internal=False)
    Bake.end_pass = broken
    try:
        B.expect_error(lambda: bpy.ops.object.surface_coords_bake_decals(resolution=32, samples=1), "report")
    finally:
        Bake.end_pass = real
    U.assert_same(before, U.user_data(internal=False))
    assert "SurfaceBake" not in bare.data.uv_layers


@in_blender
def test_clear_after_a_bake_gives_the_users_materials_back():
    import bpy
    import sc_blender as B
    import sc_userdata as U
    import test_addon_bake_gltf as G

    ob = B.shared_mesh("spot.obj")
    G._user_material(ob)
    img = G._quad_image("Quads0", G.QUADS[0])
    before = _snapshot_ignoring_bake()
    B.activate(ob)
    assert bpy.ops.mesh.surface_coords_place_decal(
        output="MATERIAL",
        use_cursor=False,
        location=(0.55, 0.1, 0.25),
        width=0.2,
        height=0.2,
        image_name=img.name,
    ) == {"FINISHED"}
    got = bpy.ops.object.surface_coords_bake_decals(resolution=64, samples=1, margin=2, replace_material=True)
    assert got == {"FINISHED"}
    assert ob.material_slots[0].material.name == "Paint (Baked)"
    assert "SurfaceBake" in ob.data.uv_layers  # spot has no UV map of its own
    # baking again bakes the decals (the copies the baked material stands in for), not the bake
    assert bpy.ops.object.surface_coords_bake_decals(resolution=64, samples=1, margin=2) == {"FINISHED"}
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    U.assert_same(before, _snapshot_ignoring_bake())


@in_blender
def test_bake_refuses_bad_input_with_a_message_and_writes_nothing():
    import bpy
    import sc_blender as B
    import sc_userdata as U

    plain = B.uv_sphere(16, 8, name="Plain")
    before = U.user_data(internal=False)
    B.expect_error(lambda: bpy.ops.object.surface_coords_bake_decals(resolution=64), "place a decal", "Plain")
    B.expect_error(lambda: bpy.ops.object.surface_coords_bake_colors(resolution=64), "run colors first")
    B.expect_error(
        lambda: bpy.ops.object.surface_coords_bake_colors(source="HEAT_MAP", resolution=64),
        "show a coordinate",
    )
    U.assert_same(before, U.user_data(internal=False))
    ob, _ = _sphere_with_decal_on_its_seam()
    before = U.user_data(internal=False)
    for res in (0, 100000, -3):
        B.expect_error(
            lambda r=res: bpy.ops.object.surface_coords_bake_decals(resolution=r), "resolution", "16384"
        )
    B.expect_error(lambda: bpy.ops.object.surface_coords_bake_decals(margin=-1), "margin")
    B.expect_error(lambda: bpy.ops.object.surface_coords_bake_decals(samples=0), "samples")
    B.expect_error(
        lambda: bpy.ops.object.surface_coords_bake_decals(resolution=64, uv_map="Nope"), "uv_map", "'UVMap'"
    )
    # a decal's own UV map covers only the decal: it cannot carry a bake
    B.expect_error(
        lambda: bpy.ops.object.surface_coords_bake_decals(resolution=64, uv_map="SurfaceDecal"),
        "pick another uv_map",
    )
    U.assert_same(before, U.user_data(internal=False))
    me = bpy.data.meshes.new("Points")
    me.vertices.add(3)
    verts = bpy.data.objects.new("Points", me)
    bpy.context.scene.collection.objects.link(verts)
    B.activate(verts)
    before = U.user_data(internal=False)
    B.expect_error(lambda: bpy.ops.object.surface_coords_bake_decals(resolution=64), "no faces", "Points")
    U.assert_same(before, U.user_data(internal=False))
    assert plain.name and verts.name


@in_blender
def test_an_overlapping_uv_map_gets_a_new_smart_uv_map_and_the_report_says_so():
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    ob, _ = _sphere_with_decal_on_its_seam()
    me = ob.data
    uv = np.empty(len(me.loops) * 2, np.float32)
    me.uv_layers["UVMap"].uv.foreach_get("vector", uv)
    uv = uv.reshape(-1, 2)
    uv[:, 0] = 0.5 + np.abs(uv[:, 0] - 0.5)  # mirrored: the left half lies on the right
    me.uv_layers["UVMap"].uv.foreach_set("vector", uv.ravel())
    res, text = U.capture_reports(
        lambda: bpy.ops.object.surface_coords_bake_decals(resolution=64, samples=1, margin=2)
    )
    assert res == {"FINISHED"}, res
    assert "overlap" in text and "SurfaceBake" in text and "Smart UV Project" in text, text
    assert "SurfaceBake" in me.uv_layers
    assert me.uv_layers.active.name == "SurfaceDecal"  # the active map stays
    B.expect_error(
        lambda: bpy.ops.object.surface_coords_bake_decals(resolution=64, uv_map="UVMap"), "overlap"
    )


def _modal_bake(esc):
    """Run Bake Decals as it runs with a window (its modal handler fed fake events; Blender's bake job,
    which needs a window, replaced by the same bake run synchronously); returns the operator's log."""
    import bpy
    import sc_blender as B
    from test_addon_modal import _WindowContext

    ops = B.ext("addon.ops.base")
    base = B.ext("addon.ops.bake").OBJECT_OT_surface_coords_bake_decals

    class Event:
        def __init__(self, type, value="PRESS"):
            self.type, self.value = type, value

    def execute(self, context):
        log = type(self).log
        ctx = _WindowContext(context, log.setdefault("ui", []))
        log["first"] = self.invoke(ctx, Event("NONE"))
        log["navigation"] = self.modal(ctx, Event("MOUSEMOVE"))
        log["key"] = self.modal(ctx, Event("X"))  # held back: the scene must not change under the bake
        if esc:
            log["esc"] = self.modal(ctx, Event("ESC"))
        log["result"] = self.modal(ctx, Event("TIMER"))
        return log["result"]

    def launch(self, context):
        self._events = set()
        self._job_bake.start_pass(self._pass)
        assert bpy.ops.object.bake(**self._job_bake.bake_args()) == {"FINISHED"}
        self._events.add("complete")

    ns = {k: v for k, v in base.__dict__.items() if k not in ("bl_rna", "__dict__", "__weakref__", "poll")}
    ns.update(bl_idname="object.surface_coords_bake_modal_test", execute=execute, _launch=launch, log={})
    cls = type("OBJECT_OT_surface_coords_bake_modal_test", base.__bases__, ns)
    bpy.utils.register_class(cls)
    real = ops.has_window
    ops.has_window = lambda context: isinstance(context, _WindowContext) or real(context)
    try:
        bpy.ops.object.surface_coords_bake_modal_test(
            resolution=32, samples=1, margin=1, replace_material=True
        )
    finally:
        ops.has_window = real
        bpy.utils.unregister_class(cls)
    return cls.log


@in_blender
def test_esc_during_the_bake_cancels_it_gives_everything_back_and_writes_nothing():
    import bpy
    import sc_userdata as U

    ob, _ = _two_objects_with_a_decal()
    state, before = _scene_state(), U.user_data(internal=False)
    log = _modal_bake(esc=True)
    assert log["first"] == {"RUNNING_MODAL"}
    assert log["navigation"] == {"PASS_THROUGH"} and log["esc"] == {"PASS_THROUGH"}  # on to Blender's job
    assert log["key"] == {"RUNNING_MODAL"}
    assert log["result"] == {"CANCELLED"}
    assert _scene_state() == state
    U.assert_same(before, U.user_data(internal=False))
    calls = [c[0] for c in log["ui"]]
    assert "event_timer_add" in calls and "event_timer_remove" in calls and "modal_handler_add" in calls
    assert ("status_text_set", (None,), {}) in log["ui"], "the status bar text was not given back"
    assert not bpy.app.handlers.object_bake_complete and not bpy.app.handlers.object_bake_cancel


@in_blender
def test_the_modal_bake_without_esc_finishes_like_the_synchronous_one():
    import bpy

    ob, _ = _two_objects_with_a_decal()
    state = _scene_state()
    log = _modal_bake(esc=False)
    assert log["first"] == {"RUNNING_MODAL"} and log["result"] == {"FINISHED"}
    assert _scene_state() == state
    assert ob.material_slots[0].material.name == "Paint (Baked)"
    assert tuple(bpy.data.images[f"{ob.name} SurfaceBake"].size) == (32, 32)


def _edit_flags(ob):
    """Edit Mode's selection and hidden state of every vertex, edge and face (bmesh)."""
    import bmesh

    bm = bmesh.from_edit_mesh(ob.data)
    return [[(e.select, e.hide) for e in seq] for seq in (bm.verts, bm.edges, bm.faces)]


@in_blender
def test_smart_uv_from_edit_mode_keeps_the_selection_hidden_faces_and_mode():
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    ob = B.uv_sphere(24, 12, name="Bare")
    ob.data.uv_layers.remove(ob.data.uv_layers["UVMap"])
    img = bpy.data.images.new("Quads0", 8, 8)
    assert bpy.ops.mesh.surface_coords_place_decal(
        output="MATERIAL", use_cursor=False, location=(0, 0, 1.1), width=0.6, height=0.6, image_name=img.name
    ) == {"FINISHED"}
    B.edit_select(ob, [3, 4, 5, 40])
    bpy.ops.object.mode_set(mode="OBJECT")
    hide = np.zeros(len(ob.data.polygons), bool)
    hide[[0, 7, 30]] = True
    ob.data.polygons.foreach_set("hide", hide)
    bpy.ops.object.mode_set(mode="EDIT")
    flags = _edit_flags(ob)
    assert any(s for s, _ in flags[0]) and any(h for _, h in flags[2])

    def ours(kind, name):
        return (
            (kind == "attribute" and "SurfaceBake" in name)
            or (kind == "prop" and name == "surface_coords_owned")
            or (kind == "image" and name.endswith("SurfaceBake"))
        )

    before = U.user_data(ignore=ours)
    assert bpy.ops.object.surface_coords_bake_decals(resolution=32, samples=1, margin=1) == {"FINISHED"}
    assert bpy.context.mode == "EDIT_MESH"
    assert _edit_flags(ob) == flags, "the selection or the hidden faces changed"
    U.assert_same(before, U.user_data(ignore=ours))
    assert "SurfaceBake" in ob.data.uv_layers
