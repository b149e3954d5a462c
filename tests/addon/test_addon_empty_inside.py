"""A decal or polygon that covers no vertex besides its own corners shows nothing: it is refused with
what to do (subdivide, make it larger, pick corners farther apart), and nothing is written. Reported
as "Decal 0 (0.2 x 0.2) on 0 vertices" on the default Cube before."""

from sc_harness import in_blender

DECAL_TEXT = "the decal covers no vertex: subdivide or make it larger"


def _cube():
    import bpy

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    bpy.ops.mesh.primitive_cube_add()  # the default Cube: 8 vertices, faces 2 wide
    return bpy.context.active_object


@in_blender
def test_a_decal_on_the_default_cube_that_covers_no_vertex_is_refused_and_writes_nothing():
    import bpy
    import sc_blender as B
    import sc_userdata as U

    ob = _cube()
    bpy.context.scene.cursor.location = (0.1, -0.2, 1.0)  # on the top face, far from its corners
    before = U.user_data()
    for kw in ({}, {"handle": True}, {"shape": "POLYGON", "sides": 5, "width": 0.5}):
        msg = B.expect_error(
            lambda kw=kw: bpy.ops.mesh.surface_coords_place_decal(**kw),
            DECAL_TEXT,
            "edges there are about 2 long",
        )
        assert "report this bug" not in msg.lower()
        U.assert_same(before, U.user_data())
    assert "surface_coords_placement" not in ob.data and "surface_coords_decals" not in ob.data
    # what the message says works: subdivided, the same decal covers the vertices next to its centre
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    bpy.ops.mesh.subdivide(number_cuts=10)
    bpy.ops.object.mode_set(mode="OBJECT")
    assert bpy.ops.mesh.surface_coords_place_decal() == {"FINISHED"}
    st = ob.data["surface_coords_placement"].to_dict()
    # the subdivided top face has vertices at -1 + 2k/11: the flat 0.2 x 0.2 square around
    # (0.1, -0.2) holds the one at (0.0909, -0.2727)
    co = B.positions(ob, True)
    top = co[abs(co[:, 2] - 1.0) < 1e-6]
    want = ((abs(top[:, 0] - 0.1) < 0.1) & (abs(top[:, 1] + 0.2) < 0.1)).sum()
    assert want == 1 and st["inside"] == want, (want, st["inside"])


@in_blender
def test_a_polygon_that_encloses_only_its_corners_is_refused_by_compute_and_writes_nothing():
    import bpy
    import sc_blender as B
    import sc_userdata as U

    ob = B.grid(6, 6)
    tri = B.triangles(ob)[7].tolist()  # one face's three corners: nothing inside
    assert bpy.ops.mesh.surface_coords_set_polygon(
        corner_vertices=[{"name": "", "index": v} for v in tri]
    ) == {"FINISHED"}
    before = U.user_data()
    for op in (
        bpy.ops.mesh.surface_coords_compute,
        bpy.ops.mesh.surface_coords_decal,
        bpy.ops.mesh.surface_coords_colors,
        lambda: bpy.ops.mesh.surface_coords_show(index=1),
    ):
        B.expect_error(op, "encloses no vertex besides its corners", "subdivide")
        U.assert_same(before, U.user_data())
    # corners given as locations on the cube's top face: on faces, no vertex inside
    cube = _cube()
    B.activate(cube)
    locs = [(-0.3, -0.3, 1.0), (0.3, -0.3, 1.0), (0.3, 0.3, 1.0), (-0.3, 0.3, 1.0)]
    assert bpy.ops.mesh.surface_coords_set_polygon(
        corner_locations=[{"name": "", "co": p} for p in locs]
    ) == {"FINISHED"}
    before = U.user_data()
    B.expect_error(bpy.ops.mesh.surface_coords_compute, "encloses no vertex")
    U.assert_same(before, U.user_data())
    # one vertex more inside is enough
    B.activate(ob)
    quad = [B.nearest_vertex(ob, p) for p in ((-0.4, -0.4, 0), (0.4, -0.4, 0), (0.4, 0.4, 0), (-0.4, 0.4, 0))]
    assert bpy.ops.mesh.surface_coords_compute(corner_vertices=[{"name": "", "index": v} for v in quad]) == {
        "FINISHED"
    }
