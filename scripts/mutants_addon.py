"""Planted bugs for ``make mutate`` kept apart from scripts/mutate.py's own list (so that lists grown at
the same time do not collide): ``ADDON`` plants bugs in ``addon/``, caught by tests of the extension
suite (tests/addon: the zip is built from the mutated tree, so the mutant is what Blender installs; run
under a Blender line's interpreter, see mutate.py's ``--addon-python``); ``CORE`` plants bugs in
``core/``, caught by tests/core.

Each entry is (name, [(file, old snippet, new snippet), ...], [tests that must catch it]); every
snippet must occur exactly once in its file (tests/core/test_mutants_apply.py checks it).
"""

T = "tests/addon/test_addon_transforms.py"
PANEL = "tests/addon/test_addon_panel_buttons.py"
HANDLES = "tests/addon/test_addon_decal_handles.py"
EMPTY = "tests/addon/test_addon_empty_inside.py"
USER = "tests/addon/test_addon_user_materials.py"
PLACE = "tests/addon/test_addon_placement.py"
FRAMES = "tests/core/test_layout_cells_and_frames.py"
INSIDE_ADDON = "tests/addon/test_addon_inside_set.py"

ADDON = [
    (
        "decal handle: the frame's rotation sign flipped",
        [
            (
                "addon/outputs/decal_handle.py",
                "    x = np.cos(rot) * t1 + np.sin(rot) * np.cross(n, t1)\n",
                "    x = np.cos(rot) * t1 - np.sin(rot) * np.cross(n, t1)\n",
            )
        ],
        [f"{T}::test_the_handle_frame_is_the_placed_decals_width_height_and_normal_axes"],
    ),
    (
        "decal handle: the frame's Y axis mirrored (x cross n)",
        [("addon/outputs/decal_handle.py", "    y = np.cross(n, x)\n", "    y = np.cross(x, n)\n")],
        [f"{T}::test_the_handle_frame_is_the_placed_decals_width_height_and_normal_axes"],
    ),
    (
        "decal handle: width and height read from the handle's Y and X scale",
        [
            (
                "addon/ops/update_decals.py",
                "    width, height = float(np.linalg.norm(m[:3, 0])), float(np.linalg.norm(m[:3, 1]))\n",
                "    height, width = float(np.linalg.norm(m[:3, 0])), float(np.linalg.norm(m[:3, 1]))\n",
            )
        ],
        [f"{PLACE}::test_decal_handle_moves_turns_and_scales_the_decal_on_the_surface"],
    ),
    (
        "decal handle: a copy (Shift+D) drives the decal too",
        [
            (
                "addon/outputs/decal_handle.py",
                "    if isinstance(got, bpy.types.Object) and scene_objects.in_scene(got):\n        return got == e\n",
                "    if isinstance(got, bpy.types.Object) and scene_objects.in_scene(got):\n        return True\n",
            )
        ],
        [f"{HANDLES}::test_a_copied_handle_is_a_plain_empty_and_the_decal_follows_only_the_original"],
    ),
    (
        "Remove Decal's default takes the highest number, not the decal placed last",
        [
            (
                "addon/outputs/decal_records.py",
                "    if last is not None and int(last.get(\"decal\", 0)) in recs:\n        return int(last.get(\"decal\", 0))\n",
                "",
            )
        ],
        [f"{T}::test_remove_decal_without_a_number_removes_the_decal_placed_last_not_the_highest"],
    ),
    (
        "the decal material's layers stacked in reverse decal order",
        [
            (
                "addon/outputs/decal_records.py",
                "    for j, r in sorted(recs.items()):\n",
                "    for j, r in sorted(recs.items(), reverse=True):\n",
            )
        ],
        [f"{T}::test_a_later_decal_lies_over_an_earlier_one_in_the_decal_material"],
    ),
    (
        "the reference axis read as row 0 of matrix_world instead of column 0",
        [
            (
                "addon/ops/place_decal.py",
                "        reference = m[:3, 0] if np.linalg.norm(m[:3, 0]) > 0 else np.array([1.0, 0.0, 0.0])\n",
                "        reference = m[0, :3] if np.linalg.norm(m[0, :3]) > 0 else np.array([1.0, 0.0, 0.0])\n",
            )
        ],
        [f"{T}::test_the_decals_width_axis_is_the_objects_own_x_axis_on_a_rotated_object"],
    ),
    (
        "heat map: the srgb_to_linear conversion dropped",
        [
            (
                "addon/outputs/heatmap.py",
                "    out[:, :3] = srgb_to_linear(out[:, :3])\n",
                "    out[:, :3] = out[:, :3]\n",
            )
        ],
        [f"{T}::test_the_preview_color_attribute_holds_linear_colors"],
    ),
    (
        "face-corner attributes averaged onto vertices by edge_index instead of vertex_index",
        [
            (
                "addon/meshdata.py",
                "        me.loops.foreach_get(\"vertex_index\", lv)\n",
                "        me.loops.foreach_get(\"edge_index\", lv)\n",
            )
        ],
        [f"{T}::test_a_face_corner_attribute_is_averaged_onto_each_vertex_over_its_own_corners"],
    ),
    (
        "a placement's coordinates cannot trace their sides (Show draws None)",
        [
            (
                "addon/ops/place_decal.py",
                "            trace_sides=lambda: res.sides,\n",
                "            trace_sides=None,\n",
            )
        ],
        [f"{PANEL}::test_show_after_place_decal_draws_the_decals_geodesic_sides"],
    ),
    (
        "a decal that covers no vertex is placed (reported on 0 vertices)",
        [
            (
                "addon/ops/place_decal.py",
                "    coords.check_encloses_a_vertex(geom, res.vertices, res.corners, corners, decal=True)\n",
                "",
            )
        ],
        [f"{EMPTY}::test_a_decal_on_the_default_cube_that_covers_no_vertex_is_refused_and_writes_nothing"],
    ),
    (
        "a decal material the user renamed is deleted",
        [("addon/outputs/materials.py", "        if renamed(m):\n", "        if False:\n")],
        [f"{USER}::test_a_decal_material_the_user_renamed_is_kept_and_never_recreated_over"],
    ),
    (
        "layout: other scripts' digits read as vertex numbers",
        [
            (
                "addon/ops/layout.py",
                "        if not all(t.isascii() and t.isdigit() for t in part.split()):\n",
                "        if not all(t.isdigit() for t in part.split()):\n",
            )
        ],
        [f"{INSIDE_ADDON}::test_layout_quads_of_collinear_or_non_ascii_corners_are_refused"],
    ),
    (
        "Update Decals skips a handle whose last live update failed (says every decal follows)",
        [
            (
                "addon/ops/update_decals.py",
                "and (_moved(e) or e.get(decal_handle.STALE_PROP) or e.get(decal_handle.ERROR_PROP))\n",
                "and (_moved(e) or e.get(decal_handle.STALE_PROP))\n",
            )
        ],
        [f"{HANDLES}::test_update_decals_never_says_a_decal_follows_a_handle_whose_last_move_failed"],
    ),
]

