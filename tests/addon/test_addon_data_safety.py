"""Blender data safety: one regression test per defect, through bpy.ops."""

from sc_harness import in_blender


def _computed_quad(n=12):
    import bpy
    import sc_blender as B
    import sc_userdata as U

    ob = B.grid(n, n)
    c = U.quad(ob)
    B.edit_select(ob, c)
    assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    return ob, c


def _weights(B, ob, n):
    import numpy as np

    return np.stack([B.attr(ob, f"surface_coord_{i}")[0].ravel() for i in range(n)], 1)


@in_blender
def test_colors_refuse_our_reserved_names_as_output():
    """Item 11: output='surface_coord_0' used to overwrite coordinate 0."""
    import bpy
    import numpy as np
    import sc_blender as B

    ob, c = _computed_quad()
    before = _weights(B, ob, 4).copy()
    for name in (
        "surface_coord_0",
        "surface_coord_inside",
        "surface_coord_corner",
        "SurfaceCoordPreview",
        "surface_corr_point",
        "SurfaceDecal",
        "surface_coord_9",
    ):
        B.expect_error(lambda name=name: bpy.ops.mesh.surface_coords_colors(output=name), "reserved")
    assert np.array_equal(_weights(B, ob, 4), before)


@in_blender
def test_edited_coordinate_attributes_are_detected_and_not_used():
    """Item 11: the stored state must notice that its attributes were changed."""
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    polygon_state = B.ext("addon.ui.polygon_state")
    ob, c = _computed_quad()
    assert polygon_state.status(ob).state == "current"
    a = ob.data.attributes["surface_coord_0"]
    bad = np.linspace(-93, 107, len(ob.data.vertices)).astype(np.float32)
    a.data.foreach_set("value", bad)
    assert polygon_state.status(ob).state == "stale_attributes"
    assert bpy.ops.mesh.surface_coords_colors() == {"FINISHED"}
    ref = core.surface_coordinates(B.positions(ob, True), B.triangles(ob), c)
    got = _weights(B, ob, 4)[ref.vertices]
    assert np.allclose(got, ref.weights, atol=1e-6), "colors used (or kept) the corrupted coordinates"
    cols = B.attr(ob, "SurfaceColors")[0]
    assert np.allclose(cols[ref.vertices], core.interpolate(ref.weights, cols[c]), atol=1e-5)
    assert polygon_state.status(ob).state == "current"


@in_blender
def test_compute_refuses_to_replace_a_users_attribute_with_our_name():
    """Item 12: a user's FACE FLOAT_VECTOR 'surface_coord_0' used to be deleted and replaced."""
    import bpy
    import numpy as np
    import sc_blender as B

    ob = B.grid(10, 10)
    a = ob.data.attributes.new("surface_coord_0", "FLOAT_VECTOR", "FACE")
    vals = np.random.default_rng(0).random(3 * len(ob.data.polygons)).astype(np.float32)
    a.data.foreach_set("vector", vals)
    import sc_userdata as U

    B.edit_select(ob, U.quad(ob))
    msg = B.expect_error(
        bpy.ops.mesh.surface_coords_compute,
        "rename your attribute 'surface_coord_0'",
        "object data > attributes",
    )
    bpy.ops.object.mode_set(mode="OBJECT")
    a = ob.data.attributes["surface_coord_0"]
    assert (a.domain, a.data_type) == ("FACE", "FLOAT_VECTOR")
    got = np.empty(len(vals), np.float32)
    a.data.foreach_get("vector", got)
    assert np.array_equal(got, vals)
    assert "surface_coord_inside" not in ob.data.attributes, msg
    # Clear leaves it alone too
    bpy.ops.mesh.surface_coords_clear()
    assert "surface_coord_0" in ob.data.attributes


