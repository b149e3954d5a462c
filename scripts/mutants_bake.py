"""Planted bugs in Bake Decals / Bake Colors for ``make mutate`` (kept apart from scripts/mutants_addon.py so
that lists grown at the same time do not collide), caught by the extension suite's bake tests.

Each entry is (name, [(file, old snippet, new snippet), ...], [tests that must catch it]); every snippet must
occur exactly once in its file (tests/core/test_mutants_apply.py checks it).
"""

BAKE = "tests/addon/test_addon_bake.py"
GLTF = "tests/addon/test_addon_bake_gltf.py"
SPHERE = f"{GLTF}::test_baked_decals_survive_a_gltf_round_trip_on_a_uv_sphere"

ADDON = [
    (
        "bake: the image's rows written upside down (V flipped)",
        [
            (
                "addon/outputs/bake.py",
                "        img.pixels.foreach_set(px.ravel())\n",
                "        img.pixels.foreach_set(px.reshape(self.resolution, self.resolution, 4)[::-1]\n"
                "            .ravel())\n",
            )
        ],
        [SPHERE],
    ),
    (
        "bake: the linear values stored in the 8-bit image (no sRGB encoding)",
        [
            (
                "addon/outputs/bake.py",
                "        rgb = srgb_encode(self.pixels[0][:, :3])\n",
                "        rgb = np.clip(self.pixels[0][:, :3], 0.0, 1.0)\n",
            )
        ],
        [SPHERE],
    ),
    (
        "bake: the output image made non-colour",
        [
            (
                "addon/outputs/bake.py",
                '        img.colorspace_settings.name = "sRGB"\n',
                '        img.colorspace_settings.name = "Non-Color"\n',
            )
        ],
        [SPHERE],
    ),
    (
        "bake: Cycles bakes on the decal's UV map instead of the chosen one",
        [
            (
                "addon/outputs/bake.py",
                "            uv_layer=self.uv_name,\n",
                '            uv_layer="SurfaceDecal",\n',
            )
        ],
        [SPHERE],
    ),
    (
        "baked material: the texture read through the decal's UV map",
        [("addon/outputs/bake_material.py", "    uv.uv_map = uv_name\n", '    uv.uv_map = "SurfaceDecal"\n')],
        [SPHERE],
    ),
    (
        "bake: no margin past the islands (a seam shows a gap)",
        [("addon/outputs/bake.py", "            margin=self.margin,\n", "            margin=0,\n")],
        [f"{BAKE}::test_a_decal_crossing_a_uv_seam_loses_no_texel_on_either_side"],
    ),
    (
        "bake: the render engine not given back",
        [("addon/outputs/bake.py", '        scene.render.engine = saved["engine"]\n', "        pass\n")],
        [f"{BAKE}::test_bake_gives_back_what_it_changed_and_touches_no_user_data"],
    ),
    (
        "bake: the selection not given back",
        [
            (
                "addon/outputs/bake.py",
                '            o.select_set(o in saved["selected"])\n',
                "            pass\n",
            )
        ],
        [f"{BAKE}::test_bake_gives_back_what_it_changed_and_touches_no_user_data"],
    ),
    (
        "bake: a failed bake keeps the SurfaceBake UV map it made",
        [
            (
                "addon/outputs/bake.py",
                "        if self.made_uv and ownership.remove_ours(me, self.made_uv):\n",
                "        if False:\n",
            )
        ],
        [f"{BAKE}::test_a_failed_bake_gives_back_everything_and_writes_nothing"],
    ),
    (
        "bake: Esc ignored by the modal run",
        [
            (
                "addon/ops/bake.py",
                "            self._esc = True  # and on to the bake job, which stops (only Esc stops it)\n",
                "            pass\n",
            )
        ],
        [f"{BAKE}::test_esc_during_the_bake_cancels_it_gives_everything_back_and_writes_nothing"],
    ),
    (
        "bake: overlapping islands taken for a usable UV map",
        [("addon/outputs/bake_uv.py", '        return "some of its islands overlap"\n', "        pass\n")],
        [f"{BAKE}::test_an_overlapping_uv_map_gets_a_new_smart_uv_map_and_the_report_says_so"],
    ),
    (
        "bake: the PNG saved over a user's file of the same name",
        [
            (
                "addon/outputs/bake.py",
                "        while os.path.exists(bpy.path.abspath(path)):\n",
                "        while False:\n",
            )
        ],
        ["tests/addon/test_addon_bake_saved.py"],
    ),
    (
        "bake: Smart UV Project leaves every face selected and shown",
        [
            (
                "addon/outputs/bake.py",
                "            getattr(me, coll).foreach_set(key, buf)\n",
                "            pass\n",
            )
        ],
        [f"{BAKE}::test_smart_uv_from_edit_mode_keeps_the_selection_hidden_faces_and_mode"],
    ),
]
