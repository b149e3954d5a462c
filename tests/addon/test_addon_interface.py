"""Feeling like part of Blender: menus, overlay data, reorder, panel state, poll messages,
remembered settings, labels and reports, From/To wording, per-platform preferences, undo from Edit Mode."""

import pytest
from sc_harness import in_blender

OPS = [
    "mesh.surface_coords_set_polygon",
    "mesh.surface_coords_compute",
    "mesh.surface_coords_reorder",
    "mesh.surface_coords_show",
    "mesh.surface_coords_decal",
    "mesh.surface_coords_colors",
    "object.surface_coords_correspond",
    "mesh.surface_coords_clear",
]


class Layout:
    """Records what a panel or menu draws (headless Blender has no UI to draw into)."""

    def __init__(self, log=None):
        self.log = [] if log is None else log
        self.enabled = True
        self.active = True
        self.use_property_split = False

    def label(self, text="", icon="NONE"):
        self.log.append(("label", text, icon))

    def operator(self, idname, text="", icon="NONE"):
        props = type("Props", (), {})()
        self.log.append(("operator", idname, text, icon, props))
        return props

    def operator_menu_enum(self, idname, prop, text="", icon="NONE"):
        self.log.append(("menu_enum", idname, prop, icon))

    def menu(self, idname, text="", icon="NONE"):
        self.log.append(("menu", idname, icon))

    def prop(self, data, name, text=None, icon="NONE", **k):
        self.log.append(("prop", name, icon))

    def prop_search(self, *a, **k):
        self.log.append(("prop_search",) + a[1:2])

    def separator(self, **k):
        pass

    def template_ID(self, data, name, **k):
        self.log.append(("template_ID", name))

    def box(self):
        return self

    def row(self, align=False, **k):
        return self

    def column(self, align=False, heading="", **k):
        return self

    def grid_flow(self, **k):
        return self


def draw(cls, context=None, method="draw"):
    import bpy

    fake = type("Fake", (), {"layout": Layout(), "bl_idname": getattr(cls, "bl_idname", "")})()
    getattr(cls, method)(fake, context or bpy.context)
    return fake.layout.log


def labels(log):
    return [e[1] for e in log if e[0] == "label"]


def operators(log):
    return [e[1] for e in log if e[0] == "operator"]


def panel_log(context=None):
    import bpy

    log = []
    for name in (
        "VIEW3D_PT_surface_coords",
        "VIEW3D_PT_surface_coords_polygon",
        "VIEW3D_PT_surface_coords_coordinates",
        "VIEW3D_PT_surface_coords_applications",
    ):
        cls = getattr(bpy.types, name)
        if cls.poll(context or bpy.context):
            log += draw(cls, context)
    return log


def _quad(B, ob, r=0.6):
    return [B.nearest_vertex(ob, p) for p in ((-r, -r, 0), (r, -r, 0), (r, r, 0), (-r, r, 0))]


# --- 1. findable ------------------------------------------------------------------------------------


