"""Decal handles: a decal follows exactly one handle (a copy becomes a plain Empty), a handle whose object
was deleted drives nothing and never stops Update Decals, Clear removes it."""

from sc_harness import in_blender


def _placed(B, name, x0=0.0, rotation=0.0):
    import bpy

    ob = B.grid(16, 16, name=name)
    ob.location = (x0, 0.0, 0.0)
    bpy.context.view_layer.update()
    assert bpy.ops.mesh.surface_coords_place_decal(
        use_cursor=False,
        location=(x0 + 0.1, 0.05, 0.2),
        width=0.5,
        height=0.3,
        rotation=rotation,
        handle=True,
    ) == {"FINISHED"}
    return ob


def _center(ob):
    import numpy as np

    return np.array(ob.data["surface_coords_placement"]["center_xyz"])


def _move(e, xyz):
    import bpy
    import mathutils

    m = e.matrix_world.copy()
    m.translation = mathutils.Vector(xyz)
    e.matrix_world = m
    bpy.context.view_layer.update()  # the depsgraph handler runs


@in_blender
def test_a_copied_handle_is_a_plain_empty_and_the_decal_follows_only_the_original():
    import bpy
    import numpy as np
    import sc_blender as B

    H = B.ext("addon.outputs.decal_handle")

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    ob = _placed(B, "Sheet")
    (e,) = H.handles(ob)
    B.activate(e)
    assert bpy.ops.object.duplicate() == {"FINISHED"}  # Shift+D
    copy = bpy.context.active_object
    assert copy != e and copy.type == "EMPTY"
    bpy.context.view_layer.update()
    assert H.handles(ob) == [e], "the copy still carries the handle's tags"
    assert not any(k.startswith("surface_coords") for k in copy.keys()), list(copy.keys())
    assert copy.data == e.data  # it keeps its look (the decal's image)
    before = _center(ob)
    _move(copy, (-0.4, 0.3, 0.0))
    np.testing.assert_allclose(_center(ob), before, atol=1e-12)  # moving the copy moves nothing
    _move(e, (0.3, -0.2, 0.1))
    np.testing.assert_allclose(_center(ob), [0.3, -0.2, 0.0], atol=1e-6)
    assert bpy.ops.object.surface_coords_update_decals() == {"FINISHED"}
    np.testing.assert_allclose(_center(ob), [0.3, -0.2, 0.0], atol=1e-6)
    # a copy the depsgraph handler has not seen yet (made by a script): Update Decals releases it
    sneaky = e.copy()
    bpy.context.scene.collection.objects.link(sneaky)
    sneaky.location = (0.5, 0.5, 0.0)
    assert bpy.ops.object.surface_coords_update_decals() == {"FINISHED"}
    assert "surface_coords_helper" not in sneaky and H.handles(ob) == [e]
    np.testing.assert_allclose(_center(ob), [0.3, -0.2, 0.0], atol=1e-6)
    # Clear removes the one handle, never the user's Empties that were copies of it
    B.activate(ob)
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    assert H.handles() == [] and copy.name in bpy.data.objects and sneaky.name in bpy.data.objects


@in_blender
def test_update_decals_updates_what_it_can_reports_orphans_and_clear_removes_them():
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    H = B.ext("addon.outputs.decal_handle")

    live = B.ext("addon.ops.update_decals")
    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    a = _placed(B, "A", x0=-3.0)
    b = _placed(B, "B", x0=3.0)
    (ea,), (eb,) = H.handles(a), H.handles(b)
    orphan_name = ea.name
    B.activate(a)
    assert bpy.ops.object.delete() == {"FINISHED"}  # the user deletes the mesh
    assert orphan_name in bpy.data.objects, "the handle went with its object"
    got = bpy.data.objects[orphan_name].get("surface_coords_owner")
    assert H.owner_of(bpy.data.objects[orphan_name]) is None, (got, "A" in bpy.data.objects)
    old_limit = live.LIVE_LIMIT
    live.LIVE_LIMIT = 0  # every decal waits for Update Decals
    try:
        _move(bpy.data.objects[orphan_name], (-2.0, 1.0, 0.0))
        _move(eb, (3.2, -0.1, 0.3))
        B.activate(b)
        res, text = U.capture_reports(bpy.ops.object.surface_coords_update_decals)
    finally:
        live.LIVE_LIMIT = old_limit
    assert res == {"FINISHED"}, (res, text)
    np.testing.assert_allclose(_center(b), [3.2, -0.1, 0.0], atol=1e-6)
    assert "1 decal(s) updated" in text and f"'{orphan_name}' lost its object" in text, text
    assert "Clear removes them" in text
    # nothing but the orphan: reported, still no error
    bpy.data.objects.remove(eb, do_unlink=True)
    _move(bpy.data.objects[orphan_name], (-2.5, 1.0, 0.0))
    res, text = U.capture_reports(bpy.ops.object.surface_coords_update_decals)
    assert res == {"FINISHED"} and "lost its object" in text, (res, text)
    # Clear on any object removes handles whose object is gone
    B.activate(b)
    res, text = U.capture_reports(bpy.ops.mesh.surface_coords_clear)
    assert res == {"FINISHED"} and orphan_name in text, text
    assert orphan_name not in bpy.data.objects and H.handles() == []


@in_blender
def test_a_handle_the_user_deleted_drives_nothing_and_placing_again_makes_a_new_one():
    import bpy
    import numpy as np
    import sc_blender as B

    H = B.ext("addon.outputs.decal_handle")

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    ob = _placed(B, "Sheet")
    (e,) = H.handles(ob)
    B.activate(e)
    assert bpy.ops.object.delete() == {"FINISHED"}
    assert H.handles(ob) == [] and H.handles() == []
    before = _center(ob)
    B.activate(ob)
    bpy.context.view_layer.update()
    np.testing.assert_allclose(_center(ob), before, atol=1e-12)
    assert bpy.ops.mesh.surface_coords_place_decal(
        use_cursor=False, location=(0.2, 0.1, 0.0), width=0.5, height=0.3, decal=0, handle=True
    ) == {"FINISHED"}
    (e2,) = H.handles(ob)
    _move(e2, (-0.2, 0.1, 0.0))
    np.testing.assert_allclose(_center(ob), [-0.2, 0.1, 0.0], atol=1e-6)
    B.activate(ob)
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    assert H.handles() == [] and "surface_coords_decal_handles" not in ob


@in_blender
def test_update_decals_never_says_a_decal_follows_a_handle_whose_last_move_failed():
    """A handle moved far off the mesh: the live update is refused (the decal stays where it was),
    so the decal does not follow it. Update Decals tries again and says so; it used to report
    "Every decal already follows its Empty"."""
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    H = B.ext("addon.outputs.decal_handle")

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    ob = _placed(B, "Sheet")
    (e,) = H.handles(ob)
    before = _center(ob)
    _move(e, (0.0, 0.0, 30.0))
    assert "control empty" in e[H.ERROR_PROP].lower() and "surface" in e[H.ERROR_PROP].lower(), e[
        H.ERROR_PROP
    ]
    np.testing.assert_allclose(_center(ob), before, atol=1e-12)
    res, text = U.capture_reports(bpy.ops.object.surface_coords_update_decals)
    assert "already follows" not in text, text
    assert isinstance(res, RuntimeError) or res == {"CANCELLED"}, (res, text)
    assert "surface" in str(res).lower() + text.lower()
    _move(e, (0.1, 0.0, 0.05))  # back on the surface: it follows again
    np.testing.assert_allclose(_center(ob), [0.1, 0.0, 0.0], atol=1e-6)
    assert e[H.ERROR_PROP] == ""
