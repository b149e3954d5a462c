"""Tooltips and names as Blender writes them: verb labels that leave Blender's own words alone, US English,
script-only properties hidden, a redo panel per operator that shows what a user tunes, subtypes and soft
ranges, a search field for the transferred attribute, one F3 entry per menu, the corner labels in the
Viewport Overlays popover."""

import re

from sc_harness import REPO, in_blender

LABELS = {
    "mesh.surface_coords_decal": "Decal from Polygon",
    "mesh.surface_coords_colors": "Interpolate Corner Colors",
    "mesh.surface_coords_layout": "Unwrap Seamless Quads",
    "mesh.surface_coords_show": "Visualize Coordinate",
    "mesh.surface_coords_place_decal": "Place Decal",
    "object.surface_coords_correspond": "Correspond Surfaces",
}
#: words that mean something else in Blender: Show (unhide), Markers (timeline), Handle (curve handles)
BLENDER_WORDS = re.compile(r"\b(Show|Markers?|Handles?)\b")
BRITISH = re.compile(r"colour|centre|grey|behaviour|neighbour|metre|normalis|visualis", re.I)
#: what each redo panel shows (the operators whose rows do not depend on other settings)
REDO_ROWS = {
    "mesh.surface_coords_compute": {"planar", "tangent", "exact"},
    "mesh.surface_coords_reorder": {"first", "reverse"},
    "mesh.surface_coords_show": {"index", "iso_lines", "draw_sides", "use_material", "switch_viewport"},
    "mesh.surface_coords_decal": {
        "rotation",
        "flip",
        "scale",
        "use_material",
        "image_name",
        "image_path",
        "set_active",
    },
    "mesh.surface_coords_remove_decal": {"decal"},
    "mesh.surface_coords_layout": {"polygons", "columns", "set_active"},
    "object.surface_coords_correspond": {"planar", "tangent", "transfer", "marker_count", "marker_size"},
}
SCRIPT_ONLY = {
    "mesh.surface_coords_compute": {"corner_vertices", "corner_locations"},
    "mesh.surface_coords_set_polygon": {"corner_vertices", "corner_locations"},
    "mesh.surface_coords_place_decal": {"decal", "cursor_read"},
}


def _ours():
    """(idname, operator class) of every registered operator of the extension."""
    import bpy

    for mod in ("mesh", "object"):
        for name in dir(getattr(bpy.ops, mod)):
            if name.startswith("surface_coords_"):
                rna = getattr(getattr(bpy.ops, mod), name).get_rna_type()
                yield f"{mod}.{name}", getattr(bpy.types, rna.identifier)


def _rna(cls):
    """The operator's RNA (its label, description and properties)."""
    import bpy

    mod, name = cls.bl_idname.split(".")
    return getattr(getattr(bpy.ops, mod), name).get_rna_type()


def _props(cls):
    return [p for p in _rna(cls).properties if p.identifier != "rna_type"]


def _redo_rows(cls, context):
    """The properties ``cls.draw`` shows, drawn for an operator holding the default values."""
    from test_addon_interface import Layout

    values = {
        p.identifier: (p.default_array[:] if getattr(p, "is_array", False) else getattr(p, "default", None))
        for p in _props(cls)
    }
    values["corner_colors"] = []
    fake = type(
        "Op",
        (),
        {
            "layout": Layout(),
            "bl_idname": cls.bl_idname,
            "redo_rows": getattr(cls, "redo_rows", ()),
            **values,
        },
    )()
    cls.draw(fake, context)
    return [e for e in fake.layout.log if e[0] in ("prop", "prop_search")]


@in_blender
def test_operator_labels_are_verbs_that_leave_blenders_own_words_alone():
    import bpy

    ops = dict(_ours())
    for idname, label in LABELS.items():
        assert _rna(ops[idname]).name == label, (idname, _rna(ops[idname]).name)
    clash = [
        f"{idname}: {text!r}"
        for idname, cls in ops.items()
        for text in [_rna(cls).name] + [p.name for p in _props(cls)]
        if BLENDER_WORDS.search(text)
    ]
    prefs = bpy.context.preferences.addons["bl_ext.user_default.surface_coords"].preferences
    clash += [f"preferences: {p.name!r}" for p in prefs.bl_rna.properties if BLENDER_WORDS.search(p.name)]
    assert not clash, "labels that mean something else in Blender: " + "; ".join(clash)