@in_blender
def test_menus_hold_the_operators_where_a_user_looks():
    import bpy
    import sc_blender as B

    ui = B.ext("addon.ui.menus")
    where = {}
    for menu, fn in ui.MENUS:
        funcs = getattr(bpy.types, menu)._dyn_ui_initialize()
        assert fn in funcs, f"{menu} has no Surface Coords entry"
        fake = type("Fake", (), {"layout": Layout()})()
        fn(fake, bpy.context)
        where[menu] = [e[1] for e in fake.layout.log if e[0] in ("operator", "menu")]
    assert "mesh.surface_coords_set_polygon" in where["VIEW3D_MT_edit_mesh_vertices"]
    assert "mesh.surface_coords_set_polygon" in where["VIEW3D_MT_edit_mesh_context_menu"]
    assert "VIEW3D_MT_select_edit_mesh" not in where, "the Select menu selects: no Set Polygon there"
    assert "mesh.surface_coords_decal" in where["VIEW3D_MT_uv_map"]
    assert "object.surface_coords_correspond" in where["VIEW3D_MT_object"]
    assert "VIEW3D_MT_surface_coords" in where["VIEW3D_MT_edit_mesh_vertices"]
    ob = B.grid(6, 6)
    B.edit_select(ob, [0, 1, 2])
    edit = operators(draw(bpy.types.VIEW3D_MT_surface_coords))
    bpy.ops.object.mode_set(mode="OBJECT")
    obj = operators(draw(bpy.types.VIEW3D_MT_surface_coords))
    direct = {op for entries in where.values() for op in entries}
    assert set(edit) | set(obj) | direct >= set(OPS)
    registered = {
        f"{mod}.{name}"
        for mod in ("mesh", "object")
        for name in dir(getattr(bpy.ops, mod))
        if name.startswith("surface_coords_")
        # an internal operator (the image drop's) is run by Blender, never searched for
        and "INTERNAL" not in getattr(getattr(bpy.types, f"{mod.upper()}_OT_{name}"), "bl_options", ())
    }
    assert registered <= set(edit) | set(obj) | direct, (
        f"not in any menu (F3 cannot find): {registered - set(edit) - set(obj) - direct}"
    )
    # each parent menu holds them once (directly), not a second time in the submenu (F3 lists each path)
    assert "object.surface_coords_correspond" not in obj and "mesh.surface_coords_set_polygon" not in edit


@in_blender
def test_every_icon_used_exists_in_this_blender():
    import bpy
    import sc_blender as B

    ui = B.ext("addon.ui.panel")
    valid = set(bpy.types.UILayout.bl_rna.functions["operator"].parameters["icon"].enum_items.keys())
    used = (
        set(ui.ICONS.values())
        | set(ui.STATE_ICONS.values())
        | {"ERROR", "LOOP_BACK", "SORTBYEXT", "FORWARD", "PIVOT_ACTIVE", "MESH_DATA"}
    )
    assert used <= valid, used - valid
    assert ui.ICONS["mesh.surface_coords_compute"] != "PLAY"


# --- 2. which corner is which -----------------------------------------------------------------------


@in_blender
def test_no_overlay_headless_and_corner_labels_follow_the_stored_order():
    import bpy
    import numpy as np
    import sc_blender as B

    ov = B.ext("addon.ui.overlay")
    assert bpy.app.background and not ov.is_drawing(), "nothing may be drawn without a window"
    ob = B.grid(10, 10)
    ob.location = (1.0, 2.0, 0.0)
    bpy.context.view_layer.update()
    c = _quad(B, ob)
    B.edit_select(ob, c)
    bpy.ops.mesh.surface_coords_set_polygon()
    pts = ov.corner_points(ob)  # Edit Mode: read from the edit mesh
    assert [(k, v) for k, v, _ in pts] == list(enumerate(c))
    saved = ov.SCAN_LIMIT
    try:
        ov.SCAN_LIMIT = 0  # the big-mesh path: only the stored corners are read
        assert [(k, v) for k, v, _ in ov.corner_points(ob)] == list(enumerate(c))
    finally:
        ov.SCAN_LIMIT = saved
    bpy.ops.object.mode_set(mode="OBJECT")
    pts = ov.corner_points(ob)
    assert [(k, v) for k, v, _ in pts] == list(enumerate(c))
    assert np.allclose([w for _, _, w in pts], B.positions(ob, world=True)[c])
    ob.shape_key_add(name="Basis")
    key = ob.shape_key_add(name="Lift")
    key.data[c[0]].co.z += 0.5
    key.value = 1.0
    bpy.context.view_layer.update()
    pts = ov.corner_points(ob)  # labels sit where the viewport shows the corner
    assert abs(pts[0][2][2] - 0.5) < 1e-6 and abs(pts[1][2][2]) < 1e-6
    # arrow heads point from corner k to corner k+1
    xy = np.array([(0, 0), (100, 0), (100, 100), (0, 100)], float)
    segs = ov.direction_marks(xy, size=10)
    assert len(segs) == 4 * 3
    for k in range(4):
        a, b = xy[k], xy[(k + 1) % 4]
        d = (b - a) / np.linalg.norm(b - a)
        heads = [s for s in segs if np.allclose(s[0], (a + b) / 2)]
        assert len(heads) == 2 and all(np.dot(s[0] - s[1], d) > 0 for s in heads)


