"""Bake Decals on a target with mesh decals (Place Decal's default output): what the bake changes and
gives back (the temporary UV map of the decal's UVs on the target included), Esc and failures, the
baked mesh decals hidden after Replace Material and shown again when the baked materials go, the
refusals, and a target with a Subdivision modifier. The references are snapshots of the user's data
(sc_userdata) and the decal image's texels."""

from sc_harness import in_blender


def _sphere_with_a_mesh_decal(name="Sphere", before=None):
    """A UV sphere with the user's material and a mesh decal; ``before``: a list that gets the snapshot
    of the user's data before the decal was placed."""
    import bpy
    import sc_blender as B
    import test_addon_bake as T
    import test_addon_bake_gltf as G

    ob = B.uv_sphere(32, 16, name=name)
    G._user_material(ob)
    img = G._quad_image("Quads0", G.QUADS[0])
    B.activate(ob)
    if before is not None:
        before.append(T._snapshot_ignoring_bake())
    assert bpy.ops.mesh.surface_coords_place_decal(
        use_cursor=False, location=(0, 0, 1.2), width=0.7, height=0.7, image_name=img.name
    ) == {"FINISHED"}
    return ob, G.mesh_decal_object(ob, 0)


def _uv_state(ob):
    me = ob.data
    return (
        [u.name for u in me.uv_layers],
        me.uv_layers.active.name,
        [u.name for u in me.uv_layers if u.active_render],
    )


def _state(ob, decal):
    import test_addon_bake as T

    return T._scene_state(), _uv_state(ob), (decal.hide_get(), decal.hide_render)


@in_blender
def test_a_mesh_decal_bake_gives_back_what_it_changed_and_leaves_no_uv_map_behind():
    import bpy
    import sc_userdata as U
    import test_addon_bake as T

    ob, decal = _sphere_with_a_mesh_decal()
    assert decal.data.materials[0] is not None and "SurfaceDecal" not in ob.data.uv_layers
    uvs = ob.data.uv_layers
    uvs.new(name="Second")
    uvs.new(name="Third")
    uvs.active = uvs["Second"]  # neither the first nor the last: where Blender's fallback would land
    state, before = _state(ob, decal), T._snapshot_ignoring_bake()
    assert bpy.ops.object.surface_coords_bake_decals(resolution=32, samples=1, margin=1) == {"FINISHED"}
    assert _state(ob, decal) == state
    U.assert_same(before, T._snapshot_ignoring_bake())
    assert f"{ob.name} SurfaceBake" in bpy.data.images


@in_blender
def test_a_failed_or_cancelled_mesh_decal_bake_writes_nothing():
    import bpy
    import sc_blender as B
    import sc_userdata as U
    import test_addon_bake as T

    ob, decal = _sphere_with_a_mesh_decal()
    state, before = _state(ob, decal), U.user_data(internal=False)
    Bake = B.ext("addon.outputs.bake").Bake
    real = Bake.end_pass

    def broken(self, i):
        if self.passes[i][1] is not None:  # in a mesh decal's pass, its UVs on the target
            raise RuntimeError("planted failure after Cycles' bake")
        real(self, i)

    Bake.end_pass = broken
    try:
        B.expect_error(
            lambda: bpy.ops.object.surface_coords_bake_decals(
                resolution=32, samples=1, replace_material=True
            ),
            "please report this bug",
        )
    finally:
        Bake.end_pass = real
    assert _state(ob, decal) == state
    U.assert_same(before, U.user_data(internal=False))
    log = T._modal_bake(esc=True)
    assert log["result"] == {"CANCELLED"}
    assert _state(ob, decal) == state
    U.assert_same(before, U.user_data(internal=False))


