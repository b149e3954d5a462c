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