@in_blender
def test_clear_restores_exactly_what_was_there():
    """Item 13: empty slot, orphan 'SurfaceCoords Sides' / 'SurfaceDecal Grid', changed active UV map."""
    import bpy
    import sc_blender as B
    import sc_userdata as U

    ob = B.grid(12, 12)
    ob.data.uv_layers.new(name="UVMap")
    ob.data.uv_layers.new(name="Second")
    ob.data.uv_layers.active = ob.data.uv_layers["Second"]
    before = U.user_data(internal=False)
    B.edit_select(ob, U.quad(ob))
    assert bpy.ops.mesh.surface_coords_decal() == {"FINISHED"}
    assert bpy.ops.mesh.surface_coords_show(index=1) == {"FINISHED"}
    assert bpy.ops.mesh.surface_coords_colors() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    assert ob.data.uv_layers.active.name == "SurfaceDecal"
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    assert "SurfaceCoords Sides" not in bpy.data.materials
    assert "SurfaceDecal Grid" not in bpy.data.images
    assert len(ob.material_slots) == 0
    U.assert_same(before, U.user_data(internal=False))


@in_blender
def test_decal_on_a_linked_duplicate_leaves_the_other_object_as_it_was_after_clear():
    """Item 13: a decal on one linked duplicate added an empty slot to the other one for good."""
    import bpy
    import sc_blender as B
    import sc_userdata as U

    a = B.grid(10, 10, name="A")
    b = bpy.data.objects.new("B", a.data)
    bpy.context.scene.collection.objects.link(b)
    B.activate(a)
    before = U.user_data(internal=False)
    B.edit_select(a, U.quad(a))
    res, text = U.capture_reports(bpy.ops.mesh.surface_coords_decal)
    assert res == {"FINISHED"}, text
    assert "'B' share the mesh" in text, text
    bpy.ops.object.mode_set(mode="OBJECT")
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    assert len(b.material_slots) == 0
    U.assert_same(before, U.user_data(internal=False))


@in_blender
def test_clear_on_one_linked_duplicate_keeps_the_decal_of_the_other():
    """Item 16: decals on objects sharing a mesh leave each other intact (Clear included)."""
    import bpy
    import sc_blender as B
    import sc_userdata as U

    a = B.grid(10, 10, name="A")
    a.data.materials.append(bpy.data.materials.new("Skin"))
    b = bpy.data.objects.new("B", a.data)
    bpy.context.scene.collection.objects.link(b)
    before = U.user_data(internal=False)
    for ob in (a, b):
        B.edit_select(ob, U.quad(a))
        assert bpy.ops.mesh.surface_coords_decal() == {"FINISHED"}
        bpy.ops.object.mode_set(mode="OBJECT")
    mat_b = b.material_slots[0].material
    B.activate(a)
    res, text = U.capture_reports(bpy.ops.mesh.surface_coords_clear)
    assert "mesh data kept: 'B' share" in text, text
    assert b.material_slots[0].material == mat_b and "SurfaceDecal" in a.data.uv_layers
    assert a.material_slots[0].material.name == "Skin" and a.material_slots[0].link == "DATA"
    B.activate(b)
    bpy.ops.mesh.surface_coords_clear()
    B.activate(a)
    U.assert_same(before, U.user_data(internal=False))


@in_blender
def test_decal_refuses_a_file_that_is_not_an_image():
    """Item 14: a text file used to give FINISHED and a broken 0x0 image."""
    import os
    import tempfile

    import bpy
    import sc_blender as B
    import sc_userdata as U

    path = os.path.join(tempfile.mkdtemp(), "readme.png")
    with open(path, "w") as fh:
        fh.write("this is text\n")
    ob = B.grid(10, 10)
    B.edit_select(ob, U.quad(ob))
    B.expect_error(
        lambda: bpy.ops.mesh.surface_coords_decal(image_path=path),
        "not an image",
        "use a png, jpeg or exr file",
    )
    assert len(bpy.data.images) == 0
    bpy.ops.object.mode_set(mode="OBJECT")
    assert "SurfaceDecal" not in ob.data.uv_layers and len(ob.material_slots) == 0


