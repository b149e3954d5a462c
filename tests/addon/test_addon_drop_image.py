"""Dropping an image file on a mesh in the 3D view: the file handler's extensions and poll, the drop
operator with a given file and location (a decal in the image's aspect at the surface point there,
through Place Decal), and its refusals (not an image, missing, unreadable, nothing under the mouse)
with nothing written."""

from sc_harness import in_blender


def _png(name, w, h):
    """Write a w x h PNG into a temporary folder (Blender writes it); returns its path."""
    import os
    import tempfile

    import bpy

    path = os.path.join(tempfile.mkdtemp(), name)
    img = bpy.data.images.new("tmp_" + name, w, h)
    img.filepath_raw = path
    img.file_format = "PNG"
    img.save()
    bpy.data.images.remove(img)
    return path


def _corners_xyz(ob):
    import numpy as np
    import sc_blender as B

    st = ob.data["surface_coords_placement"].to_dict()
    V, F = B.positions(ob, True), B.triangles(ob)
    return np.array([np.asarray(c[1:]) @ V[F[int(c[0])]] for c in st["corners"]]), st


@in_blender
def test_the_file_handler_offers_the_drop_for_every_image_type_in_the_3d_view_only():
    import types

    import bpy

    fh = bpy.types.VIEW3D_FH_surface_coords_image_decal
    exts = set(fh.bl_file_extensions.split(";"))
    assert exts == {".png", ".jpg", ".jpeg", ".tif", ".tiff", ".exr", ".webp"}, exts
    assert fh.bl_import_operator == "mesh.surface_coords_drop_image"
    props = bpy.ops.mesh.surface_coords_drop_image.get_rna_type().properties
    assert {"filepath", "directory", "files", "location"} <= set(props.keys())

    def ctx(area, mode):
        return types.SimpleNamespace(
            area=None if area is None else types.SimpleNamespace(type=area), mode=mode
        )

    assert fh.poll_drop(ctx("VIEW_3D", "OBJECT"))
    assert fh.poll_drop(ctx("VIEW_3D", "EDIT_MESH"))
    assert not fh.poll_drop(ctx("IMAGE_EDITOR", "OBJECT"))  # the image editor opens images itself
    assert not fh.poll_drop(ctx("VIEW_3D", "SCULPT"))
    assert not fh.poll_drop(ctx(None, "OBJECT"))


@in_blender
def test_a_dropped_image_places_a_decal_of_its_aspect_at_the_surface_point_with_its_image():
    import bpy
    import numpy as np
    import sc_blender as B

    path = _png("wide.png", 64, 32)
    ob = B.grid(24, 24, size=2.0, name="Sheet")
    snap = B.snapshot(ob)
    at = (0.13, -0.21, 0.0)
    assert bpy.ops.mesh.surface_coords_drop_image(filepath=path, location=at) == {"FINISHED"}
    P, st = _corners_xyz(ob)
    # a flat sheet: the geodesic sides are straight, so the corners' distances are the decal's size;
    # Place Decal's default width is the larger side, the image's 2:1 aspect gives the other
    sides = np.linalg.norm(P - np.roll(P, -1, axis=0), axis=1)
    np.testing.assert_allclose(sides, [0.2, 0.1, 0.2, 0.1], rtol=1e-6)  # width first: the image's x
    np.testing.assert_allclose(P.mean(axis=0), at, atol=1e-6)  # centred where it was dropped
    rec = B.ext("addon.outputs.decal_records").decal_record(ob.data, int(st["decal"]))
    img = bpy.data.images[rec["image"]]
    assert bpy.path.abspath(img.filepath) == path and tuple(img.size) == (64, 32)
    B.assert_untouched(ob, snap)

    tall = _png("tall.png", 30, 60)
    assert bpy.ops.mesh.surface_coords_drop_image(
        directory=tall.rpartition("/")[0], files=[{"name": "tall.png"}], location=(-0.4, 0.4, 0.3), size=0.5
    ) == {"FINISHED"}  # the file browser's way of naming files; the point projected onto the sheet
    P, st = _corners_xyz(ob)
    sides = np.linalg.norm(P - np.roll(P, -1, axis=0), axis=1)
    np.testing.assert_allclose(sides, [0.25, 0.5, 0.25, 0.5], rtol=1e-6)
    np.testing.assert_allclose(P.mean(axis=0), (-0.4, 0.4, 0.0), atol=1e-6)
    assert len(B.ext("addon.outputs.decal_records").decals_of(ob.data)) == 2  # the first decal stays


@in_blender
def test_a_drop_that_is_not_an_image_or_misses_the_mesh_is_refused_with_nothing_written():
    import os
    import tempfile

    import bpy
    import sc_blender as B

    ob = B.grid(12, 12, size=2.0, name="Sheet")
    snap = B.snapshot(ob)
    folder = tempfile.mkdtemp()
    text = os.path.join(folder, "notes.txt")
    fake = os.path.join(folder, "fake.png")
    for p in (text, fake):
        with open(p, "w") as fh:
            fh.write("not a picture")
    good = _png("ok.png", 16, 16)
    images = set(bpy.data.images)
    drop = bpy.ops.mesh.surface_coords_drop_image
    cases = (
        (lambda: drop(filepath=text, location=(0, 0, 0)), ("image file", "notes.txt")),
        (lambda: drop(filepath=os.path.join(folder, "gone.png"), location=(0, 0, 0)), ("not found",)),
        (lambda: drop(filepath=fake, location=(0, 0, 0)), ("fake.png",)),
        (lambda: drop(filepath=good), ("under the mouse",)),  # no location given
        (lambda: drop(filepath=good, location=(0, 0, 50.0)), ("surface",)),  # far above the sheet
        # invoked without a 3D view under the mouse (headless): nothing is hit, nothing is placed
        (lambda: drop("INVOKE_DEFAULT", filepath=good), ("under the mouse",)),
    )
    for call, fragments in cases:
        B.expect_error(call, *fragments)
        left = [i.name for i in set(bpy.data.images) - images]
        assert not left, f"a drop refused with {fragments} left images behind: {left}"
    assert "surface_coords_placement" not in ob.data and "SurfaceDecal" not in ob.data.uv_layers
    assert len(bpy.data.objects) == 1
    B.assert_untouched(ob, snap)


@in_blender
def test_the_ray_under_the_mouse_finds_the_mesh_surface_or_nothing():
    import bpy
    import numpy as np
    import sc_blender as B

    D = B.ext("addon.ops.drop_image")
    ob = B.grid(8, 8, size=2.0, name="Sheet")
    ob.location = (0.0, 0.0, 0.5)
    bpy.context.view_layer.update()
    loc, hit = D.surface_along(bpy.context, (0.2, 0.3, 5.0), (0.0, 0.0, -1.0))
    assert hit == ob
    np.testing.assert_allclose(loc, (0.2, 0.3, 0.5), atol=1e-6)
    assert D.surface_along(bpy.context, (3.0, 0.0, 5.0), (0.0, 0.0, -1.0)) is None  # beside the sheet
    assert D.surface_along(bpy.context, (0.0, 0.0, 5.0), (0.0, 0.0, 1.0)) is None  # looking away
