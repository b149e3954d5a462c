"""Bake Decals in a saved .blend: the image is written as a PNG next to it, never over a file of the
user's, and baking again rewrites our own file. The test saves the worker's file into a temporary
folder and starts an empty, unsaved file again at the end (later tests must not save beside it)."""

from sc_harness import in_blender


@in_blender
def test_a_bake_in_a_saved_file_goes_next_to_it_and_never_over_a_users_file():
    import os
    import tempfile

    import bpy
    import numpy as np
    import sc_gltf
    from test_addon_bake import _sphere_with_decal_on_its_seam

    with tempfile.TemporaryDirectory() as tmp:
        try:
            ob, _ = _sphere_with_decal_on_its_seam()
            bpy.ops.wm.save_as_mainfile(filepath=os.path.join(tmp, "scene.blend"))
            ob = bpy.data.objects[ob.name]
            users = os.path.join(
                tmp, bpy.path.clean_name(f"{ob.name} SurfaceBake") + ".png"
            )  # our first choice
            with open(users, "wb") as fh:
                fh.write(b"the user's own file")
            assert bpy.ops.object.surface_coords_bake_decals(resolution=32, samples=1, margin=1) == {
                "FINISHED"
            }
            img = bpy.data.images[f"{ob.name} SurfaceBake"]
            assert open(users, "rb").read() == b"the user's own file"
            ours = bpy.path.abspath(img.filepath_raw)
            assert os.path.dirname(ours) == tmp and ours != users and img.packed_file is None
            first = sc_gltf.decode_png(open(ours, "rb").read())
            assert first.shape == (32, 32, 4)
            w, h = img.size
            px = np.empty(w * h * 4, np.float32)
            img.pixels.foreach_get(px)
            assert np.abs(first[::-1].ravel() - px).max() <= 1 / 255, "the PNG is not the baked image"
            # again, larger: our own file is rewritten, no third file appears
            assert bpy.ops.object.surface_coords_bake_decals(resolution=48, samples=1, margin=1) == {
                "FINISHED"
            }
            assert bpy.path.abspath(img.filepath_raw) == ours
            assert sc_gltf.decode_png(open(ours, "rb").read()).shape == (48, 48, 4)
            assert sorted(os.listdir(tmp)) == sorted(
                ["scene.blend", os.path.basename(users), os.path.basename(ours)]
            )
        finally:
            bpy.ops.wm.read_homefile(use_empty=True)
    assert not bpy.data.is_saved
