"""Planted bugs for ``make mutate`` in the image drop and the live decal handle (kept apart from the
other lists so that lists grown at the same time do not collide). ``ADDON`` plants bugs in ``addon/``,
caught by tests of the extension suite; same entry format as scripts/mutants_addon.py."""

DROP = "tests/addon/test_addon_drop_image.py"

ADDON = [
    (
        "image drop: the decal's width and height swapped against the image's aspect",
        [
            (
                "addon/ops/drop_image.py",
                "        return size, size * py / px\n",
                "        return size * py / px, size\n",
            )
        ],
        [f"{DROP}::test_a_dropped_image_places_a_decal_of_its_aspect_at_the_surface_point_with_its_image"],
    ),
    (
        "image drop: the image loaded for a refused placement is kept",
        [
            (
                "addon/ops/drop_image.py",
                "            if new and img.users == 0:\n                bpy.data.images.remove(img)\n",
                "            pass\n",
            )
        ],
        [f"{DROP}::test_a_drop_that_is_not_an_image_or_misses_the_mesh_is_refused_with_nothing_written"],
    ),
    (
        "image drop: WebP files not offered to the handler",
        [("addon/ops/drop_image.py", '".exr", ".webp")\n', '".exr")\n')],
        [f"{DROP}::test_the_file_handler_offers_the_drop_for_every_image_type_in_the_3d_view_only"],
    ),
    (
        "image drop: offered in every editor, not only the 3D view",
        [("addon/ops/drop_image.py", 'area is not None and area.type == "VIEW_3D" and ', "")],
        [f"{DROP}::test_the_file_handler_offers_the_drop_for_every_image_type_in_the_3d_view_only"],
    ),
]

LIVE = "tests/addon/test_addon_live_handle.py"
_LIVE_REST = (
    f"{LIVE}::test_a_large_decal_previews_while_its_handle_moves_and_is_exact_at_rest_as_the_direct_update"
)

ADDON += [
    (
        "live handle: the preview turns the decal the wrong way",
        [
            (
                "addon/outputs/decal_preview.py",
                "    R = np.array([[c, s], [-s, c]])\n",
                "    R = np.array([[c, -s], [s, c]])\n",
            )
        ],
        [f"{LIVE}::test_the_preview_map_moves_turns_and_scales_uvs_as_the_closed_form", _LIVE_REST],
    ),
    (
        "live handle: the preview ignores the move (no first-order shift)",
        [("addon/outputs/decal_preview.py", "np.linalg.inv(A).T - shift\n", "np.linalg.inv(A).T\n")],
        [f"{LIVE}::test_the_preview_map_moves_turns_and_scales_uvs_as_the_closed_form", _LIVE_REST],
    ),
    (
        "live handle: a saved file keeps the preview (no save_pre handler)",
        [("addon/ops/update_decals.py", "        (h.save_pre, on_save_or_render),\n", "")],
        [f"{LIVE}::test_a_save_or_render_while_a_preview_shows_gets_the_exact_decal"],
    ),
    (
        "live handle: the exact decal computed before the handle rests",
        [("addon/ops/update_decals.py", "    if rest > 0:\n        return rest\n", "")],
        [_LIVE_REST],
    ),
    (
        "live handle: the exact update writes nothing (the preview stays)",
        [
            (
                "addon/ops/update_decals.py",
                '        if write_exact(bpy.context, e, got["job"].result, got["workers"]):\n',
                "        if False:\n",
            )
        ],
        [_LIVE_REST],
    ),
]

SIZE = "tests/addon/test_addon_live_size.py"
_KEPT = f"{SIZE}::test_the_kept_geometry_is_a_fresh_read_after_every_change"
_ONLY_DECAL = f"{SIZE}::test_a_preview_rewrites_only_the_decals_loops_and_depends_only_on_the_handle"