@in_blender
def test_reorder_picks_the_first_corner_and_flips_direction_without_recomputing():
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    core = B.ext("core")
    coords = B.ext("addon.coords")
    polygon_state = B.ext("addon.ui.polygon_state")
    ob = B.grid(14, 14)
    c = [
        B.nearest_vertex(ob, p)
        for p in ((-0.6, -0.6, 0), (0.6, -0.5, 0), (0.5, 0.6, 0), (-0.5, 0.5, 0), (-0.7, 0, 0))
    ]
    B.edit_select(ob, c)
    bpy.ops.mesh.surface_coords_show(index=0)
    bpy.ops.object.mode_set(mode="OBJECT")
    computed = coords.stats["computed"]
    res, text = U.capture_reports(lambda: bpy.ops.mesh.surface_coords_reorder(first=2))
    assert res == {"FINISHED"}
    want = c[2:] + c[:2]
    assert f"0: v{want[0]}, 1: v{want[1]}" in text, text
    vals = B.attr(ob, "surface_coord_corner")[0].ravel()
    assert [int(vals[v]) for v in want] == [0, 1, 2, 3, 4]
    ref = core.surface_coordinates(B.positions(ob, True), B.triangles(ob), want)
    got = np.stack([B.attr(ob, f"surface_coord_{i}")[0].ravel() for i in range(5)], 1)
    assert np.allclose(got[ref.vertices], ref.weights, atol=1e-6)
    assert polygon_state.status(ob).state == "current"
    assert bpy.ops.mesh.surface_coords_reorder(first=0, reverse=True) == {"FINISHED"}
    rev = [want[0]] + want[1:][::-1]
    vals = B.attr(ob, "surface_coord_corner")[0].ravel()
    assert [int(vals[v]) for v in rev] == [0, 1, 2, 3, 4]
    ref = core.surface_coordinates(B.positions(ob, True), B.triangles(ob), rev)
    got = np.stack([B.attr(ob, f"surface_coord_{i}")[0].ravel() for i in range(5)], 1)
    assert np.allclose(got[ref.vertices], ref.weights, atol=1e-6)
    # Edit Mode: the active (last clicked) vertex becomes corner 0
    import bmesh

    B.edit_select(ob, [])
    bm = bmesh.from_edit_mesh(ob.data)
    bm.verts.ensure_lookup_table()
    v = bm.verts[rev[3]]
    v.select = True
    bm.select_history.add(v)
    bmesh.update_edit_mesh(ob.data)
    assert bpy.ops.mesh.surface_coords_reorder() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    vals = B.attr(ob, "surface_coord_corner")[0].ravel()
    assert int(vals[rev[3]]) == 0 and int(vals[rev[4]]) == 1
    assert bpy.ops.mesh.surface_coords_reorder(first=2) == {"FINISHED"}  # back to rev
    st = ob.data["surface_coords"]
    sides = np.asarray(list(st["sides"])).reshape(-1, 3)
    first_len = st["side_lengths"][0]
    V = B.positions(ob, True)
    assert np.allclose(sides[0], V[rev[0]], atol=1e-5) and np.allclose(
        sides[first_len - 1], V[rev[1]], atol=1e-5
    )
    assert coords.stats["computed"] == computed, "reordering must not recompute"