@in_blender
def test_every_word_of_the_ui_and_the_manifest_is_us_english():
    import bpy

    texts = []
    for idname, cls in _ours():
        texts.append((idname, _rna(cls).name + " | " + _rna(cls).description))
        for p in _props(cls):
            texts.append((f"{idname}.{p.identifier}", p.name + " | " + p.description))
            for item in getattr(p, "enum_items", []):
                texts.append((f"{idname}.{p.identifier}", item.name + " | " + item.description))
    prefs = bpy.context.preferences.addons["bl_ext.user_default.surface_coords"].preferences
    texts += [
        (f"preferences.{p.identifier}", p.name + " | " + p.description) for p in prefs.bl_rna.properties
    ]
    texts.append(("blender_manifest.toml", (REPO / "blender_manifest.toml").read_text()))
    british = [f"{where}: {text!r}" for where, text in texts if BRITISH.search(text)]
    assert not british, "British spelling: " + "; ".join(british)


@in_blender
def test_script_only_properties_are_hidden_and_never_in_a_redo_panel():
    import bpy
    import sc_blender as B

    ops = dict(_ours())
    for idname, hidden in SCRIPT_ONLY.items():
        rna = _rna(ops[idname])
        for name in hidden:
            assert rna.properties[name].is_hidden and rna.properties[name].is_skip_save, f"{idname}.{name}"
    ob = B.grid(6, 6)
    bpy.context.view_layer.objects.active = ob
    for idname, cls in ops.items():
        if "REGISTER" not in cls.bl_options or all(p.is_hidden for p in _props(cls)):
            continue
        rows = _redo_rows(cls, bpy.context)
        shown = {e[1] for e in rows}
        hidden = {p.identifier for p in _props(cls) if p.is_hidden}
        assert not shown & hidden, f"{idname} shows script-only {shown & hidden}"
        assert rows, f"{idname}'s redo panel shows nothing a user tunes"
        if idname in REDO_ROWS:
            assert shown == REDO_ROWS[idname], (idname, shown)


@in_blender
def test_every_operator_with_a_redo_panel_draws_it_itself():
    missing = [
        idname
        for idname, cls in _ours()
        if "REGISTER" in cls.bl_options and _props(cls) and getattr(cls, "draw", None) is None
    ]
    assert not missing, f"no draw(): Blender would list every property, internals too: {missing}"


@in_blender
def test_subtypes_and_soft_ranges_inside_the_hard_ones():
    import bpy

    ops = dict(_ours())
    prefs = bpy.context.preferences.addons["bl_ext.user_default.surface_coords"].preferences.bl_rna
    assert _rna(ops["object.surface_coords_correspond"]).properties["marker_size"].subtype == "FACTOR"
    assert prefs.properties["marker_size"].subtype == "FACTOR"
    assert prefs.properties["decal_image_size"].subtype == "PIXEL"
    structs = [(idname, _rna(cls)) for idname, cls in ops.items()] + [("preferences", prefs)]
    for where, rna in structs:
        for p in rna.properties:
            if p.type not in ("INT", "FLOAT") or p.identifier == "rna_type":
                continue
            assert p.hard_min <= p.soft_min <= p.soft_max <= p.hard_max, (where, p.identifier)
            if where == "preferences" and p.hard_max - p.hard_min < 1e6:
                assert (p.soft_min, p.soft_max) != (p.hard_min, p.hard_max), (
                    f"preferences.{p.identifier}: the slider spans the whole hard range"
                )


@in_blender
def test_transfer_is_a_search_over_the_to_objects_attributes():
    import bpy
    import sc_blender as B

    B.grid(6, 6, name="From")
    dst = B.grid(6, 6, name="To")
    bpy.context.view_layer.objects.active = dst
    rows = _redo_rows(bpy.types.OBJECT_OT_surface_coords_correspond, bpy.context)
    assert ("prop_search", "transfer") in [(e[0], e[1]) for e in rows], rows


