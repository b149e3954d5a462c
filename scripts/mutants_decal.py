"""Planted bugs in mesh decals, the decal image chosen up front and the click-to-place modal, kept
apart from scripts/mutants_addon.py (so that lists grown at the same time do not collide). Each entry
is (name, [(file, old snippet, new snippet), ...], [tests that must catch it]), caught by tests of the
extension suite (mutate.py's ``--addon-python``); every snippet must occur exactly once in its file
(tests/core/test_mutants_apply.py checks it)."""

MESH = "tests/addon/test_addon_mesh_decal.py"
MODAL = "tests/addon/test_addon_place_modal.py"
IMAGE = "tests/addon/test_addon_decal_image.py"

ADDON = [
    (
        "mesh decal: lifted into the surface (the normals' sign)",
        [
            (
                "addon/outputs/mesh_decal.py",
                "    lifted = W[used] + offset * vertex_normals(W, T[near[T].any(1)])[used]\n",
                "    lifted = W[used] - offset * vertex_normals(W, T[near[T].any(1)])[used]\n",
            )
        ],
        [
            f"{MESH}::test_place_decal_makes_a_child_mesh_decal_with_the_decal_uvs_and_leaves_the_users_data_bit_for_bit"
        ],
    ),
    (
        "mesh decal: faces with any vertex carrying decal UVs (not all)",
        [
            (
                "addon/outputs/mesh_decal.py",
                "    return np.flatnonzero((bad == 0) & (np.asarray(loop_total) > 0))\n",
                "    return np.flatnonzero((bad < np.asarray(loop_total)) & (np.asarray(loop_total) > 0))\n",
            )
        ],
        [
            f"{MESH}::test_place_decal_makes_a_child_mesh_decal_with_the_decal_uvs_and_leaves_the_users_data_bit_for_bit"
        ],
    ),
    (
        "mesh decal: parented with the target's inverse (it does not sit on the target)",
        [
            (
                "addon/outputs/mesh_decal.py",
                "    ob.matrix_parent_inverse.identity()\n",
                "    ob.matrix_parent_inverse = owner.matrix_world.inverted()\n",
            )
        ],
        [
            f"{MESH}::test_place_decal_makes_a_child_mesh_decal_with_the_decal_uvs_and_leaves_the_users_data_bit_for_bit"
        ],
    ),
    (
        "mesh decal: the target's UV map and masks still written",
        [
            (
                "addon/ops/place_decal.py",
                "    return notes + decal_records.write_decal("
                "obj, geom, k, corners, res, center, record, None, None, False)\n",
                "    return notes + decal_records.write_decal("
                "obj, geom, k, corners, res, center, record, uv, has_uv, True)\n",
            )
        ],
        [
            f"{MESH}::test_place_decal_makes_a_child_mesh_decal_with_the_decal_uvs_and_leaves_the_users_data_bit_for_bit"
        ],
    ),
    (
        "mesh decal: its material is left behind when it is removed",
        [
            (
                "addon/outputs/mesh_decal.py",
                "            if m is None or not ownership.created_by_us(m) or m.users:\n",
                "            if True:\n",
            )
        ],
        [f"{MESH}::test_remove_decal_and_clear_take_the_mesh_decal_away_and_never_the_users_look_alikes"],
    ),
    (
        "mesh decal: no alpha (the outline is the faces', glTF opaque)",
        [("addon/outputs/mesh_decal.py", '    nt.links.new(alpha, bsdf.inputs["Alpha"])\n', "")],
        [f"{MESH}::test_gltf_export_holds_the_mesh_decal_with_its_uvs_and_the_decal_image"],
    ),
    (
        "mesh decal: no Shrinkwrap onto a subdivided target",
        [
            (
                "addon/outputs/mesh_decal.py",
                '    wrap = ob.modifiers.new(SHRINKWRAP, "SHRINKWRAP")\n    wrap.target = owner\n',
                '    wrap = ob.modifiers.new(SHRINKWRAP, "SHRINKWRAP")\n    wrap.target = None\n',
            )
        ],
        [
            f"{MESH}::test_with_a_subdivision_modifier_the_mesh_decal_is_cut_from_the_mesh_and_lies_on_the_smooth_surface"
        ],
    ),
    (
        "update decals: a mesh edit is not noticed",
        [
            (
                "addon/ops/update_decals.py",
                '            if r.get("local_fingerprint") != now or mesh_decal.find(obj, k) is None:\n',
                "            if mesh_decal.find(obj, k) is None:\n",
            )
        ],
        [
            f"{MESH}::test_update_decals_cuts_a_mesh_decal_again_after_the_mesh_was_edited_or_its_object_deleted"
        ],
    ),
    (
        "click mode: the mouse's x and y swapped in the ray cast",
        [
            (
                "addon/ops/place_decal_modal.py",
                "        got = ray_cast(context, (event.mouse_region_x, event.mouse_region_y))\n",
                "        got = ray_cast(context, (event.mouse_region_y, event.mouse_region_x))\n",
            )
        ],
        [f"{MODAL}::test_click_places_the_decal_where_the_mouse_is_with_the_size_and_angle_the_keys_set"],
    ),
    (
        "click mode: Ctrl+wheel scales instead of turning",
        [
            (
                "addon/ops/place_decal_modal.py",
                "        if t in {'WHEELUPMOUSE', 'WHEELDOWNMOUSE'} and event.ctrl:\n",
                "        if t in {'WHEELUPMOUSE', 'WHEELDOWNMOUSE'} and event.ctrl and False:\n",
            )
        ],
        [f"{MODAL}::test_click_places_the_decal_where_the_mouse_is_with_the_size_and_angle_the_keys_set"],
    ),
    (
        "click mode: Esc keeps the header text",
        [
            (
                "addon/ops/place_decal_modal.py",
                "        if t in {'ESC', 'RIGHTMOUSE'} and press:\n            self._end(context)\n",
                "        if t in {'ESC', 'RIGHTMOUSE'} and press:\n",
            )
        ],
        [f"{MODAL}::test_esc_right_click_and_clicks_beside_the_mesh_write_nothing"],
    ),
    (
        "decal image: the panel's image is not used when invoked",
        [
            (
                "addon/ops/decal_image.py",
                "    img = chosen(context)\n    if img is not None:\n",
                "    img = None\n    if img is not None:\n",
            )
        ],
        [
            f"{IMAGE}::test_invoked_place_decal_takes_the_panels_image_or_opens_the_file_browser_with_thumbnails"
        ],
    ),
    (
        "decal image: the picked image is not remembered",
        [
            (
                "addon/ops/place_decal.py",
                "        if self.from_panel:\n            decal_image.remember(context, img)\n",
                "",
            )
        ],
        [f"{IMAGE}::test_the_picked_file_is_placed_and_remembered_and_scripts_keep_the_grid"],
    ),
]