@in_blender
def test_replace_material_hides_the_baked_mesh_decals_until_the_baked_materials_go():
    import bpy
    import numpy as np
    import sc_userdata as U
    import test_addon_bake as T

    before = []
    ob, decal = _sphere_with_a_mesh_decal(before=before)
    got, text = U.capture_reports(
        lambda: bpy.ops.object.surface_coords_bake_decals(resolution=32, samples=1, replace_material=True)
    )
    assert got == {"FINISHED"}, got
    assert "hidden" in text and decal.name in text and "Visible Objects" in text, text
    assert decal.hide_get() and decal.hide_render and ob.material_slots[0].material.name == "Paint (Baked)"
    # baking again bakes the hidden mesh decal too (it stands in the texture), not only the base colour
    assert bpy.ops.object.surface_coords_bake_decals(resolution=32, samples=1, margin=1) == {"FINISHED"}
    img = bpy.data.images[f"{ob.name} SurfaceBake"]
    px = np.empty(32 * 32 * 4, np.float32)
    img.pixels.foreach_get(px)
    # the decal image's first quadrant, stored sRGB values
    assert (np.abs(px.reshape(-1, 4)[:, :3] - np.array([0.85, 0.20, 0.15])).max(1) < 0.05).sum() > 4
    # a material decal goes over the user's materials again: the bake's stand-ins go, the mesh decal shows
    assert bpy.ops.mesh.surface_coords_place_decal(
        output="MATERIAL", use_cursor=False, location=(1.2, 0, 0), width=0.5, height=0.5
    ) == {"FINISHED"}
    assert not decal.hide_get() and not decal.hide_render
    assert "surface_coords_bake_hidden" not in decal
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    U.assert_same(before[0], T._snapshot_ignoring_bake())


@in_blender
def test_bake_refuses_a_stale_or_hidden_mesh_decal_with_a_message_and_writes_nothing():
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    ob, decal = _sphere_with_a_mesh_decal()
    decal.hide_set(True)  # the user's hiding: nothing left to bake
    before = U.user_data(internal=False)
    B.expect_error(
        lambda: bpy.ops.object.surface_coords_bake_decals(resolution=32), "place a decal", "hidden"
    )
    U.assert_same(before, U.user_data(internal=False))
    decal.hide_set(False)
    co = np.empty(len(ob.data.vertices) * 3, np.float32)
    ob.data.vertices.foreach_get("co", co)
    ob.data.vertices.foreach_set("co", co * 1.01)  # edited since the decal was cut
    ob.data.update()
    before = U.user_data(internal=False)
    B.expect_error(
        lambda: bpy.ops.object.surface_coords_bake_decals(resolution=32), "update decals", decal.name
    )
    U.assert_same(before, U.user_data(internal=False))


@in_blender
def test_a_mesh_decal_alone_bakes_on_a_transparent_background():
    import bpy
    import numpy as np
    import test_addon_bake as T
    import test_addon_bake_gltf as G

    ob, _ = _sphere_with_a_mesh_decal()
    got = bpy.ops.object.surface_coords_bake_decals(
        resolution=128, samples=2, margin=2, background="TRANSPARENT"
    )
    assert got == {"FINISHED"}
    img = bpy.data.images[f"{ob.name} SurfaceBake"]
    uv, lv, lt = T.loop_data(ob, "UVMap")
    duv, inside, has_uv = G.decal_layers(ob, 0, "MESH")
    whole = lt[inside[lv[lt]].all(1)]
    want, away = G.expected_decal(duv[lv[whole]].mean(1), 0)
    px = T.sample_blender(img, uv[whole].mean(1))
    assert away.sum() >= 10
    assert np.abs(px[away, :3] - want[away]).mean() <= T.TOL
    assert np.abs(px[away, 3] - 1.0).max() <= T.TOL, "the decal is not opaque"
    far = lt[~has_uv[lv[lt]].any(1)]
    alpha = T.sample_blender(img, uv[far].mean(1))[:, 3]
    assert len(alpha) > 100 and alpha.max() <= T.TOL, "the background is not transparent"