@in_blender
def test_compute_report_names_the_corners():
    import bpy
    import sc_blender as B
    import sc_userdata as U

    ob = B.grid(10, 10)
    c = _quad(B, ob)
    B.edit_select(ob, c)
    res, text = U.capture_reports(bpy.ops.mesh.surface_coords_compute)
    assert res == {"FINISHED"}
    assert f"0: v{c[0]}, 1: v{c[1]}, 2: v{c[2]}, 3: v{c[3]}" in text, text
    assert "Mean Value, Project" in text and "mean_value" not in text, text


# --- 3. state the panel can trust ---------------------------------------------------------------------


@in_blender
def test_panel_shows_the_stored_polygon_and_whether_coordinates_are_up_to_date():
    import bpy
    import sc_blender as B

    ob = B.grid(10, 10)
    log = panel_log()
    assert "No polygon stored" in labels(log)
    c = _quad(B, ob)
    B.edit_select(ob, c)
    assert "Selected: 4 vertices, 4 clicked in order" in labels(panel_log())
    bpy.ops.mesh.surface_coords_compute()
    log = panel_log()  # Edit Mode
    assert "4 corners stored" in labels(log) and f"0: v{c[0]}" in labels(log)
    assert "Computed for this polygon (edits are checked when run)" in labels(log)
    bpy.ops.object.mode_set(mode="OBJECT")
    log = panel_log()
    assert "Up to date" in labels(log)
    assert "Mean Value, Project" in labels(log), labels(log)
    assert operators(log).count("mesh.surface_coords_show") == 4
    B.edit_select(ob, c[:3])  # a new, smaller polygon: the old state is not shown
    bpy.ops.mesh.surface_coords_set_polygon()
    bpy.ops.object.mode_set(mode="OBJECT")
    log = panel_log()
    assert "3 corners stored" in labels(log) and "4 corners stored" not in labels(log)
    assert "Out of date: computed for another polygon" in labels(log)
    assert operators(log).count("mesh.surface_coords_show") == 3
    bpy.ops.mesh.surface_coords_compute()
    assert "Up to date" in labels(panel_log())
    ob.data.vertices[B.nearest_vertex(ob, (0, 0, 0))].co.z += 0.1
    ob.data.update()
    bpy.context.view_layer.update()  # what the UI does before it redraws
    assert "Out of date: the mesh changed" in labels(panel_log())
    bpy.ops.mesh.surface_coords_compute()
    assert "Up to date" in labels(panel_log())
    ob.modifiers.new("Subdivision", "SUBSURF")
    bpy.context.view_layer.update()
    assert "Cannot compute: a modifier changes the topology" in labels(panel_log())
    bpy.ops.mesh.surface_coords_clear()
    ob.modifiers.clear()
    bpy.context.view_layer.update()
    assert "No polygon stored" in labels(panel_log())


# --- 4. poll says why ---------------------------------------------------------------------------------


