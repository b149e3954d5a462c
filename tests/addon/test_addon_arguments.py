"""Operator properties: a bad value is refused with a message naming the property and its valid
range, before anything is written (Blender's silent clamping does not hide it); a large rotation is
the same direction as its remainder modulo 2 pi; refusals name what the user moved."""

import pytest
from sc_harness import in_blender

NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize(
    "kwargs,fragment",
    [
        (dict(width=0.0), "width must be a finite number > 0 (got 0)"),
        (dict(width=-1.0), "width must be a finite number > 0 (got -1)"),
        (dict(height=NAN), "height must be a finite number > 0 (got nan)"),
        (dict(width=INF), "width must be a finite number > 0 (got inf)"),
        (dict(rotation=INF), "rotation must be a finite number of radians (got inf)"),
        (dict(rotation=NAN), "rotation must be a finite number of radians (got nan)"),
        (dict(offset=(NAN, 0.0)), "offset must be 2 finite numbers (got (nan, 0.0))"),
        (dict(offset=(INF, 0.0)), "offset must be 2 finite numbers (got (inf, 0.0))"),
        (dict(offset=(1e30, 0.0)), "offset must be at most"),
        (dict(max_distance=NAN), "max_distance must be a finite number >= 0 (got nan)"),
        (dict(max_distance=-1.0), "max_distance must be a finite number >= 0 (got -1)"),
        (dict(shape="POLYGON", sides=2), "sides must be a whole number from 3 to 64 (got 2)"),
        (dict(shape="POLYGON", sides=65), "sides must be a whole number from 3 to 64 (got 65)"),
        (dict(decal=-2), "decal must be a whole number >= -1 (got -2)"),
        (dict(use_cursor=False, location=(NAN, 0.0, 0.0)), "location must be 3 finite numbers"),
        (dict(use_cursor=False, location=(0.0, 0.0, 29.0)), "Put Location on the surface: it is 29"),
        (dict(width=1e-6), "Make the decal larger"),
    ],
)
@in_blender
def test_bad_place_decal_arguments_are_refused_by_name_and_nothing_changes(kwargs, fragment):
    import bpy
    import sc_blender as B
    import sc_userdata as U

    B.grid(10, 10)
    bpy.context.scene.cursor.location = (0.1, 0.05, 0.0)
    before = U.user_data()
    B.expect_error(lambda: bpy.ops.mesh.surface_coords_place_decal(**kwargs), fragment)
    U.assert_same(before, U.user_data())


@in_blender
def test_a_nan_cursor_is_named_as_the_cursor():
    import bpy
    import sc_blender as B

    B.grid(10, 10)
    bpy.context.scene.cursor.location = (NAN, 0.0, 0.0)
    try:
        B.expect_error(
            bpy.ops.mesh.surface_coords_place_decal, "the location of the 3D cursor must be 3 finite numbers"
        )
    finally:
        bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)  # the next tests' meshes are made there


@pytest.mark.parametrize("rotation", [1e12, 1e15, -2e13])
@in_blender
def test_a_large_rotation_places_the_decal_of_its_remainder(rotation):
    import math

    import bpy
    import numpy as np
    import sc_blender as B

    ob = B.grid(10, 10)
    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    assert bpy.ops.mesh.surface_coords_place_decal(width=0.6, height=0.4, rotation=rotation) == {"FINISHED"}
    rec = ob.data["surface_coords_placement"].to_dict()
    theta = math.remainder(float(np.float32(rotation)), 2 * math.pi)  # what the property holds
    assert abs(rec["rotation"] - theta) < 1e-9
    c, s = math.cos(theta), math.sin(theta)
    local = np.array([[-0.3, -0.2], [0.3, -0.2], [0.3, 0.2], [-0.3, 0.2]])
    expected = local @ np.array([[c, s], [-s, c]])  # closed form on the plane
    got = np.asarray(rec["corner_xyz"]).reshape(4, 3)
    np.testing.assert_allclose(got[:, :2], expected, atol=1e-5)


@pytest.mark.parametrize(
    "op,kwargs,fragment",
    [
        (
            "set_polygon",
            dict(corner_vertices=[{"name": "", "index": i} for i in (1, 5, -1)]),
            "corner_vertices[2].index (a vertex of 'Grid') must be a whole number from 0 to 120 (got -1)",
        ),
        (
            "compute",
            dict(corner_vertices=[{"name": "", "index": i} for i in (1, 5, 121)]),
            "must be a whole number from 0 to 120 (got 121)",
        ),
        (
            "set_polygon",
            dict(corner_locations=[{"name": "", "co": p} for p in ((0, 0, 0), (0.5, 0, 0), (NAN, 0, 0))]),
            "corner_locations[2].co must be 3 finite numbers",
        ),
    ],
)
@in_blender
def test_bad_corners_from_scripts_are_refused_by_name(op, kwargs, fragment):
    import bpy
    import sc_blender as B
    import sc_userdata as U

    B.grid(10, 10)
    before = U.user_data()
    B.expect_error(lambda: getattr(bpy.ops.mesh, "surface_coords_" + op)(**kwargs), fragment)
    U.assert_same(before, U.user_data())