@in_blender
def test_a_mesh_decal_on_a_subdivided_target_bakes_its_texels_at_the_subdivided_face_points():
    """The target's Subdivision modifier subdivides the bake's UV maps too; at a base face's centre
    (Catmull-Clark's face point: the mean of its corners, in space and in every UV map) the baked
    image shows the decal image at the mean of the face's decal UVs, as without the modifier."""
    import bpy
    import numpy as np
    import sc_blender as B
    import test_addon_bake as T
    import test_addon_bake_gltf as G

    ob = B.uv_sphere(32, 16)
    G._user_material(ob)
    sub = ob.modifiers.new("Subdivision", "SUBSURF")
    sub.levels = sub.render_levels = 1
    img = G._quad_image("Quads0", G.QUADS[0])
    B.activate(ob)
    assert bpy.ops.mesh.surface_coords_place_decal(
        use_cursor=False, location=(0, 0, 1.2), width=0.7, height=0.7, image_name=img.name
    ) == {"FINISHED"}
    decal = G.mesh_decal_object(ob, 0)
    assert any(m.type == "SUBSURF" for m in decal.modifiers), "the mesh decal does not follow the modifier"
    assert bpy.ops.object.surface_coords_bake_decals(resolution=128, samples=2, margin=2) == {"FINISHED"}
    assert [m.name for m in ob.modifiers] == ["Subdivision"] and sub.levels == 1
    baked = bpy.data.images[f"{ob.name} SurfaceBake"]
    uv, lv, _ = T.loop_data(ob, "UVMap")
    duv, inside, _ = G.decal_layers(ob, 0, "MESH")
    me = ob.data
    start, total = np.empty(len(me.polygons), np.int32), np.empty(len(me.polygons), np.int32)
    me.polygons.foreach_get("loop_start", start)
    me.polygons.foreach_get("loop_total", total)
    quads = start[(total == 4)][:, None] + np.arange(4)  # (q, 4) loops of the sphere's quads
    whole = quads[inside[lv[quads]].all(1)]
    want, away = G.expected_decal(duv[lv[whole]].mean(1), 0)
    px = T.sample_blender(baked, uv[whole].mean(1))
    assert away.sum() >= 10
    assert np.abs(px[away, :3] - want[away]).mean() <= T.TOL, np.abs(px[away, :3] - want[away]).mean()


@in_blender
def test_a_mesh_decal_on_an_object_without_materials_bakes_over_blenders_grey():
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U
    import test_addon_bake as T
    import test_addon_bake_gltf as G

    ob = B.uv_sphere(32, 16)
    assert len(ob.material_slots) == 0
    img = G._quad_image("Quads0", G.QUADS[0])
    B.activate(ob)
    assert bpy.ops.mesh.surface_coords_place_decal(
        use_cursor=False, location=(0, 0, 1.2), width=0.7, height=0.7, image_name=img.name
    ) == {"FINISHED"}
    before = T._snapshot_ignoring_bake()
    assert bpy.ops.object.surface_coords_bake_decals(resolution=128, samples=2, margin=2) == {"FINISHED"}
    U.assert_same(before, T._snapshot_ignoring_bake())
    assert len(ob.material_slots) == 0, "the slot the bake needed was left behind"
    baked = bpy.data.images[f"{ob.name} SurfaceBake"]
    uv, lv, lt = T.loop_data(ob, "UVMap")
    duv, inside, has_uv = G.decal_layers(ob, 0, "MESH")
    whole = lt[inside[lv[lt]].all(1)]
    want, away = G.expected_decal(duv[lv[whole]].mean(1), 0)
    px = T.sample_blender(baked, uv[whole].mean(1))
    assert away.sum() >= 10 and np.abs(px[away, :3] - want[away]).mean() <= T.TOL
    far = lt[~has_uv[lv[lt]].any(1)]
    grey = G._srgb(0.8)  # the surface of an object without materials
    got = T.sample_blender(baked, uv[far].mean(1))[:, :3]
    assert len(got) > 100 and np.abs(got - grey).mean() <= T.TOL, np.abs(got - grey).mean()


@in_blender
def test_the_panel_offers_bake_decals_for_an_object_with_only_mesh_decals():
    import sc_blender as B
    from test_addon_interface import Layout

    draw = B.ext("addon.ops.bake").draw_buttons
    ob = B.uv_sphere(16, 8, name="Plain")
    layout = Layout()
    draw(layout, ob)
    assert "object.surface_coords_bake_decals" not in [e[1] for e in layout.log if e[0] == "operator"]
    ob, _ = _sphere_with_a_mesh_decal()
    layout = Layout()
    draw(layout, ob)
    assert "object.surface_coords_bake_decals" in [e[1] for e in layout.log if e[0] == "operator"], layout.log