@in_blender
def test_poll_refuses_with_a_message_what_can_be_known_before_running():
    import bpy
    import sc_blender as B

    ob = B.grid(8, 8)
    B.activate(ob)
    for op in ("decal", "colors", "show", "reorder"):
        assert not getattr(bpy.ops.mesh, f"surface_coords_{op}").poll(), op
        B.expect_error(getattr(bpy.ops.mesh, f"surface_coords_{op}"), "has no polygon yet", "shift-click")
    # Compute takes the corners from a script too (poll cannot see them): it says the same when run
    assert bpy.ops.mesh.surface_coords_compute.poll()
    B.expect_error(bpy.ops.mesh.surface_coords_compute, "has no polygon yet", "shift-click")
    # a script that writes the corner attribute is seen at once (no depsgraph update needed)
    import numpy as np

    a = ob.data.attributes.new("surface_coord_corner", "INT", "POINT")
    vals = np.full(len(ob.data.vertices), -1, np.int32)
    a.data.foreach_set("value", vals)
    assert not bpy.ops.mesh.surface_coords_show.poll()
    vals[[0, 4, 40]] = [0, 1, 2]
    a.data.foreach_set("value", vals)
    assert bpy.ops.mesh.surface_coords_show.poll()
    ob.data.attributes.remove(ob.data.attributes["surface_coord_corner"])
    assert not bpy.ops.mesh.surface_coords_show.poll()
    B.edit_select(ob, [0, 1])
    assert not bpy.ops.mesh.surface_coords_set_polygon.poll()
    B.expect_error(bpy.ops.mesh.surface_coords_set_polygon, "select 3 or more corners")
    assert bpy.ops.mesh.surface_coords_show.poll(), "a selection in Edit Mode may be a polygon"
    bpy.ops.object.mode_set(mode="OBJECT")
    B.grid(8, 8, name="Other")
    assert not bpy.ops.object.surface_coords_correspond.poll()
    B.expect_error(bpy.ops.object.surface_coords_correspond, "select exactly two mesh objects", "from", "to")
    ob.select_set(True)
    B.expect_error(bpy.ops.object.surface_coords_correspond, "give 'grid' a polygon first")
    assert bpy.ops.mesh.surface_coords_clear.poll()
    # the panel no longer greys Correspond by hand: the operator's poll does (with its tooltip)
    log = panel_log()
    assert "object.surface_coords_correspond" in operators(log)


# --- 5. remembered settings ---------------------------------------------------------------------------


@in_blender
def test_only_settings_a_user_wants_remembered_are_remembered():
    import bpy
    import numpy as np
    import sc_blender as B

    skip = {
        "mesh.surface_coords_compute": {"exact", "planar", "tangent"},
        "mesh.surface_coords_colors": {"source", "corner_colors", "color_attribute", "attribute", "output"},
        "mesh.surface_coords_show": {"index", "switch_viewport", "iso_lines", "draw_sides"},
        "mesh.surface_coords_decal": {"image_name", "image_path", "rotation", "flip"},
        "object.surface_coords_correspond": {"transfer", "planar", "tangent", "marker_count", "marker_size"},
        "mesh.surface_coords_reorder": {"first", "reverse"},
    }
    for idname, props in skip.items():
        mod, name = idname.split(".")
        rna = getattr(getattr(bpy.ops, mod), name).get_rna_type()
        for p in props:
            assert rna.properties[p].is_skip_save, f"{idname}.{p} is remembered"
    # behaviour: a 4-corner palette must not make Colors fail on a pentagon next time
    ob = B.grid(12, 12)
    B.edit_select(ob, _quad(B, ob))
    four = [{"name": "", "color": c} for c in [(1, 0, 0, 1), (0, 1, 0, 1), (0, 0, 1, 1), (1, 1, 1, 1)]]
    assert bpy.ops.mesh.surface_coords_colors(corner_colors=four) == {"FINISHED"}
    five = [B.nearest_vertex(ob, (0.6 * np.cos(t), 0.6 * np.sin(t), 0)) for t in np.arange(5) * 2 * np.pi / 5]
    B.edit_select(ob, five)
    assert bpy.ops.mesh.surface_coords_colors() == {"FINISHED"}
    assert bpy.ops.mesh.surface_coords_compute(exact=True) == {"FINISHED"}
    assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}
    assert ob.data["surface_coords"]["exact"] is False or ob.data["surface_coords"]["exact"] == 0
    last = bpy.context.window_manager.operator_properties_last("mesh.surface_coords_colors")
    assert len(last.corner_colors) == 0


# --- 6. words and looks -------------------------------------------------------------------------------


