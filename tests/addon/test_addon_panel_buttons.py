"""Every button the sidebar panel draws, pressed with the panel's own arguments, after each way of
making a polygon: vertex selection (Edit Mode), corner indices from a script, corner locations from a
script, Place Decal. A button either works or refuses with our message; it never fails as a bug."""

from sc_harness import in_blender

BUG = "report this bug"
CLICK = "mesh.surface_coords_place_decal_click"


def _recorder():
    """A stand-in for UILayout that records every operator button with the properties the panel sets
    on it (headless Blender has no UI to draw into)."""

    class Layout:
        def __init__(self, log):
            self.log = log
            self.enabled = self.active = True
            self.use_property_split = False

        def operator(self, idname, text="", icon="NONE", **_k):
            props = type("Props", (), {})()
            self.log.append((idname, props))
            return props

        def operator_menu_enum(self, idname, prop, text="", icon="NONE", **_k):
            import bpy

            mod, name = idname.split(".")
            rna = getattr(getattr(bpy.ops, mod), name).get_rna_type()
            for item in rna.properties[prop].enum_items:  # one button per item of the drop-down
                props = type("Props", (), {})()
                setattr(props, prop, item.identifier)
                self.log.append((idname, props))

        def _nothing(self, *a, **k):
            return None

        label = prop = prop_search = separator = menu = template_ID = _nothing

        def _same(self, *a, **k):
            return self

        box = row = column = grid_flow = split = _same

    return Layout


def _panels():
    """The registered panels of our sidebar tab, parents first."""
    import bpy

    got = [c for c in bpy.types.Panel.__subclasses__() if getattr(c, "bl_category", "") == "Surface Coords"]
    return sorted(got, key=lambda c: (bool(getattr(c, "bl_parent_id", "")), getattr(c, "bl_order", 0)))


def panel_buttons(context):
    """[(idname, {property: value})] of every button the panel draws in ``context``."""
    Layout = _recorder()
    log = []
    for cls in _panels():
        if hasattr(cls, "poll") and not cls.poll(context):
            continue
        fake = type("Fake", (), {"layout": Layout(log)})()
        cls.draw(fake, context)
    return [(idname, {k: v for k, v in vars(p).items()}) for idname, p in log]


def press(idname, props):
    """Press one button as the panel does (invoke); returns the result set or our refusal's text."""
    import bpy

    mod, name = idname.split(".")
    op = getattr(getattr(bpy.ops, mod), name)
    if not op.poll():
        return "poll"
    try:
        return op('INVOKE_DEFAULT', **props)
    except RuntimeError as ex:
        msg = str(ex)
        assert BUG not in msg.lower(), f"{idname}({props}) failed as a bug: {msg}"
        return msg


CHANGES = {
    "mesh.surface_coords_set_polygon",
    "mesh.surface_coords_reorder",
    "mesh.surface_coords_place_decal",
    CLICK,  # headless (no event to invoke with) it places at its location, as its redo does
    "mesh.surface_coords_remove_decal",
    "mesh.surface_coords_clear",
}


def _polygon_key(obj):
    """What the buttons act on: the stored polygon's corners in any order (a press that stores another
    polygon, such as Place Decal, brings the other buttons back for it; reordering does not)."""
    me = obj.data
    pts = me.get("surface_coords_corner_points")
    if pts is not None:
        flat = [round(float(x), 9) for x in pts["points"]]
        return repr(sorted(tuple(flat[i : i + 4]) for i in range(0, len(flat), 4)))
    return repr(sorted(int(v) for v in me.get("surface_coords_polygon", [])))


