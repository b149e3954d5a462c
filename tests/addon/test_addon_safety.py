"""Operator data safety: on every failure path of every operator, nothing of the user's data changes.

Each case builds a scene, snapshots all of it (sc_userdata.user_data: positions, attributes with domains,
types and values, UV maps and the active one, colour attributes, materials and slots, images, objects,
ID properties, mode, selection), runs the operator through bpy.ops so that it fails, checks that the
error says what to do, and compares the snapshot taken afterwards with the one before.
"""

import pytest
from sc_harness import in_blender


def _grid_quad(computed=False, edit=True):
    import bpy
    import sc_blender as B
    import sc_userdata as U

    ob = B.grid(12, 12)
    me = ob.data
    import numpy as np

    w = me.attributes.new("weight", "FLOAT", "POINT")
    w.data.foreach_set("value", np.linspace(0, 1, len(me.vertices)).astype(np.float32))
    paint = me.color_attributes.new("Paint", "BYTE_COLOR", "CORNER")
    paint.data.foreach_set("color", np.tile([0.2, 0.4, 0.6, 1.0], len(me.loops)).astype(np.float32))
    me.color_attributes.active_color = paint
    me.uv_layers.new(name="UVMap")
    mat = bpy.data.materials.new("Skin")
    me.materials.append(mat)
    corners = U.quad(ob)
    if computed:
        B.edit_select(ob, corners)
        assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}
        bpy.ops.object.mode_set(mode="OBJECT")
    if edit:
        B.edit_select(ob, corners)
    return ob, corners


def _two_objects(counts=(4, 4)):
    import bpy
    import sc_blender as B
    import sc_userdata as U

    src = B.grid(10, 10, name="Source")
    dst = B.grid(10, 10, name="Target")
    dst.location = (3, 0, 0)
    for ob, k in ((src, counts[0]), (dst, counts[1])):
        B.edit_select(ob, U.quad(ob)[:k])
        bpy.ops.mesh.surface_coords_set_polygon()
        bpy.ops.object.mode_set(mode="OBJECT")
    B.activate(src)
    dst.select_set(True)
    bpy.context.view_layer.objects.active = dst
    return src, dst