@in_blender
def test_labels_spelling_subpanels_and_clear_report():
    import bpy
    import sc_blender as B
    import sc_userdata as U

    ui = B.ext("addon.ui.panel")
    assert bpy.ops.mesh.surface_coords_colors.get_rna_type().name == "Interpolate Corner Colors"
    for cls in (
        bpy.types.VIEW3D_PT_surface_coords_polygon,
        bpy.types.VIEW3D_PT_surface_coords_coordinates,
        bpy.types.VIEW3D_PT_surface_coords_applications,
    ):
        assert cls.bl_parent_id == "VIEW3D_PT_surface_coords"
    for idname in OPS:
        mod, name = idname.split(".")
        rna = getattr(getattr(bpy.ops, mod), name).get_rna_type()
        text = rna.name + " " + rna.description + " ".join(p.name + p.description for p in rna.properties)
        assert "olour" not in text, f"{idname}: British spelling in the UI"
    assert hasattr(B.ext("addon.ops.clear").MESH_OT_surface_coords_clear, "invoke"), "Clear must ask first"
    ob = B.grid(10, 10)
    B.edit_select(ob, _quad(B, ob))
    bpy.ops.mesh.surface_coords_show()
    bpy.ops.object.mode_set(mode="OBJECT")
    res, text = U.capture_reports(bpy.ops.mesh.surface_coords_clear)
    assert res == {"FINISHED"}
    assert (
        "Removed from 'Grid'" in text and "surface_coord_0" in text and "Grid.SurfaceCoords.sides" in text
    ), text
    res, text = U.capture_reports(bpy.ops.mesh.surface_coords_clear)
    assert "Nothing to clear on 'Grid'" in text, text
    # errors: the first sentence says what to do and fits the status bar
    B.edit_select(ob, [0, 1])
    msg = B.expect_error(bpy.ops.mesh.surface_coords_compute, "too few corners")
    first = msg.replace("Error: ", "").split(":")[0]
    assert first.lower().startswith("select") and len(first) < 80, msg
    # the engine's refusals get the same shape: what to do, then the engine's words
    bpy.ops.object.mode_set(mode="OBJECT")
    sphere = B.uv_sphere(16, 8)
    co = B.positions(sphere)
    import numpy as np

    eq = np.flatnonzero(np.abs(co[:, 2]) < 1e-4)
    eq = eq[np.argsort(np.arctan2(co[eq, 1], co[eq, 0]))]
    B.edit_select(sphere, eq[::4])
    msg = B.expect_error(bpy.ops.mesh.surface_coords_compute, "pick other corners: ")
    assert msg.replace("Error: ", "").startswith("Pick other corners: "), msg
    del ui


# --- 7. correspondence wording ------------------------------------------------------------------------


@in_blender
def test_correspondence_reads_from_and_to_in_panel_and_report():
    import bpy
    import sc_blender as B
    import sc_userdata as U

    src = B.grid(10, 10, name="Flat")
    dst = B.grid(10, 10, name="Bent")
    dst.location = (3, 0, 0)
    for ob in (src, dst):
        B.edit_select(ob, _quad(B, ob))
        bpy.ops.mesh.surface_coords_set_polygon()
        bpy.ops.object.mode_set(mode="OBJECT")
    B.activate(src)
    dst.select_set(True)
    bpy.context.view_layer.objects.active = dst
    log = panel_log()
    assert "From: Flat" in labels(log) and "To: Bent (active)" in labels(log)
    rna = bpy.ops.object.surface_coords_correspond.get_rna_type()
    assert "(From)" in rna.description and "(To)" in rna.description
    res, text = U.capture_reports(lambda: bpy.ops.object.surface_coords_correspond(marker_count=0))
    assert res == {"FINISHED"}
    assert "of 'Flat' (From) mapped onto 'Bent' (To)" in text, text


# --- 9. worker processes preference ------------------------------------------------------------------