@in_blender
def test_redo_of_decal_and_colors_reuses_the_coordinates():
    """Item 15: the redo panel (undo + run again with a new rotation) must not recompute.

    Headless bpy cannot run undo, so the state undo restores (the mesh as before the operator: none of our
    data) is made by Clear, then the operator runs again with another rotation, as the redo panel does.
    """
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    coords = B.ext("addon.coords")
    core_mod = coords.core
    calls = []
    real = core_mod.surface_coordinates

    def counting(*a, **k):
        calls.append(1)
        return real(*a, **k)

    ob = B.grid(14, 14)
    c = U.quad(ob)
    core_mod.surface_coordinates = counting
    try:
        B.edit_select(ob, c)
        assert bpy.ops.mesh.surface_coords_decal(rotation=0.0) == {"FINISHED"}
        assert len(calls) == 1
        for rot in (0.3, 0.6):
            bpy.ops.mesh.surface_coords_clear()  # what undo restores: the mesh before the decal
            B.edit_select(ob, c)
            assert bpy.ops.mesh.surface_coords_decal(rotation=rot) == {"FINISHED"}
        bpy.ops.mesh.surface_coords_clear()
        B.edit_select(ob, c)
        assert bpy.ops.mesh.surface_coords_colors() == {"FINISHED"}
        assert len(calls) == 1, f"the redo recomputed the coordinates {len(calls) - 1} times"
        # a changed mesh is not served from the cache
        bpy.ops.object.mode_set(mode="OBJECT")
        ob.data.vertices[B.nearest_vertex(ob, (0, 0, 0))].co.z += 0.05
        B.edit_select(ob, c)
        assert bpy.ops.mesh.surface_coords_decal(rotation=0.1) == {"FINISHED"}
        assert len(calls) == 2
    finally:
        core_mod.surface_coordinates = real
    bpy.ops.object.mode_set(mode="OBJECT")
    ref = real(B.positions(ob, True), B.triangles(ob), c)
    assert np.allclose(_weights(B, ob, 4)[ref.vertices], ref.weights, atol=1e-6)


@in_blender
def test_decals_on_objects_sharing_a_material_leave_each_other_intact():
    """Item 16: a decal on B deleted A's decal material (A's slot became None)."""
    import bpy
    import sc_blender as B
    import sc_userdata as U

    skin = bpy.data.materials.new("Skin")
    a = B.grid(10, 10, name="A")
    b = B.grid(10, 10, name="B")
    b.location = (3, 0, 0)
    for ob in (a, b):
        ob.data.materials.append(skin)
    B.edit_select(a, U.quad(a))
    bpy.ops.mesh.surface_coords_decal()
    bpy.ops.object.mode_set(mode="OBJECT")
    mat_a = a.material_slots[0].material
    assert mat_a is not None and mat_a.get("surface_coords_decal")
    B.edit_select(b, U.quad(b))
    bpy.ops.mesh.surface_coords_decal()
    bpy.ops.object.mode_set(mode="OBJECT")
    assert a.material_slots[0].material == mat_a, "B's decal replaced A's decal material"
    assert b.material_slots[0].material not in (None, mat_a)
    B.activate(b)
    bpy.ops.mesh.surface_coords_clear()
    assert a.material_slots[0].material == mat_a
    assert b.material_slots[0].material == skin and b.material_slots[0].link == "DATA"
    assert skin.users == 2  # both meshes keep it (A shows its decal copy through its object slot)


@in_blender
def test_show_switches_only_the_view_it_runs_in_only_when_asked_and_clear_restores_it():
    """Item 17: Show used to switch every 3D view of the screen to Solid + Attribute, by default."""
    import bpy

    win = bpy.context.window_manager.windows[0]
    screen = win.screen
    other = next(a for a in screen.areas if a.type != "VIEW_3D" and a.type != "PROPERTIES")
    other.type = "VIEW_3D"  # two 3D views in the screen
    views = [a for a in screen.areas if a.type == "VIEW_3D"]
    assert len(views) >= 2
    for a in views:
        a.spaces.active.shading.type = "MATERIAL"
        a.spaces.active.shading.color_type = "OBJECT"
    ob, c = _computed_quad()
    assert bpy.ops.mesh.surface_coords_show(index=0) == {"FINISHED"}
    assert all(
        (a.spaces.active.shading.type, a.spaces.active.shading.color_type) == ("MATERIAL", "OBJECT")
        for a in views
    ), "Show switched a viewport without being asked"
    here = views[0]
    region = next(r for r in here.regions if r.type == "WINDOW")
    with bpy.context.temp_override(window=win, area=here, region=region):
        assert bpy.ops.mesh.surface_coords_show(index=1, switch_viewport=True, use_material=False) == {
            "FINISHED"
        }
    sh = here.spaces.active.shading
    assert (sh.type, sh.color_type) == ("SOLID", "VERTEX")
    for a in views[1:]:
        assert (a.spaces.active.shading.type, a.spaces.active.shading.color_type) == ("MATERIAL", "OBJECT")
    bpy.ops.mesh.surface_coords_clear()
    assert (sh.type, sh.color_type) == ("MATERIAL", "OBJECT"), "Clear did not put the shading back"


