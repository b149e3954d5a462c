"""Place Decal's Max Distance: the Automatic Max Distance toggle (on by default), the distance used when
it is off, a script's ``max_distance`` alone keeping its meaning (a distance; 0 automatic), and the
redo panel drawing the toggle with the distance greyed while automatic. The reference is the automatic
limit as the user guide states it: twice the decal's larger side, at least 5% of the object's size."""

from sc_harness import in_blender

# a 2 x 2 grid at z = 0 and a 0.2 x 0.2 decal: the automatic limit is 0.4; the point is 0.3 above
ABOVE = (0.0, 0.0, 0.3)


def _place(**kw):
    import bpy
    import sc_blender as B

    ob = B.grid(10, 10)
    B.activate(ob)
    got = bpy.ops.mesh.surface_coords_place_decal(
        use_cursor=False, location=ABOVE, width=0.2, height=0.2, output="MATERIAL", **kw
    )
    return got, ob


@in_blender
def test_automatic_max_distance_is_on_by_default_and_a_script_zero_still_means_automatic():
    import bpy

    props = bpy.ops.mesh.surface_coords_place_decal.get_rna_type().properties
    assert props["use_auto_max_distance"].default is True
    for kw in (
        {},
        {"max_distance": 0.0},
        {"use_auto_max_distance": False, "max_distance": 0.0},
        {"use_auto_max_distance": True, "max_distance": 0.1},
    ):
        assert _place(**kw)[0] == {"FINISHED"}, kw


@in_blender
def test_a_max_distance_set_without_automatic_refuses_a_farther_point_and_writes_nothing():
    import bpy
    import sc_blender as B
    import sc_userdata as U

    for kw in ({"max_distance": 0.1}, {"use_auto_max_distance": False, "max_distance": 0.1}):
        ob = B.grid(10, 10)
        B.activate(ob)
        before = U.user_data(internal=False)
        B.expect_error(
            lambda kw=kw: bpy.ops.mesh.surface_coords_place_decal(
                use_cursor=False, location=ABOVE, width=0.2, height=0.2, **kw
            ),
            "0.1",
            "automatic max distance",
        )
        U.assert_same(before, U.user_data(internal=False))
    # off, with a distance that reaches the point: placed
    assert _place(use_auto_max_distance=False, max_distance=0.35)[0] == {"FINISHED"}


@in_blender
def test_the_redo_panel_greys_max_distance_while_it_is_automatic():
    import bpy
    from test_addon_interface import Layout

    class Rows(Layout):
        """Records each drawn property with whether its row is active (not greyed)."""

        def row(self, align=False, **k):
            return Rows(self.log)

        def column(self, align=False, **k):
            return Rows(self.log)

        def prop(self, data, name, text=None, icon="NONE", **k):
            self.log.append(("prop", name, self.active))

    cls = bpy.types.MESH_OT_surface_coords_place_decal
    values = {
        p.identifier: getattr(p, "default", None)
        for p in bpy.ops.mesh.surface_coords_place_decal.get_rna_type().properties
        if p.identifier != "rna_type" and not getattr(p, "is_array", False)
    }
    for auto in (True, False):
        fake = type("Op", (), {"layout": Rows(), **values, "use_auto_max_distance": auto})()
        cls.draw(fake, bpy.context)
        rows = {e[1]: e[2] for e in fake.layout.log if e[0] == "prop"}
        assert "use_auto_max_distance" in rows and rows["use_auto_max_distance"], rows
        assert rows["max_distance"] is (not auto), (auto, rows)
        assert not any(e[0] == "label" and e[1] == "Automatic" for e in fake.layout.log)