def case(name):
    """(setup -> call) for each failure case; call must raise RuntimeError containing ``fragments``."""
    import bpy
    import numpy as np
    import sc_blender as B

    ops = bpy.ops
    if name == "compute_too_few":
        ob, c = _grid_quad()
        B.edit_select(ob, c[:2])
        return ops.mesh.surface_coords_compute, ("select", "at least 3")
    if name == "compute_unordered":
        ob, c = _grid_quad()
        B.edit_select(ob, [0, 1, 13, 14, 26], history=False)
        return ops.mesh.surface_coords_compute, ("unordered selection",)
    if name == "compute_no_polygon_object_mode":
        _grid_quad(edit=False)
        return ops.mesh.surface_coords_compute, ("has no polygon yet", "edit mode")
    if name == "compute_user_attribute_named_like_ours":
        ob, c = _grid_quad(edit=False)
        ob.data.attributes.new("surface_coord_0", "FLOAT_VECTOR", "FACE")
        B.edit_select(ob, c)
        return ops.mesh.surface_coords_compute, ("rename your attribute 'surface_coord_0'",)
    if name == "compute_rerun_with_user_attribute_in_the_way":
        ob, c = _grid_quad(computed=True, edit=False)
        ob.data.attributes.new("surface_coord_4", "INT", "EDGE")  # the user's, where a 5th corner goes
        five = [
            B.nearest_vertex(ob, (0.6 * np.cos(t), 0.6 * np.sin(t), 0)) for t in np.arange(5) * 2 * np.pi / 5
        ]
        B.edit_select(ob, five)
        return ops.mesh.surface_coords_compute, ("rename your attribute 'surface_coord_4'",)
    if name == "compute_nonmanifold":
        import bmesh

        ob, c = _grid_quad(edit=False)
        bm = bmesh.new()
        bm.from_mesh(ob.data)
        bm.verts.ensure_lookup_table()
        center = B.nearest_vertex(ob, (0, 0, 0))
        e = bm.verts[center].link_edges[0]
        bm.faces.new((e.verts[0], e.verts[1], bm.verts.new((0, 0, 0.3))))
        bm.to_mesh(ob.data)
        bm.free()
        B.edit_select(ob, c)
        return ops.mesh.surface_coords_compute, ("non-manifold",)
    if name == "compute_topology_modifier":
        ob, c = _grid_quad(edit=False)
        ob.modifiers.new("Subdivision", "SUBSURF")
        B.edit_select(ob, c)
        return ops.mesh.surface_coords_compute, ("apply or turn off the modifiers", "'subdivision'")
    if name == "compute_damaged_polygon":
        ob, c = _grid_quad(edit=False)
        a = ob.data.attributes.new("surface_coord_corner", "INT", "POINT")
        vals = np.full(len(ob.data.vertices), -1, np.int32)
        vals[[0, 3, 9]] = [0, 1, 1]
        a.data.foreach_set("value", vals)
        return ops.mesh.surface_coords_compute, ("damaged",)
    if name == "set_polygon_nothing_selected":
        ob, c = _grid_quad()
        B.edit_select(ob, [])
        return ops.mesh.surface_coords_set_polygon, ("select 3 or more corners",)
    if name == "set_polygon_user_corner_attribute":
        ob, c = _grid_quad(edit=False)
        ob.data.attributes.new("surface_coord_corner", "FLOAT", "POINT")
        B.edit_select(ob, c)
        return ops.mesh.surface_coords_set_polygon, ("rename your attribute 'surface_coord_corner'",)
    if name == "reorder_first_out_of_range":
        _grid_quad(computed=True, edit=False)
        return lambda: ops.mesh.surface_coords_reorder(first=7), ("from 0 to 3",)
    if name == "decal_missing_image_name":
        _grid_quad(computed=True)
        return lambda: ops.mesh.surface_coords_decal(image_name="nope"), ("no image named 'nope'",)
    if name == "decal_missing_file":
        _grid_quad()
        return lambda: ops.mesh.surface_coords_decal(image_path="/nonexistent/x.png"), ("not found",)
    if name == "decal_file_not_an_image":
        import os
        import tempfile

        path = os.path.join(tempfile.mkdtemp(), "notes.png")
        with open(path, "w") as fh:
            fh.write("not an image\n")
        _grid_quad()
        return lambda: ops.mesh.surface_coords_decal(image_path=path), ("not an image",)
    if name == "decal_user_uv_map_named_like_ours":
        ob, c = _grid_quad(edit=False)
        ob.data.uv_layers.new(name="SurfaceDecal")
        B.edit_select(ob, c)
        return ops.mesh.surface_coords_decal, ("rename your attribute 'surfacedecal'",)
    if name == "place_cursor_far_from_the_mesh":
        _grid_quad(edit=False)
        bpy.context.scene.cursor.location = (0.0, 0.0, 30.0)
        return lambda: ops.mesh.surface_coords_place_decal(width=0.3, height=0.2), ("3d cursor", "surface")
    if name == "place_off_the_boundary":
        bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)  # new objects appear at the cursor
        _grid_quad(edit=False)
        return (
            lambda: ops.mesh.surface_coords_place_decal(
                use_cursor=False, location=(0.1, 0.0, 0.0), width=5.0, height=0.3
            ),
            ("leaves the surface",),
        )
    if name == "place_user_uv_map_named_like_ours":
        bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
        ob, c = _grid_quad(edit=False)
        ob.data.uv_layers.new(name="SurfaceDecal")
        return (
            lambda: ops.mesh.surface_coords_place_decal(
                use_cursor=False, location=(0.0, 0.0, 0.0), width=0.3, height=0.2, output="MATERIAL"
            ),
            ("rename your attribute 'surfacedecal'",),
        )
    if name == "update_decals_without_handles":
        _grid_quad(edit=False)
        return ops.object.surface_coords_update_decals, ("place a decal with control empty first",)
    if name in ("remove_no_such_decal", "remove_without_decals"):
        bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
        ob, c = _grid_quad(edit=False)
        if name == "remove_without_decals":
            return ops.mesh.surface_coords_remove_decal, ("place a decal first", "no placed decal")
        for loc in ((-0.4, -0.3, 0.0), (0.45, 0.35, 0.0)):
            assert ops.mesh.surface_coords_place_decal(
                use_cursor=False, location=loc, width=0.3, height=0.3
            ) == {"FINISHED"}
        return lambda: ops.mesh.surface_coords_remove_decal(decal=2), ("pick decal 0 or 1", "has no decal 2")
    if name.startswith("bake_"):
        bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
        _grid_quad(edit=False)
        if name == "bake_without_decals":
            return lambda: ops.object.surface_coords_bake_decals(resolution=32), ("place a decal",)
        if name == "bake_colors_without_colors":
            return lambda: ops.object.surface_coords_bake_colors(resolution=32), ("run colors first",)
        if name == "bake_stale_mesh_decal":
            assert ops.mesh.surface_coords_place_decal(
                use_cursor=False, location=(0.1, 0.0, 0.0), width=0.3, height=0.3
            ) == {"FINISHED"}
            me = bpy.context.active_object.data
            me.vertices[0].co.z += 0.01  # edited since the mesh decal was cut
            me.update()
            return lambda: ops.object.surface_coords_bake_decals(resolution=32), ("run update decals first",)
        assert ops.mesh.surface_coords_place_decal(
            output="MATERIAL", use_cursor=False, location=(0.1, 0.0, 0.0), width=0.3, height=0.3
        ) == {"FINISHED"}
        return lambda: ops.object.surface_coords_bake_decals(resolution=32, uv_map="Nope"), ("uv_map",)
    if name == "colors_wrong_color_count":
        _grid_quad()
        return (
            lambda: ops.mesh.surface_coords_colors(corner_colors=[{"name": "", "color": (1, 0, 0, 1)}]),
            ("give 4 corner colors",),
        )
    if name == "colors_missing_attribute":
        _grid_quad(computed=True)
        return lambda: ops.mesh.surface_coords_colors(source="ATTRIBUTE", attribute="missing"), (
            "no attribute",
        )
    if name == "colors_output_reserved":
        _grid_quad(computed=True)
        return lambda: ops.mesh.surface_coords_colors(output="surface_coord_0"), ("reserved",)
    if name == "colors_output_reserved_corner":
        _grid_quad(computed=True)
        return lambda: ops.mesh.surface_coords_colors(output="surface_coord_corner"), ("reserved",)
    if name == "colors_output_is_users":
        _grid_quad(computed=True)
        return lambda: ops.mesh.surface_coords_colors(output="weight"), ("'weight' is an attribute of yours",)
    if name == "colors_output_is_source":
        _grid_quad(computed=True)
        return (
            lambda: ops.mesh.surface_coords_colors(source="ATTRIBUTE", attribute="weight", output="weight"),
            ("is the source attribute",),
        )
    if name == "colors_no_color_attribute":
        ob, c = _grid_quad(edit=False)
        ob.data.color_attributes.remove(ob.data.color_attributes["Paint"])
        B.edit_select(ob, c)
        return lambda: ops.mesh.surface_coords_colors(source="COLOR_ATTRIBUTE"), ("no color attribute",)
    if name == "show_index_out_of_range":
        _grid_quad(computed=True)
        return lambda: ops.mesh.surface_coords_show(index=4), ("coordinate 4 does not exist",)
    if name == "show_user_preview_attribute":
        ob, c = _grid_quad(computed=True, edit=False)
        ob.data.attributes.new("SurfaceCoordPreview", "FLOAT", "POINT")
        return ops.mesh.surface_coords_show, ("rename your attribute 'surfacecoordpreview'",)
    if name == "correspond_one_object":
        src, dst = _two_objects()
        src.select_set(False)
        return ops.object.surface_coords_correspond, ("select exactly two mesh objects",)
    if name == "correspond_different_counts":
        _two_objects((4, 3))
        return ops.object.surface_coords_correspond, ("same number of corners", "different corner counts")
    if name == "correspond_missing_transfer":
        _two_objects()
        return lambda: ops.object.surface_coords_correspond(transfer="heat"), ("has no 'heat'",)
    if name == "correspond_transfer_reserved":
        src, dst = _two_objects()
        dst.data.attributes.new("vertex", "FLOAT", "POINT")
        return lambda: ops.object.surface_coords_correspond(transfer="vertex"), ("uses itself",)
    if name == "correspond_user_attribute_in_the_way":
        src, dst = _two_objects()
        src.data.attributes.new("surface_corr_point", "FLOAT", "FACE")
        return ops.object.surface_coords_correspond, ("rename your attribute 'surface_corr_point'",)
    if name == "layout_bad_corner_count":
        _grid_quad(edit=False)
        return lambda: ops.mesh.surface_coords_layout(polygons="0 1 2", columns=1), ("4 corners per quad",)
    if name == "layout_user_uv_map_named_like_ours":
        ob, c = _grid_quad(edit=False)
        ob.data.uv_layers.new(name="SurfaceLayout")
        return (
            lambda: ops.mesh.surface_coords_layout(polygons=" ".join(str(v) for v in c), columns=1),
            ("rename your attribute 'surfacelayout'",),
        )
    if name == "drop_file_not_an_image":
        import os
        import tempfile

        path = os.path.join(tempfile.mkdtemp(), "notes.png")
        with open(path, "w") as fh:
            fh.write("not an image\n")
        _grid_quad(edit=False)
        return lambda: ops.mesh.surface_coords_drop_image(filepath=path, location=(0, 0, 0)), ("notes.png",)
    if name == "drop_beside_the_mesh":
        _grid_quad(edit=False)
        img = bpy.data.images.new("drop_src", 8, 4)
        img.filepath_raw = __import__("tempfile").mkdtemp() + "/drop.png"
        img.file_format = "PNG"
        img.save()
        path = img.filepath_raw
        bpy.data.images.remove(img)
        return lambda: ops.mesh.surface_coords_drop_image(filepath=path, location=(0, 0, 30.0)), ("surface",)
    raise KeyError(name)