@in_blender
def test_show_through_the_heat_map_material_switches_to_material_preview_and_clear_restores_solid():
    """With its heat map material (the default), Visualize Coordinate shows through Material Preview,
    as Blender's own tools show materials, and leaves the view's Solid color type alone."""
    import bpy

    win = bpy.context.window_manager.windows[0]
    here = next(a for a in win.screen.areas if a.type == "VIEW_3D")
    sh = here.spaces.active.shading
    sh.type, sh.color_type = "SOLID", "OBJECT"
    ob, c = _computed_quad()
    region = next(r for r in here.regions if r.type == "WINDOW")
    with bpy.context.temp_override(window=win, area=here, region=region):
        assert bpy.ops.mesh.surface_coords_show(index=0, switch_viewport=True) == {"FINISHED"}
    assert (sh.type, sh.color_type) == ("MATERIAL", "OBJECT")
    with bpy.context.temp_override(window=win, area=here, region=region):
        assert bpy.ops.mesh.surface_coords_show(index=1, switch_viewport=True) == {"FINISHED"}
    bpy.ops.mesh.surface_coords_clear()
    assert (sh.type, sh.color_type) == ("SOLID", "OBJECT"), "Clear did not put the shading back"


@in_blender
def test_active_color_attribute_uv_map_and_slot_link_changes_are_reported_and_undone_by_clear():
    """Item 18: the active color attribute, UV map and slot link changed silently."""
    import bpy
    import sc_blender as B
    import sc_userdata as U

    ob = B.grid(10, 10)
    me = ob.data
    paint = me.color_attributes.new("Paint", "BYTE_COLOR", "POINT")
    me.color_attributes.active_color = paint
    me.uv_layers.new(name="UVMap")
    me.materials.append(bpy.data.materials.new("Skin"))
    before = U.user_data(internal=False)
    B.edit_select(ob, U.quad(ob))
    res, text = U.capture_reports(bpy.ops.mesh.surface_coords_colors)
    assert res == {"FINISHED"}
    assert "'SurfaceColors' is now the active color attribute (was 'Paint'" in text, text
    bpy.ops.mesh.surface_coords_show()
    res, text = U.capture_reports(bpy.ops.mesh.surface_coords_colors)
    assert "is now the active" not in text, "replacing our own preview as the active layer is not news"
    res, text = U.capture_reports(bpy.ops.mesh.surface_coords_decal)
    assert res == {"FINISHED"}
    assert "'SurfaceDecal' is now the active UV map (was 'UVMap'" in text, text
    assert "decal copies of 'Skin'" in text, text
    bpy.ops.object.mode_set(mode="OBJECT")
    res, text = U.capture_reports(bpy.ops.mesh.surface_coords_clear)
    assert "active color attribute 'Paint'" in text and "active UV map 'UVMap'" in text, text
    U.assert_same(before, U.user_data(internal=False))


