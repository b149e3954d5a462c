"""The first image decal from the panel: Place Decal comes first (its image field and buttons before
Clear, its sub-panel open and first, the advanced sub-panels closed), invoked from the panel it uses the
panel's image or opens the file browser (images only, thumbnails), and the image it placed is the one the
field shows next time; from a script it keeps its arguments' meaning (the grid when none is given).

Headless Blender has no window: the file browser call is recorded by a stand-in window manager."""

from sc_harness import in_blender


class _Layout:
    def __init__(self, log):
        self.log = log
        self.enabled = self.active = True
        self.use_property_split = False

    def operator(self, idname, text="", icon="NONE", **_k):
        self.log.append(("operator", idname, text))
        return type("Props", (), {})()

    def template_ID(self, data, prop, **k):
        self.log.append(("template_ID", prop, k.get("open")))

    def prop(self, data, prop, **_k):
        self.log.append(("prop", prop))

    def label(self, text="", **_k):
        self.log.append(("label", text))

    def _same(self, *a, **k):
        return self

    column = row = box = grid_flow = _same

    def _nothing(self, *a, **k):
        return None

    separator = menu = prop_search = operator_menu_enum = _nothing


@in_blender
def test_the_panel_starts_with_the_image_field_and_place_decal_and_closes_the_advanced_sub_panels():
    import bpy
    import sc_blender as B

    B.grid(10, 10)
    log = []
    fake = type("Fake", (), {"layout": _Layout(log)})()
    bpy.types.VIEW3D_PT_surface_coords.draw(fake, bpy.context)
    kinds = [e for e in log if e[0] in ("operator", "template_ID")]
    assert kinds[0] == ("template_ID", "surface_coords_decal_image", "image.open")
    assert [e[1] for e in kinds[1:3]] == [
        "mesh.surface_coords_place_decal",
        "mesh.surface_coords_place_decal_click",
    ]
    ops = [e[1] for e in kinds if e[0] == "operator"]
    assert ops[-1] == "mesh.surface_coords_clear" and ops[0] != "mesh.surface_coords_clear"
    subs = [
        c
        for c in bpy.types.Panel.__subclasses__()
        if getattr(c, "bl_parent_id", "") == "VIEW3D_PT_surface_coords"
    ]
    first = min(subs, key=lambda c: getattr(c, "bl_order", 0))
    assert first.__name__ == "VIEW3D_PT_surface_coords_placement" and "DEFAULT_CLOSED" not in getattr(
        first, "bl_options", set()
    )
    others = [c for c in subs if c is not first]
    assert len(others) >= 3
    for c in others:
        assert "DEFAULT_CLOSED" in c.bl_options and c.bl_order > first.bl_order, c.__name__


def _fake_op(**given):
    """What decal_image.invoke reads of Place Decal: its image arguments and whether they were set."""
    calls = []

    class Props:
        def is_property_set(self, name):
            return name in given

    class Op:
        image_name = given.get("image_name", "")
        image_path = given.get("image_path", "")
        from_panel = False
        properties = Props()

        def execute(self, context):
            calls.append(("execute", self.image_name, self.image_path))
            return {"FINISHED"}

    return Op(), calls


@in_blender
def test_invoked_place_decal_takes_the_panels_image_or_opens_the_file_browser_with_thumbnails():
    import bpy
    import sc_blender as B

    mod = B.ext("addon.ops.decal_image")
    ops = B.ext("addon.ops.base")
    calls = []

    class WM:
        def fileselect_add(self, op):
            calls.append(("fileselect_add", op))

    class Ctx:
        window = ("window",)
        window_manager = WM()
        scene = bpy.context.scene

    real = ops.has_window
    ops.has_window = lambda context: isinstance(context, Ctx) or real(context)
    try:
        # no image in the panel: the file browser
        bpy.context.scene.surface_coords_decal_image = None
        op, ran = _fake_op()
        assert mod.invoke(op, Ctx(), None) == {"RUNNING_MODAL"}
        assert calls == [("fileselect_add", op)] and not ran and op.from_panel
        # the panel's image: placed with it, no browser
        logo = bpy.data.images.new("Logo", 8, 8)
        bpy.context.scene.surface_coords_decal_image = logo
        op, ran = _fake_op()
        assert mod.invoke(op, Ctx(), None) == {"FINISHED"} and ran == [("execute", "Logo", "")]
        # an image given as an argument wins over the panel's
        op, ran = _fake_op(image_path="//other.png")
        assert mod.invoke(op, Ctx(), None) == {"FINISHED"} and ran == [("execute", "", "//other.png")]
        assert len(calls) == 1
    finally:
        ops.has_window = real
    # the browser's own settings: images and folders only, thumbnails
    rna = bpy.ops.mesh.surface_coords_place_decal.get_rna_type().properties
    assert rna["display_type"].default == "FILE_IMGDISPLAY"
    assert rna["filter_image"].default and rna["filter_folder"].default
    for p in ("filepath", "filter_image", "filter_folder", "display_type", "from_panel"):
        assert rna[p].is_hidden and rna[p].is_skip_save, p


@in_blender
def test_the_picked_file_is_placed_and_remembered_and_scripts_keep_the_grid():
    import os
    import tempfile

    import bpy
    import numpy as np
    import sc_blender as B

    ob = B.grid(20, 20)
    bpy.context.scene.surface_coords_decal_image = None
    img = bpy.data.images.new("Picked", 8, 8, alpha=True)
    img.pixels.foreach_set(np.ones(8 * 8 * 4, np.float32))
    path = os.path.join(tempfile.mkdtemp(), "picked.png")
    img.filepath_raw = path
    img.file_format = "PNG"
    img.save()
    bpy.data.images.remove(img)
    # what the file browser hands back to execute: the picked file, from the panel
    assert bpy.ops.mesh.surface_coords_place_decal(filepath=path, from_panel=True) == {"FINISHED"}
    st = ob.data["surface_coords_placement"].to_dict()
    got = bpy.data.images[st["image"]]
    assert os.path.samefile(bpy.path.abspath(got.filepath), path)
    assert bpy.context.scene.surface_coords_decal_image == got
    # a script's call keeps today's meaning: no image argument, the grid; the panel's field stays
    assert bpy.ops.mesh.surface_coords_place_decal(use_cursor=False, location=(0.3, 0.3, 0.0)) == {"FINISHED"}
    assert ob.data["surface_coords_placement"]["image"] == "SurfaceDecal Grid"
    assert bpy.context.scene.surface_coords_decal_image == got