CASES = [
    "drop_file_not_an_image",
    "drop_beside_the_mesh",
    "layout_bad_corner_count",
    "layout_user_uv_map_named_like_ours",
    "compute_too_few",
    "compute_unordered",
    "compute_no_polygon_object_mode",
    "compute_user_attribute_named_like_ours",
    "compute_rerun_with_user_attribute_in_the_way",
    "compute_nonmanifold",
    "compute_topology_modifier",
    "compute_damaged_polygon",
    "set_polygon_nothing_selected",
    "set_polygon_user_corner_attribute",
    "reorder_first_out_of_range",
    "decal_missing_image_name",
    "decal_missing_file",
    "decal_file_not_an_image",
    "decal_user_uv_map_named_like_ours",
    "place_cursor_far_from_the_mesh",
    "place_off_the_boundary",
    "place_user_uv_map_named_like_ours",
    "update_decals_without_handles",
    "remove_no_such_decal",
    "remove_without_decals",
    "bake_without_decals",
    "bake_colors_without_colors",
    "bake_missing_uv_map",
    "bake_stale_mesh_decal",
    "colors_wrong_color_count",
    "colors_missing_attribute",
    "colors_output_reserved",
    "colors_output_reserved_corner",
    "colors_output_is_users",
    "colors_output_is_source",
    "colors_no_color_attribute",
    "show_index_out_of_range",
    "show_user_preview_attribute",
    "correspond_one_object",
    "correspond_different_counts",
    "correspond_missing_transfer",
    "correspond_transfer_reserved",
    "correspond_user_attribute_in_the_way",
]


