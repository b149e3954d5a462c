"""Planted bugs in Bake Decals / Bake Colors (and Place Decal's Automatic Max Distance) for
``make mutate`` (kept apart from scripts/mutants_addon.py so that lists grown at the same time do not
collide), caught by the extension suite's bake tests.

Each entry is (name, [(file, old snippet, new snippet), ...], [tests that must catch it]); every snippet must
occur exactly once in its file (tests/core/test_mutants_apply.py checks it).
"""

BAKE = "tests/addon/test_addon_bake.py"
GLTF = "tests/addon/test_addon_bake_gltf.py"
SPHERE = f"{GLTF}::test_baked_decals_survive_a_gltf_round_trip_on_a_uv_sphere"
MESH_GLTF = f"{GLTF}::test_baked_mesh_decals_survive_a_gltf_round_trip_in_their_stacking_order"
MIXED_GLTF = f"{GLTF}::test_a_mesh_decal_over_a_material_decal_survives_a_gltf_round_trip"
MESH = "tests/addon/test_addon_bake_mesh_decal.py"
MAXD = "tests/addon/test_addon_max_distance.py"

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
                "    rgb = srgb_encode(rgb)\n",
                "    rgb = np.clip(rgb, 0.0, 1.0)\n",
            )
        ],
        [SPHERE],
    ),
    (
        "bake: the output image made non-colour",
        [
            (
                "addon/outputs/bake.py",
                '    img.colorspace_settings.name = "sRGB"\n',
                '    img.colorspace_settings.name = "Non-Color"\n',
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
        [
            (
                "addon/outputs/bake_material.py",
                'nodes.image_on_uv_map(nt, image, uv_name, "Surface Bake"',
                'nodes.image_on_uv_map(nt, image, "SurfaceDecal", "Surface Bake"',
            )
        ],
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
    (
        "bake: a mesh decal's UVs written on the target upside down (V flipped)",
        [
            (
                "addon/outputs/bake_decals.py",
                "    out[loops] = uv.reshape(-1, 2)\n",
                "    out[loops] = uv.reshape(-1, 2) * (1, -1) + (0, 1)\n",
            )
        ],
        [MESH_GLTF],
    ),
    (
        "bake: a mesh decal laid over without its alpha",
        [
            (
                "addon/outputs/bake_decals.py",
                "    a = np.clip(alpha, 0.0, 1.0)[:, None]\n",
                "    a = np.ones_like(alpha)[:, None]\n",
            )
        ],
        [MESH_GLTF],
    ),
    (
        "bake: the mesh decals laid over in reverse order",
        [
            (
                "addon/outputs/bake.py",
                "    for color, alpha in decals:\n        rgb =",
                "    for color, alpha in decals[::-1]:\n        rgb =",
            )
        ],
        [MESH_GLTF],
    ),
    (
        "bake: a mesh decal's colour read from the pass before it (the materials' look)",
        [
            (
                "addon/outputs/bake.py",
                "(self.pixels[n + 2 * j][:, :3], self.pixels[n + 2 * j + 1][:, 0])",
                "(self.pixels[n + 2 * j - 1][:, :3], self.pixels[n + 2 * j + 1][:, 0])",
            )
        ],
        [MIXED_GLTF],
    ),
    (
        "bake: the temporary UV map of a mesh decal's UVs left on the target",
        [
            (
                "addon/outputs/bake.py",
                "        bake_decals.remove_temp_uv(obj.data, self.temp_uv)\n",
                "        pass\n",
            )
        ],
        [f"{MESH}::test_a_mesh_decal_bake_gives_back_what_it_changed_and_leaves_no_uv_map_behind"],
    ),
    (
        "bake: the temporary UV map made the active one",
        [
            (
                "addon/outputs/bake_decals.py",
                "    me.uv_layers.new(name=name, do_init=False)\n    _set_active(me, active, render)\n",
                "    me.uv_layers.active = me.uv_layers.new(name=name, do_init=False)\n",
            )
        ],
        [f"{MESH}::test_a_mesh_decal_bake_gives_back_what_it_changed_and_leaves_no_uv_map_behind"],
    ),
    (
        "bake: Replace Material leaves the baked mesh decals shown (the decal shows twice)",
        [
            (
                "addon/ops/bake.py",
                "        hidden = bake_material.hide_baked_decals([ob for ob, _ in job.mesh_decals])\n",
                "        hidden = []\n",
            )
        ],
        [MESH_GLTF],
    ),
    (
        "bake: the mesh decals hidden by a bake not shown again when the baked materials go",
        [("addon/outputs/bake_material.py", "    show_baked_decals(obj)\n    ours =", "    ours =")],
        [f"{MESH}::test_replace_material_hides_the_baked_mesh_decals_until_the_baked_materials_go"],
    ),
    (
        "bake: a stale mesh decal baked where its faces no longer are",
        [
            (
                "addon/outputs/bake_decals.py",
                '        rec.get("local_fingerprint", mesh_decal.mesh_checksum(me))'
                " != mesh_decal.mesh_checksum(me)\n"
                "        or src_attr is None\n",
                "        src_attr is None\n",
            )
        ],
        [f"{MESH}::test_bake_refuses_a_stale_or_hidden_mesh_decal_with_a_message_and_writes_nothing"],
    ),
    (
        "bake: a mesh decal's coverage left out of the transparent background",
        [
            (
                "addon/outputs/bake.py",
                "cover = bake_decals.over(cover[:, None], np.ones((len(cover), 1)), alpha)[:, 0]\n",
                "cover = cover\n",
            )
        ],
        [f"{MESH}::test_a_mesh_decal_alone_bakes_on_a_transparent_background"],
    ),
    (
        "place decal: Automatic Max Distance always on (the distance never used)",
        [
            (
                "addon/ops/decal_shape.py",
                "        auto = auto or self.max_distance == 0.0\n",
                "        auto = True\n",
            )
        ],
        [f"{MAXD}::test_a_max_distance_set_without_automatic_refuses_a_farther_point_and_writes_nothing"],
    ),
    (
        "place decal: a script's max_distance alone ignored (automatic unless the toggle is given)",
        [
            (
                "addon/ops/decal_shape.py",
                '            auto = not props.is_property_set("max_distance")\n',
                "            auto = True\n",
            )
        ],
        [f"{MAXD}::test_a_max_distance_set_without_automatic_refuses_a_farther_point_and_writes_nothing"],
    ),
    (
        "place decal: Max Distance not greyed while automatic",
        [
            (
                "addon/ops/decal_shape.py",
                "    row.active = not op.use_auto_max_distance\n",
                "    row.active = True\n",
            )
        ],
        [f"{MAXD}::test_the_redo_panel_greys_max_distance_while_it_is_automatic"],
    ),
    (
        "bake: an object without materials baked through an empty slot (Cycles cancels)",
        [
            (
                "addon/outputs/bake.py",
                "        return self.sources or [None]\n",
                "        return self.sources\n",
            )
        ],
        [f"{MESH}::test_a_mesh_decal_on_an_object_without_materials_bakes_over_blenders_grey"],
    ),
    (
        "bake: the panel's Bake Decals button only for material decals",
        [
            (
                "addon/ops/bake.py",
                " or bool(scene_objects.find_helpers(obj, mesh_decal.KIND))\n",
                "\n",
            )
        ],
        [f"{MESH}::test_the_panel_offers_bake_decals_for_an_object_with_only_mesh_decals"],
    ),
]