@in_blender
def test_helpers_stay_tied_to_a_renamed_owner_and_clear_removes_both_marker_sets():
    """Item 19: helpers were found by their owner's name; Clear skipped the other object's markers;
    the sides curve could not be clicked."""
    import bpy
    import sc_blender as B
    import sc_userdata as U

    src = B.grid(10, 10, name="Source")
    dst = B.grid(10, 10, name="Target")
    dst.location = (3, 0, 0)
    for ob in (src, dst):
        B.edit_select(ob, U.quad(ob))
        bpy.ops.mesh.surface_coords_set_polygon()
        bpy.ops.object.mode_set(mode="OBJECT")
    B.activate(src)
    assert bpy.ops.mesh.surface_coords_show() == {"FINISHED"}
    sides = [o for o in bpy.data.objects if o.get("surface_coords_helper") == "sides"]
    assert len(sides) == 1 and not sides[0].hide_select, "the sides curve must be selectable"
    B.activate(src)
    dst.select_set(True)
    bpy.context.view_layer.objects.active = dst
    assert bpy.ops.object.surface_coords_correspond(marker_count=5) == {"FINISHED"}
    assert len([o for o in bpy.data.objects if o.get("surface_coords_helper") == "markers"]) == 2
    src.name = "Renamed Source"
    B.activate(src)
    assert bpy.ops.mesh.surface_coords_show() == {"FINISHED"}  # replaces, does not add
    assert len([o for o in bpy.data.objects if o.get("surface_coords_helper") == "sides"]) == 1
    bpy.ops.mesh.surface_coords_clear()
    left = [o.name for o in bpy.data.objects if o.get("surface_coords_helper")]
    assert left == [], f"helpers left after Clear: {left}"
    assert "SurfaceCoords Sides" not in bpy.data.materials
    assert sorted(o.name for o in bpy.data.objects) == ["Renamed Source", "Target"]


@in_blender
def test_shape_keys_and_deform_modifiers_compute_on_the_shape_shown():
    """Item 6: the operators computed on the base mesh while the viewport showed the active shape."""
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    ob = B.grid(16, 16)
    base = B.positions(ob)
    ob.shape_key_add(name="Basis")
    key = ob.shape_key_add(name="Bend")
    bent = base.copy()
    bent[:, 2] = 0.4 * np.sin(2.0 * bent[:, 0]) + 0.2 * bent[:, 1] ** 2
    key.data.foreach_set("co", bent.astype(np.float32).ravel())
    key.value = 1.0
    c = [
        B.nearest_vertex(ob, p)
        for p in ((-0.7, -0.6, 0), (0.7, -0.5, 0), (0.5, 0.6, 0), (-0.1, 0.7, 0), (-0.7, 0.3, 0))
    ]
    B.edit_select(ob, c)
    assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    ref = core.surface_coordinates(bent, B.triangles(ob), c)
    flat = core.surface_coordinates(base, B.triangles(ob), c)
    got = _weights(B, ob, 5)
    assert np.allclose(got[ref.vertices], ref.weights, atol=1e-5)
    common = np.intersect1d(ref.vertices, flat.vertices)
    assert np.abs(got[common] - flat.weights[np.searchsorted(flat.vertices, common)]).max() > 1e-3
    assert np.array_equal(B.positions(ob), base), "the base mesh must not change"
    # a deforming modifier on top: still the shape shown
    mod = ob.modifiers.new("Twist", "SIMPLE_DEFORM")
    mod.angle = 0.6
    bpy.context.view_layer.update()
    deps = bpy.context.evaluated_depsgraph_get()
    ev = ob.evaluated_get(deps).to_mesh()
    shown = np.array([v.co[:] for v in ev.vertices])
    ob.evaluated_get(deps).to_mesh_clear()
    assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}
    ref = core.surface_coordinates(shown, B.triangles(ob), c)
    assert np.allclose(_weights(B, ob, 5)[ref.vertices], ref.weights, atol=1e-5)
    # a modifier that changes the topology is refused, and nothing is written
    coords_before = _weights(B, ob, 5).copy()
    ob.modifiers.new("Subdivision", "SUBSURF")
    B.expect_error(bpy.ops.mesh.surface_coords_compute, "apply or turn off the modifiers", "'subdivision'")
    assert np.array_equal(_weights(B, ob, 5), coords_before)
    ob.modifiers["Subdivision"].show_viewport = False
    assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}