@pytest.mark.parametrize("name", CASES)
@in_blender
def test_failure_path_leaves_all_data_unchanged(name):
    import sc_blender as B
    import sc_userdata as U

    call, fragments = case(name)
    before = U.user_data()
    B.expect_error(call, *fragments)
    U.assert_same(before, U.user_data())


@in_blender
def test_every_operator_is_covered_by_a_failure_case():
    import bpy

    ops = [name for name in dir(bpy.ops.mesh) if name.startswith("surface_coords_")] + [
        name for name in dir(bpy.ops.object) if name.startswith("surface_coords_")
    ]
    covered = {c.split("_")[0] for c in CASES}
    for op in ops:
        short = op.replace("surface_coords_", "").split("_")[0]
        if short == "clear":
            continue  # Clear has no failure path; test_clear_* check what it keeps
        assert short in covered, f"{op} has no failure case"


def _ours(kind, name):
    """What a successful operator may add or change: our layers, ID properties, helpers, materials, images."""
    import bpy

    if kind == "attribute":
        return name.startswith(("surface_coord", "surface_corr_", ".")) or name in (
            "SurfaceDecal",
            "SurfaceColors",
            "SurfaceCoordPreview",
            "weight_surface",
        )
    if kind == "prop":
        return name.startswith("surface_coords")
    if kind in ("object", "mesh", "curve"):
        return ".SurfaceCoords." in name
    if kind == "material":
        m = bpy.data.materials.get(name)
        return m is not None and bool(m.get("surface_coords_decal") or m.get("surface_coords_created"))
    if kind == "image":
        i = bpy.data.images.get(name)
        return i is not None and bool(i.get("surface_coords_created"))
    return False