ADDON += [
    (
        "kept geometry: a moved vertex is not seen (positions left out of the check)",
        [
            (
                "addon/geometry_cache.py",
                "        meshdata.positions(me),\n",
                "",
            )
        ],
        [_KEPT],
    ),
    (
        "kept geometry: a modifier's shape is kept as if it were the mesh's",
        [
            (
                "addon/geometry_cache.py",
                "    if me.shape_keys is not None or any(m.show_viewport for m in obj.modifiers):\n",
                "    if me.shape_keys is not None:\n",
            )
        ],
        [_KEPT],
    ),
    (
        "kept geometry: a moved object is not seen (world matrix left out of the check)",
        [
            (
                "addon/geometry_cache.py",
                "    return (*parts, counts, np.array(obj.matrix_world, np.float64))\n",
                "    return (*parts, counts)\n",
            )
        ],
        [_KEPT],
    ),
    (
        "live handle: the preview's buffer is the exact UVs themselves (a failed update cannot restore them)",
        [
            (
                "addon/outputs/decal_preview.py",
                '        got["work"] = got["loops"].copy()\n',
                '        got["work"] = got["loops"]\n',
            )
        ],
        [_ONLY_DECAL],
    ),
    (
        "live handle: the preview rewrites the loops outside the decal",
        [
            (
                "addon/outputs/decal_preview.py",
                '        got["work"] = got["loops"].copy()\n',
                '        got["work"] = np.zeros_like(got["loops"])\n',
            )
        ],
        [_ONLY_DECAL],
    ),
    (
        "live handle: a failed exact update leaves the preview on the decal",
        [("addon/ops/update_decals.py", "        decal_preview.restore(owner, k, st)\n", "        pass\n")],
        [f"{SIZE}::test_a_large_decal_moved_off_the_surface_fails_at_rest_and_gets_its_exact_uvs_back"],
    ),
]

ADDON += [
    (
        "mesh decal: the shading read in bulk is taken the wrong way round (flat faces smooth)",
        [("addon/outputs/mesh_decal.py", "        smooth = ~smooth\n", "        pass\n")],
        [f"{SIZE}::test_a_mesh_decal_keeps_the_shading_of_the_faces_it_is_cut_from"],
    ),
]

ADDON += [
    (
        "live handle: the kept exact UVs are taken for another mesh of the same object",
        [
            (
                "addon/outputs/decal_preview.py",
                '    return (tuple(rec.get("corner_xyz", ())), len(me.loops), me.session_uid)\n',
                '    return (tuple(rec.get("corner_xyz", ())), len(me.loops), 0)\n',
            )
        ],
        [f"{SIZE}::test_a_preview_is_drawn_on_the_mesh_the_object_shows_now"],
    ),
]

WRITE = "tests/addon/test_addon_live_write.py"
_SAME = f"{WRITE}::test_the_live_exact_update_writes_bit_for_bit_what_place_decal_writes"

ADDON += [
    (
        "live exact write: the job's arrays written on a mesh edited while it ran",
        [
            (
                "addon/ops/live_exact.py",
                '    if done["asked"] != _asked(kw) or stale(obj, geom):\n',
                '    if done["asked"] != _asked(kw):\n',
            )
        ],
        [
            f"{WRITE}::test_a_mesh_edited_before_the_exact_update_gets_the_decal_of_the_edited_mesh_from_a_new_job"
        ],
    ),
    (
        "live exact write: the UV map written without the ring of spread neighbours (stale there)",
        [
            (
                "addon/outputs/decal_arrays.py",
                "        corner_uv = uv_map.per_corner(uv, geom.corner_verts)\n",
                "        corner_uv = uv_map.per_corner(np.where(has_uv[:, None], uv, -1), geom.corner_verts)"
                "\n",
            )
        ],
        [f"{_SAME}[MATERIAL]"],
    ),
    (
        "live exact write: the mesh checksum taken of the world positions, not the mesh's own",
        [
            (
                "addon/outputs/decal_arrays.py",
                "meshdata.checksum(geom.local.astype(np.float32), geom.corner_verts)",
                "meshdata.checksum(geom.vertices.astype(np.float32), geom.corner_verts)",
            )
        ],
        [f"{_SAME}[MESH]"],
    ),
    (
        "live exact write: a mesh decal's faces all shaded smooth (the shading not read at the write)",
        [
            (
                "addon/outputs/mesh_decal.py",
                "        data = shaded(ready.mesh, face_smooth(owner.data))\n",
                "        data = shaded(ready.mesh, np.ones(len(owner.data.polygons), bool))\n",
            )
        ],
        [f"{_SAME}[MESH]"],
    ),
    (
        "live exact write: the first preview after it moves the vertices' indices, not the face corners'",
        [
            (
                "addon/outputs/decal_arrays.py",
                "        seen = (np.flatnonzero(has_uv[geom.corner_verts]), inside)\n",
                "        seen = (np.flatnonzero(has_uv), inside)\n",
            )
        ],
        [f"{WRITE}::test_the_first_preview_after_an_exact_update_is_the_one_drawn_from_the_uvs_read_back"],
    ),
    (
        "mesh decal: a new decal mesh's flat faces left smooth (the shading attribute never made)",
        [
            (
                "addon/outputs/mesh_decal.py",
                "    if sharp is None and smooth.all():\n",
                "    if sharp is None:\n",
            )
        ],
        [f"{SIZE}::test_a_mesh_decal_keeps_the_shading_of_the_faces_it_is_cut_from"],
    ),
]