@pytest.mark.parametrize(
    "op,kwargs,fragment",
    [
        (
            "mesh.surface_coords_show",
            dict(iso_lines=-1),
            "iso_lines must be a whole number from 0 to 200 (got -1)",
        ),
        ("mesh.surface_coords_show", dict(index=-1), "index must be a whole number >= 0 (got -1)"),
        ("mesh.surface_coords_reorder", dict(first=-1), "first must be a whole number >= 0 (got -1)"),
        ("mesh.surface_coords_decal", dict(scale=0.0), "scale must be a finite number > 0 (got 0)"),
        (
            "mesh.surface_coords_decal",
            dict(rotation=NAN),
            "rotation must be a finite number of radians (got nan)",
        ),
        (
            "mesh.surface_coords_layout",
            dict(polygons="0 1 12 11", columns=0),
            "columns must be a whole number from 1 to 1000 (got 0)",
        ),
        ("mesh.surface_coords_remove_decal", dict(decal=-3), "decal must be a whole number >= -1 (got -3)"),
    ],
)
@in_blender
def test_other_operator_properties_are_checked(op, kwargs, fragment):
    import bpy
    import sc_blender as B
    import sc_userdata as U

    B.grid(10, 10)
    bpy.ops.mesh.surface_coords_set_polygon(
        corner_vertices=[{"name": "", "index": i} for i in (12, 18, 84, 78)]
    )
    before = U.user_data()
    mod, name = op.split(".")
    B.expect_error(lambda: getattr(getattr(bpy.ops, mod), name)(**kwargs), fragment)
    U.assert_same(before, U.user_data())


@in_blender
def test_a_handle_moved_off_the_mesh_is_named_as_the_handle():
    import bpy
    import sc_blender as B

    ob = B.grid(10, 10)
    bpy.context.scene.cursor.location = (0.1, 0.05, 0.0)
    bpy.ops.mesh.surface_coords_place_decal(width=0.3, height=0.2, handle=True)
    e = next(o for o in bpy.data.objects if o.get("surface_coords_owner") is ob)
    e.location = (0.0, 0.0, 40.0)
    bpy.context.view_layer.update()
    # Update Decals tries it again and fails saying so (the decal does not follow that handle)
    B.expect_error(
        bpy.ops.object.surface_coords_update_decals, f"Put the Control Empty '{e.name}' on the surface"
    )
    said = e.get("surface_coords_error", "")
    assert f"Put the Control Empty '{e.name}' on the surface: it is 40" in said, said
    assert "3D cursor" not in said and "Max Distance" not in said, said


@in_blender
def test_a_duplicate_face_message_names_no_vertex_beyond_the_mesh():
    """The decal's centre on the diagonal of a doubled quad is inserted into both copies: the
    message names the quad's vertices, never the inserted point's number (121 on 0..120)."""
    import re

    import bpy
    import sc_blender as B

    ob = B.grid(10, 10)
    me = ob.data
    quads = [list(p.vertices) for p in me.polygons]
    k = min(
        range(len(quads)),
        key=lambda i: (
            sum(abs(c) for c in me.polygons[i].center[:2])
            + 10 * (sorted(quads[i]) != sorted({60, 61, 71, 72}))
        ),
    )
    new = bpy.data.meshes.new("doubled")
    new.from_pydata([v.co[:] for v in me.vertices], [], quads + [quads[k]])
    ob.data = new
    c = me.polygons[k].center  # on the quad's diagonal, a quarter of the way along
    bpy.context.scene.cursor.location = (0.5 * c[0], 0.5 * c[1], 0.0)
    msg = B.expect_error(
        lambda: bpy.ops.mesh.surface_coords_place_decal(width=0.5, height=0.5), "duplicate faces"
    )
    named = [int(x) for x in re.findall(r"\d+", msg.split("on vertices")[1].split("(")[0])]
    assert named and max(named) <= 120, msg


@in_blender
def test_a_decal_larger_than_the_surface_is_refused_as_such():
    import bpy
    import sc_blender as B

    B.uv_sphere(32, 16)
    bpy.context.scene.cursor.location = (0.0, -0.3, 0.954)
    B.expect_error(
        lambda: bpy.ops.mesh.surface_coords_place_decal(width=100.0, height=100.0),
        "cannot fit on this surface",
        "make it smaller than",
    )


@in_blender
def test_a_decal_beyond_the_surface_is_refused_without_trying_smaller_sizes():
    """Just beyond the bound, 3/4 of the size is within it: the refusal must not solve that (each
    solve of a size that cannot fit took tens of seconds on a unit sphere), the bound is the advice."""
    import bpy
    import sc_blender as B

    ob = B.uv_sphere(32, 16)
    bpy.context.scene.cursor.location = (0.0, -0.3, 0.954)
    geom = B.ext("addon.meshdata").Geometry(ob, bpy.context.evaluated_depsgraph_get())
    bound = B.ext("core.region.extent").diameter_bound(geom.vertices, geom.triangles, 0)
    solver_cls = B.ext("core.corners.rectangle_solve").RectangleSolver
    real = solver_cls.solve

    def no_solve(*args, **kwargs):
        raise AssertionError("a size was solved after the refusal by the bound")

    solver_cls.solve = no_solve
    try:
        B.expect_error(
            lambda: bpy.ops.mesh.surface_coords_place_decal(width=1.2 * bound, height=1.2 * bound),
            "cannot fit on this surface",
            "make it smaller than",
        )
    finally:
        solver_cls.solve = real