SUCCESS = {
    "compute": lambda ops: ops.mesh.surface_coords_compute(),
    "set_polygon": lambda ops: ops.mesh.surface_coords_set_polygon(),
    "reorder": lambda ops: ops.mesh.surface_coords_reorder(first=1, reverse=True),
    "show": lambda ops: ops.mesh.surface_coords_show(index=2),
    "decal": lambda ops: ops.mesh.surface_coords_decal(set_active=False, use_material=False),
    "colors": lambda ops: ops.mesh.surface_coords_colors(source="ATTRIBUTE", attribute="weight"),
    "clear": lambda ops: ops.mesh.surface_coords_clear(),
}


@pytest.mark.parametrize("op", sorted(SUCCESS))
@in_blender
def test_success_changes_nothing_of_the_users_but_what_is_documented(op):
    """A successful run touches only our layers, properties, helpers and materials; the active layers,
    slots and everything else of the user's stay as they were (Decal with its material and Colors with a
    color output change the active data and say so: test_addon_data_safety checks those reports)."""
    import bpy
    import sc_userdata as U

    ob, c = _grid_quad(computed=op in ("reorder", "clear"))
    before = U.user_data(ignore=_ours, internal=False)
    res, text = U.capture_reports(lambda: SUCCESS[op](bpy.ops))
    assert res == {"FINISHED"}, text
    after = U.user_data(ignore=_ours, internal=False)
    if op == "show":  # the heat map is shown through the active color attribute, and the report says so
        assert "'SurfaceCoordPreview' is now the active color attribute (was 'Paint'" in text, text
        for snap in (before, after):
            snap["meshes"]["Grid"].pop("color_active")
            snap["meshes"]["Grid"]["color_names"][0] = None
        # ... and through the heat-map material on object-linked slots (the mesh keeps 'Skin'; Clear gives
        # the slots back: test_addon_heatmap_material), and the report says so
        assert (
            "material 'SurfaceCoords Heat Map' shows it" in text and "Clear gives the slots back" in text
        ), text
        assert after["objects"]["Grid"]["slots"] == [("OBJECT", "SurfaceCoords Heat Map")]
        assert after["objects"]["Grid"]["props"] == before["objects"]["Grid"]["props"] + [
            "surface_coords_heat_slot_materials",
            "surface_coords_heat_slots",
        ]
        for snap in (before, after):
            snap["objects"]["Grid"].pop("slots")
            snap["objects"]["Grid"].pop("props")
    U.assert_same(before, after)


@in_blender
def test_correspond_success_changes_nothing_of_the_users():
    import bpy
    import sc_userdata as U

    src, dst = _two_objects()
    before = U.user_data(ignore=_ours, internal=False)
    assert bpy.ops.object.surface_coords_correspond(marker_count=4) == {"FINISHED"}
    assert [o for o in bpy.data.objects if o.get("surface_coords_helper")], "markers expected"
    U.assert_same(before, U.user_data(ignore=_ours, internal=False))
