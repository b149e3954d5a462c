"""The transforms behind the decal and the previews, pinned (signs, axes, colour spaces, index domains,
layer order), each against a construction of its own: the handle's frame against the placed corners,
the width axis against the object's X axis on a rotated object, the preview's colours against the sRGB
transfer function, face-corner values against their per-vertex source, the material's layers against
the order of the decals, Remove Decal's default against the decal placed last."""

from sc_harness import in_blender


def _unit(v):
    import numpy as np

    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def _flat_sheet(B, rotation_euler=(0.0, 0.0, 0.0)):
    import bpy

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)  # new objects appear at the cursor
    ob = B.grid(20, 20)
    ob.rotation_euler = rotation_euler
    bpy.context.view_layer.update()
    return ob


def _corners(ob):
    import numpy as np

    return np.array(ob.data["surface_coords_placement"]["corner_xyz"]).reshape(-1, 3)


@in_blender
def test_the_handle_frame_is_the_placed_decals_width_height_and_normal_axes():
    """The handle's X axis runs along the decal's width (corner 0 to 1), its Y axis along its height
    (corner 0 to 3), its Z along the surface normal, with lengths width and height; on a tilted,
    turned sheet, at a rotation whose sign matters."""
    import bpy
    import numpy as np
    import sc_blender as B

    H = B.ext("addon.outputs.decal_handle")
    for euler in ((0.0, 0.0, 0.0), (0.5, -0.3, 0.9)):
        B.reset_scene()
        ob = _flat_sheet(B, euler)
        normal = np.array(ob.matrix_world)[:3, 2]  # the grid's +Z, in world space
        center = np.array(ob.matrix_world @ __import__("mathutils").Vector((0.1, 0.05, 0.0)))
        assert bpy.ops.mesh.surface_coords_place_decal(
            output="MATERIAL",
            use_cursor=False,
            location=center + 0.2 * normal,
            width=0.6,
            height=0.4,
            rotation=0.6,
            handle=True,
        ) == {"FINISHED"}
        (e,) = H.handles(ob)
        m = np.array(e.matrix_world)
        X = _corners(ob)
        np.testing.assert_allclose(m[:3, 0], 0.6 * _unit(X[1] - X[0]), atol=1e-6)
        np.testing.assert_allclose(m[:3, 1], 0.4 * _unit(X[3] - X[0]), atol=1e-6)
        np.testing.assert_allclose(_unit(m[:3, 2]), _unit(normal), atol=1e-6)
        np.testing.assert_allclose(m[:3, 3], X.mean(0), atol=1e-6)
        # the decal turns counter-clockwise about the normal, from the object's X axis
        ax = _unit(np.array(ob.matrix_world)[:3, 0])
        np.testing.assert_allclose(np.dot(_unit(X[1] - X[0]), ax), np.cos(0.6), atol=1e-6)
        np.testing.assert_allclose(
            np.dot(np.cross(ax, _unit(X[1] - X[0])), _unit(normal)), np.sin(0.6), atol=1e-6
        )


@in_blender
def test_the_decals_width_axis_is_the_objects_own_x_axis_on_a_rotated_object():
    """Rotation 0 puts the width along the object's local X axis as the world sees it (column 0 of
    its matrix, not row 0: they differ once the object is turned)."""
    import bpy
    import numpy as np
    import sc_blender as B

    ob = _flat_sheet(B, (0.0, 0.0, 0.7))
    mw = np.array(ob.matrix_world)
    assert not np.allclose(mw[:3, 0], mw[0, :3])
    assert bpy.ops.mesh.surface_coords_place_decal(
        output="MATERIAL", use_cursor=False, location=(0.1, 0.05, 0.1), width=0.6, height=0.4, rotation=0.0
    ) == {"FINISHED"}
    X = _corners(ob)
    np.testing.assert_allclose(_unit(X[1] - X[0]), [np.cos(0.7), np.sin(0.7), 0.0], atol=1e-6)
    np.testing.assert_allclose(_unit(X[3] - X[0]), [-np.sin(0.7), np.cos(0.7), 0.0], atol=1e-6)


@in_blender
def test_remove_decal_without_a_number_removes_the_decal_placed_last_not_the_highest():
    import bpy
    import sc_blender as B

    _flat_sheet(B)
    import functools

    place = functools.partial(bpy.ops.mesh.surface_coords_place_decal, output="MATERIAL")
    for x in (-0.5, 0.0, 0.5):  # decals 0, 1, 2
        assert place(use_cursor=False, location=(x, 0.0, 0.0), width=0.3, height=0.3) == {"FINISHED"}
    assert bpy.ops.mesh.surface_coords_remove_decal(decal=1) == {"FINISHED"}
    assert place(use_cursor=False, location=(0.0, 0.5, 0.0), width=0.3, height=0.3) == {"FINISHED"}
    me = bpy.context.active_object.data
    assert sorted(int(k) for k in me["surface_coords_decals"].keys()) == [0, 1, 2]
    assert int(me["surface_coords_placement"]["decal"]) == 1  # the free number, placed last
    assert bpy.ops.mesh.surface_coords_remove_decal() == {"FINISHED"}
    assert sorted(int(k) for k in me["surface_coords_decals"].keys()) == [0, 2]
    assert "SurfaceDecal.2" in me.uv_layers and "SurfaceDecal.1" not in me.uv_layers