def press_every_button(obj, how, stored=True):
    """Press every button the panel draws, each (with its arguments) once, drawing the panel again after
    each press as Blender does (a press can add buttons: Place Decal adds its Remove button); Clear
    last, since it removes what the others work on. The polygon's own buttons must work; only
    Correspond (it needs two objects) may refuse. ``stored``: the buttons work on the stored polygon
    (in Edit Mode they work on the selection)."""
    import bpy

    pressed = []
    for _ in range(80):
        key = _polygon_key(obj)
        todo = [b for b in panel_buttons(bpy.context) if (b[0], sorted(b[1].items()), key) not in pressed]
        if not todo:
            break
        # the buttons that store another polygon (or none) after those that work on this one
        todo.sort(key=lambda b: (b[0] == "mesh.surface_coords_clear", b[0] in CHANGES))
        idname, props = todo[0]
        pressed.append((idname, sorted(props.items()), key))
        got = press(idname, props)
        if idname == CLICK:
            # headless (no mouse to click with) it places at its location, 0 unless set: it works or
            # refuses with our message (press checks that it is not a bug)
            assert got == {"FINISHED"} or "surface" in str(got).lower(), got
        elif idname != "object.surface_coords_correspond":
            assert got == {"FINISHED"}, (
                f"{how}: {idname}({props}) gave {got!r} after {[p[:2] for p in pressed[:-1]]}"
            )
        if idname == "mesh.surface_coords_clear":
            break
    ids = [b[0] for b in pressed]
    for must in (
        "mesh.surface_coords_compute",
        "mesh.surface_coords_show",
        "mesh.surface_coords_reorder",
        "mesh.surface_coords_decal",
        "mesh.surface_coords_colors",
        "mesh.surface_coords_clear",
        "mesh.surface_coords_place_decal",
        "mesh.surface_coords_remove_decal",
        CLICK,
    ):
        assert must in ids, f"{how}: the panel drew no {must} button"
    assert ids[-1] == "mesh.surface_coords_clear", ids
    # Show was pressed on the placed decal's polygon too
    shown = {p[2] for p in pressed if p[0] == "mesh.surface_coords_show"}
    assert len(shown) >= 2 or not stored, f"{how}: Show pressed on {len(shown)} polygon(s) only: {ids}"
    return pressed


def press_each_button_fresh(make, how):
    """Make the polygon, then press one button; again from a new scene for every button the panel
    draws right after making it (what a user meets first, whatever they click)."""
    import bpy
    import sc_blender as B

    B.reset_scene()
    make()
    buttons = panel_buttons(bpy.context)
    for idname, props in buttons:
        B.reset_scene()
        make()
        got = press(idname, props)
        if idname == CLICK:
            # headless (no mouse to click with) it places at its location, 0 unless set: it works or
            # refuses with our message (press checks that it is not a bug)
            assert got == {"FINISHED"} or "surface" in str(got).lower(), got
        elif idname != "object.surface_coords_correspond":
            assert got == {"FINISHED"}, (
                f"{how}: {idname}({props}) right after making the polygon gave {got!r}"
            )
    return buttons


def _quad(B, ob, r=0.5):
    return [B.nearest_vertex(ob, p) for p in ((-r, -r, 0), (r, -r, 0), (r, r, 0), (-r, r, 0))]


@in_blender
def test_every_panel_button_works_after_a_vertex_selection_in_edit_mode_and_in_object_mode():
    import bpy
    import sc_blender as B

    def selected():
        ob = B.grid(12, 12)
        B.edit_select(ob, _quad(B, ob))
        return ob

    def stored():
        ob = selected()
        assert bpy.ops.mesh.surface_coords_set_polygon() == {"FINISHED"}
        bpy.ops.object.mode_set(mode="OBJECT")
        return ob

    press_each_button_fresh(selected, "selection, Edit Mode")
    press_every_button(selected(), "selection, Edit Mode", stored=False)
    press_each_button_fresh(stored, "selection, Object Mode")
    B.reset_scene()
    press_every_button(stored(), "selection, Object Mode")


@in_blender
def test_every_panel_button_works_after_corner_indices_from_a_script():
    import bpy
    import sc_blender as B

    def make():
        ob = B.grid(12, 12)
        assert bpy.ops.mesh.surface_coords_set_polygon(
            corner_vertices=[{"name": "", "index": v} for v in _quad(B, ob)]
        ) == {"FINISHED"}
        return ob

    press_each_button_fresh(make, "script indices")
    B.reset_scene()
    press_every_button(make(), "script indices")