CORE = [
    (
        "layout: the cell size ignores the rows (1 / columns)",
        [
            (
                "core/outputs/layout.py",
                "    size = 1.0 / max(int(columns), rows)\n",
                "    size = 1.0 / int(columns)\n",
            )
        ],
        [f"{FRAMES}::test_layout_cells_fit_the_unit_square_when_there_are_more_rows_than_columns"],
    ),
    (
        "layout: a later quad overwrites the UVs of a shared side",
        [
            (
                "core/outputs/layout.py",
                "        fresh = res.vertices[~seen]\n        uv[fresh] = here[~seen]\n        owner[fresh] = j\n",
                "        uv[res.vertices] = here\n        owner[res.vertices] = j\n",
            )
        ],
        [f"{FRAMES}::test_a_vertex_on_a_shared_side_keeps_the_uv_of_the_first_quad_listed"],
    ),
    (
        "placer: a moved centre reuses the last region without checking that its ball fits",
        [
            (
                "core/corners/frame.py",
                "    if np.linalg.norm(x - R.vertices[fr0.src]) + reach > reach0:\n        return None\n",
                "    if False:\n        return None\n",
            )
        ],
        [f"{FRAMES}::test_a_moved_centre_gets_a_region_holding_every_face_within_its_reach"],
    ),
]