def _layer_uv_maps_top_first(mat):
    """The UV map of every decal layer of ``mat``, from the one the output shows on top down: the mix
    chain followed from the material output (input 1 the layer below, input 2 the decal's shader, whose
    base colour is an image read through a UV Map node)."""
    nt = mat.node_tree
    out = next(n for n in nt.nodes if n.bl_idname == "ShaderNodeOutputMaterial" and n.is_active_output)
    node = out.inputs["Surface"].links[0].from_node
    maps = []
    while node.bl_idname == "ShaderNodeMixShader":
        bsdf = node.inputs[2].links[0].from_node
        tex = bsdf.inputs["Base Color"].links[0].from_node
        maps.append(tex.inputs["Vector"].links[0].from_node.uv_map)
        node = node.inputs[1].links[0].from_node if node.inputs[1].is_linked else None
        if node is None:
            break
    return maps


@in_blender
def test_a_later_decal_lies_over_an_earlier_one_in_the_decal_material():
    import bpy
    import sc_blender as B

    ob = _flat_sheet(B)
    import functools

    place = functools.partial(bpy.ops.mesh.surface_coords_place_decal, output="MATERIAL")
    for x in (-0.1, 0.0, 0.1):  # three overlapping decals
        assert place(use_cursor=False, location=(x, 0.0, 0.0), width=0.4, height=0.4) == {"FINISHED"}
    mat = ob.material_slots[0].material
    assert _layer_uv_maps_top_first(mat) == ["SurfaceDecal.2", "SurfaceDecal.1", "SurfaceDecal"]
    # re-placing decal 0 keeps it at the bottom: the order is the decals' numbers
    assert place(use_cursor=False, location=(0.05, 0.05, 0.0), width=0.4, height=0.4, decal=0) == {"FINISHED"}
    assert _layer_uv_maps_top_first(ob.material_slots[0].material) == [
        "SurfaceDecal.2",
        "SurfaceDecal.1",
        "SurfaceDecal",
    ]


def _srgb_decode(c):
    """IEC 61966-2-1: sRGB-encoded value -> linear light."""
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


@in_blender
def test_the_preview_color_attribute_holds_linear_colors():
    """Blender's float colour attributes are linear: the preview's grey outside the polygon (sRGB 0.55
    on screen) is stored as its decoded value, and no colour inside is brighter than the brightest jet
    colour decoded (sRGB 1.0 -> 1.0, sRGB 0.5 -> 0.214)."""
    import bpy
    import numpy as np
    import sc_blender as B

    ob = _flat_sheet(B)
    quad = [B.nearest_vertex(ob, p) for p in ((-0.5, -0.5, 0), (0.5, -0.5, 0), (0.5, 0.5, 0), (-0.5, 0.5, 0))]
    assert bpy.ops.mesh.surface_coords_set_polygon(
        corner_vertices=[{"name": "", "index": v} for v in quad]
    ) == {"FINISHED"}
    assert bpy.ops.mesh.surface_coords_show(index=0, use_material=False) == {"FINISHED"}
    col = B.attr(ob, "SurfaceCoordPreview")[0]
    inside = B.attr(ob, "surface_coord_inside")[0].ravel().astype(bool)
    grey = _srgb_decode(0.55)
    np.testing.assert_allclose(col[~inside, :3], grey, atol=1e-6)
    # corner 0's coordinate is 1 at corner 0: jet(1) = (0.5, 0, 0) in sRGB, on an iso-line (shaded)
    c0 = col[quad[0], :3]
    np.testing.assert_allclose(c0 / c0[0], [1.0, 0.0, 0.0], atol=1e-6)
    np.testing.assert_allclose(c0[0], 0.12 * _srgb_decode(0.5), atol=1e-6)


@in_blender
def test_a_face_corner_attribute_is_averaged_onto_each_vertex_over_its_own_corners():
    """Colors from a face-corner attribute: each vertex gets the mean over the corners that touch it,
    so a per-corner copy of a per-vertex value comes back unchanged outside the polygon, and the
    interpolation of that linear field inside reproduces it (linear precision on a flat sheet)."""
    import bpy
    import numpy as np
    import sc_blender as B

    ob = _flat_sheet(B)
    me = ob.data
    co = B.positions(ob)
    f = co[:, 0] + 2.0 * co[:, 1] + 0.25
    lv = np.empty(len(me.loops), np.int32)
    me.loops.foreach_get("vertex_index", lv)
    a = me.attributes.new("height", "FLOAT", "CORNER")
    a.data.foreach_set("value", f[lv].astype(np.float32))
    quad = [B.nearest_vertex(ob, p) for p in ((-0.5, -0.5, 0), (0.5, -0.5, 0), (0.5, 0.5, 0), (-0.5, 0.5, 0))]
    assert bpy.ops.mesh.surface_coords_set_polygon(
        corner_vertices=[{"name": "", "index": v} for v in quad]
    ) == {"FINISHED"}
    assert bpy.ops.mesh.surface_coords_colors(source="ATTRIBUTE", attribute="height") == {"FINISHED"}
    got, dtype, domain = B.attr(ob, "height_surface")
    assert (dtype, domain) == ("FLOAT", "POINT")
    np.testing.assert_allclose(got.ravel(), f, atol=1e-5)