@in_blender
def test_every_panel_button_works_after_corner_locations_from_a_script():
    import bpy
    import sc_blender as B

    def make():
        ob = B.grid(12, 12)
        locs = [(-0.43, -0.41, 0.05), (0.47, -0.44, 0.0), (0.42, 0.46, -0.03), (-0.45, 0.43, 0.0)]
        assert bpy.ops.mesh.surface_coords_set_polygon(
            corner_locations=[{"name": "", "co": p} for p in locs]
        ) == {"FINISHED"}
        return ob

    press_each_button_fresh(make, "script locations")
    B.reset_scene()
    press_every_button(make(), "script locations")


def _placed_on_a_sphere():
    import bpy
    import sc_blender as B

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)  # new objects appear at the cursor
    ob = B.uv_sphere()
    bpy.context.scene.cursor.location = (0.7, -0.5, 0.5)
    assert bpy.ops.mesh.surface_coords_place_decal(width=0.4, height=0.3) == {"FINISHED"}
    return ob


@in_blender
def test_every_panel_button_works_after_place_decal():
    import sc_blender as B

    press_each_button_fresh(_placed_on_a_sphere, "Place Decal")
    B.reset_scene()
    press_every_button(_placed_on_a_sphere(), "Place Decal")


@in_blender
def test_show_after_place_decal_draws_the_decals_geodesic_sides():
    """The crash on the panel's main path: Show with Draw Sides after Place Decal (a surface-point
    polygon whose coordinates came from the placement) drew sides it did not have."""
    import bpy
    import numpy as np

    ob = _placed_on_a_sphere()
    st = ob.data["surface_coords_placement"].to_dict()
    X = np.array(st["corner_xyz"]).reshape(-1, 3)
    assert bpy.ops.mesh.surface_coords_show('INVOKE_DEFAULT', index=1, switch_viewport=True) == {"FINISHED"}
    helpers = [o for o in bpy.data.objects if o.get("surface_coords_helper") == "sides"]
    assert len(helpers) == 1
    cu = helpers[0].data
    assert len(cu.splines) == 4
    # side i runs from corner i to corner i + 1, on the sphere's surface (world space: the curve is
    # parented with the inverse of the owner's matrix, which is the identity here)
    for i, sp in enumerate(cu.splines):
        co = np.empty(len(sp.points) * 4, np.float32)
        sp.points.foreach_get("co", co)
        co = co.reshape(-1, 4)[:, :3]
        np.testing.assert_allclose(co[0], X[i], atol=1e-5)
        np.testing.assert_allclose(co[-1], X[(i + 1) % 4], atol=1e-5)
        np.testing.assert_allclose(np.linalg.norm(co, axis=1), 1.0, atol=0.01)
        # its length is the decal's side (0.4 wide, 0.3 high, width first)
        length = np.linalg.norm(np.diff(co, axis=0), axis=1).sum()
        np.testing.assert_allclose(length, (0.4, 0.3)[i % 2], rtol=1e-3)


@in_blender
def test_show_skips_sides_it_cannot_trace_with_a_note_and_still_shows_the_coordinate():
    import bpy
    import sc_blender as B
    import sc_userdata as U

    core = B.ext("core")
    _placed_on_a_sphere()
    kept = core.SurfaceCoordinates.sides

    def untraceable(self):
        raise core.MeshError("a side crosses a defect")

    core.SurfaceCoordinates.sides = property(untraceable)
    try:
        res, text = U.capture_reports(lambda: bpy.ops.mesh.surface_coords_show(index=0))
    finally:
        core.SurfaceCoordinates.sides = kept
    assert res == {"FINISHED"}, res
    assert "sides are not drawn: they could not be traced: a side crosses a defect" in text, text
    assert not [o for o in bpy.data.objects if o.get("surface_coords_helper") == "sides"]
    assert "SurfaceCoordPreview" in bpy.context.active_object.data.color_attributes