@in_blender
def test_worker_processes_preference_is_automatic_by_default_on_every_platform():
    """Automatic (every core) by default, shown on every platform (the workers are spawned
    interpreters, not forks); the count is editable only when Automatic is off."""
    import bpy
    import sc_blender as B

    prefs_mod = B.ext("addon.preferences")
    prefs = bpy.context.preferences.addons[B.PKG].preferences
    assert prefs.workers_automatic is True
    assert prefs_mod.read(bpy.context).workers is None  # core's "Automatic"
    fake = type("Fake", (), {"layout": Layout()})()
    prefs_mod.SurfaceCoordsPreferences.draw(_Bound(prefs, fake.layout), bpy.context)
    assert ("prop", "workers_automatic", "NONE") in fake.layout.log
    assert ("prop", "workers", "NONE") in fake.layout.log
    assert fake.layout.enabled is False  # the count row, while Automatic
    prefs.workers_automatic = False
    prefs.workers = 3
    try:
        assert prefs_mod.read(bpy.context).workers == 3
    finally:
        prefs.property_unset("workers_automatic")
        prefs.property_unset("workers")


class _Bound:
    """The preferences object with a recording layout (draw reads ``self.layout``)."""

    def __init__(self, prefs, layout):
        self._prefs, self.layout = prefs, layout

    def __getattr__(self, name):
        return getattr(self._prefs, name)


# --- 10. undo from Edit Mode --------------------------------------------------------------------------


@pytest.mark.parametrize("op", ["show", "decal", "colors", "compute", "reorder"])
@in_blender
def test_one_undo_from_edit_mode_removes_everything_the_operator_added(op):
    """Headless bpy crashes when an operator is called with undo=True in Edit Mode, so the undo step the
    UNDO flag pushes after the operator is pushed here by ed.undo_push, as Blender does (ED_undo_push
    with the operator's name), and one ed.undo() must then restore all data as it was, in Edit Mode."""
    import bpy
    import sc_blender as B
    import sc_userdata as U

    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    ob = B.grid(10, 10)
    ob.data.materials.append(bpy.data.materials.new("Skin"))
    c = _quad(B, ob)
    if op == "reorder":
        B.edit_select(ob, c)
        bpy.ops.mesh.surface_coords_compute()
    B.edit_select(ob, c)
    with bpy.context.temp_override(window=win, area=area, region=region):
        bpy.ops.ed.undo_push(message="selection")
        before = U.user_data()
        kw = {"first": 1} if op == "reorder" else {}
        assert getattr(bpy.ops.mesh, f"surface_coords_{op}")(**kw) == {"FINISHED"}
        assert bpy.context.active_object.mode == "EDIT"
        after = U.user_data()
        assert U.diff(before, after), "the operator changed nothing: the test would prove nothing"
        bpy.ops.ed.undo_push(message=getattr(bpy.ops.mesh, f"surface_coords_{op}").get_rna_type().name)
        assert bpy.ops.ed.undo() == {"FINISHED"}
    assert bpy.context.active_object.mode == "EDIT"
    U.assert_same(before, U.user_data())


@in_blender
def test_decal_redo_panels_show_the_material_and_image_rows():
    """Decal from Polygon and Place Decal draw the same material / image / active-UV rows in their redo
    panels (one shared drawing), each with its own settings around them."""
    import bpy

    for cls, own in (
        (bpy.types.MESH_OT_surface_coords_decal, {"rotation", "scale"}),
        (bpy.types.MESH_OT_surface_coords_place_decal, {"width", "offset", "handle", "max_distance"}),
    ):
        fake = type(
            "Op",
            (),
            {
                "layout": Layout(),
                "use_material": True,
                "use_cursor": True,
                "max_distance": 0.0,
                "use_auto_max_distance": True,
                "shape": "RECTANGLE",
                "output": "MATERIAL",
                "image_name": "",
                "image_path": "",
                "bl_idname": cls.bl_idname,
            },
        )()
        cls.draw(fake, bpy.context)
        names = [e[1] for e in fake.layout.log if e[0] in ("prop", "prop_search")]
        assert {"use_material", "image_name", "image_path", "set_active"} <= set(names), names
        assert own <= set(names), names
