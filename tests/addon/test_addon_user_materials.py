"""The user's materials and slots: a decal material the user renamed is theirs (never deleted or
recreated by us), slots are given back by pointer (a material renamed meanwhile comes back), and the
empty slot Place Decal adds to a mesh without materials goes again with Clear or Remove Decal."""

from sc_harness import in_blender


def _sheet(B, name="Sheet"):
    import bpy

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    return B.grid(16, 16, name=name)


def _place(location=(0.1, 0.05, 0.2), **kw):
    import bpy

    return bpy.ops.mesh.surface_coords_place_decal(
        output="MATERIAL", use_cursor=False, location=location, width=0.5, height=0.3, **kw
    )


@in_blender
def test_a_decal_material_the_user_renamed_is_kept_and_never_recreated_over():
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    ob = _sheet(B)
    user = bpy.data.materials.new("UserMat")
    ob.data.materials.append(user)
    assert _place() == {"FINISHED"}
    (slot,) = ob.material_slots
    ours = slot.material
    assert slot.link == "OBJECT" and ours.name == "UserMat (SurfaceDecal)"
    ours.name = "My Decal Look"  # the user renames it: it is theirs now
    ours.diffuse_color = (0.1, 0.9, 0.2, 1.0)  # ... and edits it
    res, text = U.capture_reports(lambda: _place(location=(-0.3, -0.2, 0.0)))  # a second decal
    assert res == {"FINISHED"}, text
    kept = bpy.data.materials.get("My Decal Look")
    assert kept is not None and kept == ours, "the renamed material was deleted"
    assert np.allclose(kept.diffuse_color, (0.1, 0.9, 0.2, 1.0)) and kept.use_fake_user
    assert not [k for k in kept.keys() if k.startswith("surface_coords")], "still tagged as ours"
    assert "'My Decal Look' (a decal material you renamed) is yours" in text, text
    # the slot shows a new decal copy of the user's own material
    new = ob.material_slots[0].material
    assert (
        new not in (kept, user) and new.name == "UserMat (SurfaceDecal)" and new.get("surface_coords_decal")
    )
    # Clear gives the slot back and deletes only what is still ours
    res, text = U.capture_reports(bpy.ops.mesh.surface_coords_clear)
    assert res == {"FINISHED"}
    assert ob.material_slots[0].link == "DATA" and ob.material_slots[0].material == user
    assert (
        "UserMat (SurfaceDecal)" not in bpy.data.materials and bpy.data.materials.get("My Decal Look") == kept
    )
    # a renamed grid image is the user's too: a new placement makes its own, Clear keeps the renamed one
    assert _place() == {"FINISHED"}
    img = bpy.data.images["SurfaceDecal Grid"]
    img.name = "My Grid"
    assert _place(decal=0) == {"FINISHED"}
    assert bpy.data.images.get("SurfaceDecal Grid") not in (None, img)
    assert bpy.data.images.get("My Grid") == img, "the renamed image was deleted"
    ob.material_slots[0].material.name = "Renamed Again"
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    assert bpy.data.images.get("My Grid") == img
    again = bpy.data.materials["Renamed Again"]  # kept, with the image it shows
    assert any(n.bl_idname == "ShaderNodeTexImage" and n.image is not None for n in again.node_tree.nodes)


@in_blender
def test_clear_gives_back_object_linked_materials_the_user_renamed_meanwhile():
    import bpy
    import sc_blender as B

    ob = _sheet(B)
    ob.data.materials.append(bpy.data.materials.new("DataMat"))
    mine = bpy.data.materials.new("ObjectMat")
    ob.material_slots[0].link = "OBJECT"
    ob.material_slots[0].material = mine
    assert _place() == {"FINISHED"}
    assert ob.material_slots[0].material.name == "ObjectMat (SurfaceDecal)"
    mine.name = "ObjectMat, renamed"
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    slot = ob.material_slots[0]
    assert slot.link == "OBJECT" and slot.material == mine
    assert ob.data.materials[0].name == "DataMat"
    # the heat map over the decal gives the decal back, renamed meanwhile or not
    assert _place() == {"FINISHED"}
    decal = ob.material_slots[0].material
    assert bpy.ops.mesh.surface_coords_show(index=0) == {"FINISHED"}
    assert ob.material_slots[0].material != decal
    decal.name = "Decal, renamed"
    mine.name = "ObjectMat, renamed twice"
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    assert ob.material_slots[0].link == "OBJECT" and ob.material_slots[0].material == mine
    assert bpy.data.materials.get("Decal, renamed") == decal  # renamed: the user's, kept


@in_blender
def test_the_slot_place_decal_adds_to_a_mesh_without_materials_goes_with_clear_and_remove_decal():
    import bpy
    import sc_blender as B
    import sc_userdata as U

    ob = _sheet(B)
    assert len(ob.material_slots) == 0
    before = U.user_data(internal=False)
    for undo in ("clear", "remove", "show then clear", "two then remove both"):
        if undo.startswith("show"):
            assert bpy.ops.mesh.surface_coords_set_polygon(
                corner_vertices=[
                    {"name": "", "index": v}
                    for v in (
                        B.nearest_vertex(ob, p) for p in ((-0.5, -0.5, 0), (0.5, -0.5, 0), (0.5, 0.5, 0))
                    )
                ]
            ) == {"FINISHED"}
            assert bpy.ops.mesh.surface_coords_show(index=0) == {"FINISHED"}
        assert _place() == {"FINISHED"}
        assert len(ob.material_slots) == 1 and ob.material_slots[0].material is not None
        if undo.startswith("two"):
            assert _place(location=(-0.4, -0.3, 0.0)) == {"FINISHED"}
            assert bpy.ops.mesh.surface_coords_remove_decal() == {"FINISHED"}
            assert len(ob.material_slots) == 1
        if "remove" in undo:
            assert bpy.ops.mesh.surface_coords_remove_decal() == {"FINISHED"}
        assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
        assert len(ob.material_slots) == 0 and len(ob.data.materials) == 0, undo
        U.assert_same(before, U.user_data(internal=False))
