"""Planted bugs for ``make mutate`` in the coordinates' polygon construction: the traced sides'
point location, the geodesic-ball refusal's per-mesh pieces and the inside test's log maps (kept
apart from the other lists so that lists grown at the same time do not collide). ``CORE`` plants
bugs in ``core/``, caught by core tests; same entry format as scripts/mutants_addon.py."""

LOCATE = "tests/core/test_inside_sides_locate.py"
BALL = "tests/core/test_inside_ball.py"
PATHS = "tests/core/test_distances_paths.py"
LOG_MAPS = "tests/core/test_inside_log_maps.py"
CORNER_TABLE = "tests/core/test_corner_table.py"

CORE = [
    (
        "traced sides: a point's edges looked up in the grid cells on one side of its own only",
        [
            (
                "core/inside/sides.py",
                "np.meshgrid([-1, 0, 1], [-1, 0, 1], [-1, 0, 1], indexing=\"ij\")",
                "np.meshgrid([0, 1], [0, 1], [0, 1], indexing=\"ij\")",
            )
        ],
        [LOCATE],
    ),
    (
        "traced sides: the edges near a point looked up within a tenth of the reach they need",
        [
            (
                "core/inside/sides.py",
                "    reach = 0.5 * float(np.sqrt(span2.max(initial=0.0))) + 2e-6 * scale\n",
                "    reach = 0.05 * float(np.sqrt(span2.max(initial=0.0))) + 2e-6 * scale\n",
            )
        ],
        [LOCATE],
    ),
    (
        "traced sides: a point put on the farthest of its near edges",
        [
            (
                "core/inside/sides.py",
                "    first = order[np.r_[True, p[order][1:] != p[order][:-1]]] if len(order) else order\n",
                "    first = order[np.r_[p[order][1:] != p[order][:-1], True]] if len(order) else order\n",
            )
        ],
        [LOCATE],
    ),
    (
        "geodesic-ball refusal: kept mesh pieces not computed again when the mesh's arrays change",
        [
            (
                "core/inside/ball.py",
                "        if self._mesh is None or not _same_mesh(self._mesh, V, F):\n",
                "        if self._mesh is None:\n",
            )
        ],
        [f"{BALL}::test_kept_mesh_pieces_follow_a_mesh_whose_arrays_changed"],
    ),
    (
        "geodesic-ball refusal: kept mesh pieces compare the vertices only (changed faces missed)",
        [("core/inside/ball.py", "        and np.array_equal(F, F0)\n", "")],
        [f"{BALL}::test_kept_mesh_pieces_follow_a_mesh_whose_arrays_changed"],
    ),
    (
        "geodesic-ball refusal: one piece's boundary caps kept for every piece of the mesh",
        [('core/inside/ball.py', '("caps", int(label))', '"caps"')],
        [f"{BALL}::test_kept_mesh_pieces_refuse_exactly_what_a_fresh_refusal_does_in_any_order"],
    ),
    (
        "worker pool: a side's path traced from its end to its start",
        [
            (
                "core/distances/worker.py",
                '                reply = (job, "ok", solver.path(*source))\n',
                '                reply = (job, "ok", solver.path(*source[::-1]))\n',
            )
        ],
        [f"{PATHS}::test_paths_on_the_running_pool_are_this_process_paths"],
    ),
    (
        "inside test: the log map kept for one tangent mode served to another on the same region",
        [
            (
                "core/inside/classify.py",
                "    key = (tangent, bool(prefilter))\n",
                "    key = bool(prefilter)\n",
            )
        ],
        [LOG_MAPS],
    ),
    (
        "moved centre: the split region's corner table keeps the split faces' old corners",
        [
            (
                "core/mesh/tables.py",
                "        touched = np.r_[changed, np.arange(T0, len(faces))]\n",
                "        touched = np.arange(T0, len(faces))\n",
            )
        ],
        [CORNER_TABLE],
    ),
    (
        "moved centre: a successor found among the split corners taken as a corner index",
        [
            (
                "core/mesh/tables.py",
                "        succ[sel] = np.where(local >= 0, sel[np.maximum(local, 0)], -1)\n",
                "        succ[sel] = local\n",
            )
        ],
        [CORNER_TABLE],
    ),
    (
        "moved centre: the shooter's twin of a half-edge taken from the wrong edge of its neighbour",
        [("core/mesh/tables.py", "pred - pred % 3 + (pred + 2) % 3", "pred - pred % 3 + (pred + 1) % 3")],
        [f"{CORNER_TABLE}::test_twins_from_the_corner_table_are_the_sorted_half_edges_twins"],
    ),
]