@in_blender
def test_each_menu_holds_each_operator_once_and_the_select_menu_none():
    import bpy
    import sc_blender as B
    from test_addon_interface import Layout

    menus = B.ext("addon.ui.menus")
    select = bpy.types.VIEW3D_MT_select_edit_mesh._dyn_ui_initialize()
    assert not [f for f in select if f.__module__ == menus.__name__], "Set Polygon does not select"
    ob = B.grid(6, 6)
    for mode in ("EDIT", "OBJECT"):
        bpy.ops.object.mode_set(mode=mode)
        for menu, fn in menus.MENUS:
            fake = type("Fake", (), {"layout": Layout()})()
            fn(fake, bpy.context)
            entries = [e[1] for e in fake.layout.log if e[0] == "operator"]
            if any(e[0] == "menu" for e in fake.layout.log):
                sub = type("Fake", (), {"layout": Layout(), "bl_idname": ""})()
                menus.VIEW3D_MT_surface_coords.draw(sub, bpy.context)
                entries += [e[1] for e in sub.layout.log if e[0] == "operator"]
            twice = {e for e in entries if entries.count(e) > 1}
            assert not twice, f"{menu} in {mode} mode lists {twice} twice (F3 shows each path)"
    del ob


@in_blender
def test_corner_labels_are_in_the_viewport_overlays_popover_not_the_sidebar():
    import bpy
    import sc_blender as B
    from test_addon_interface import Layout, panel_log

    overlay = B.ext("addon.ui.overlay")
    assert overlay.draw_overlay_toggle in bpy.types.VIEW3D_PT_overlay._dyn_ui_initialize()
    fake = type("Fake", (), {"layout": Layout()})()
    overlay.draw_overlay_toggle(fake, bpy.context)
    assert ("prop", "surface_coords_show_corners") in [e[:2] for e in fake.layout.log]
    B.grid(6, 6)
    assert "surface_coords_show_corners" not in [e[1] for e in panel_log() if e[0] == "prop"]
    assert "draw_header" not in bpy.types.VIEW3D_PT_surface_coords.__dict__


@in_blender
def test_place_decal_reads_the_cursor_once_and_keeps_at_3d_cursor_ticked():
    import bpy
    import numpy as np
    import sc_blender as B

    base = bpy.types.MESH_OT_surface_coords_place_decal
    seen = {}

    def execute(self, context):
        result = super(type(self), self).execute(context)
        seen.update(use_cursor=self.use_cursor, cursor_read=self.cursor_read, location=tuple(self.location))
        return result

    # a copy of the operator class, not a subclass: Blender keeps one Python class per registered RNA type
    ns = {k: v for k, v in base.__dict__.items() if k not in ("bl_rna", "__dict__", "__weakref__", "poll")}
    ns.update(bl_idname="mesh.surface_coords_place_decal_probe", execute=execute)
    probe = type("MESH_OT_surface_coords_place_decal_probe", base.__bases__, ns)
    bpy.utils.register_class(probe)
    try:
        ob = B.grid(12, 12)
        bpy.context.scene.cursor.location = (0.1, 0.05, 0.0)
        assert bpy.ops.mesh.surface_coords_place_decal_probe(width=0.6, height=0.4, use_material=False) == {
            "FINISHED"
        }
        assert seen["use_cursor"] and seen["cursor_read"], f"At 3D Cursor stays ticked: {seen}"
        np.testing.assert_allclose(seen["location"], (0.1, 0.05, 0.0), atol=1e-6)
        # a redo (the same properties) places at the cursor as read, not where the cursor is now
        bpy.context.scene.cursor.location = (0.5, 0.5, 0.0)
        again = bpy.ops.mesh.surface_coords_place_decal(
            width=0.6, height=0.4, use_material=False, cursor_read=True, location=seen["location"], decal=0
        )
        assert again == {"FINISHED"}
        st = ob.data["surface_coords_placement"].to_dict()
        np.testing.assert_allclose(st["location"], (0.1, 0.05, 0.0), atol=1e-6)
    finally:
        bpy.utils.unregister_class(probe)


@in_blender
def test_the_panels_buttons_are_verbs_too():
    import bpy
    import sc_blender as B
    from test_addon_interface import panel_log

    ob = B.grid(10, 10)
    B.edit_select(ob, [0, 9, 99, 90])
    assert bpy.ops.mesh.surface_coords_set_polygon() == {"FINISHED"}
    texts = [e[2] for e in panel_log() if e[0] == "operator"] + [e[1] for e in panel_log() if e[0] == "label"]
    for want in ("Make Active Corner First", "Rotate Corners", "Decal from Polygon", "Interpolate Colors"):
        assert want in texts, (want, texts)
    clash = [t for t in texts if BLENDER_WORDS.search(t) or t in ("Active First", "Next First")]
    assert not clash, clash
