#!/usr/bin/env python3
"""``make mutate``: plant plausible bugs, one at a time, and check that the tests catch every one.

Each mutant is a list of exact (file, old snippet, new snippet) replacements. All are checked
against the working tree first: every snippet must occur exactly once, so a refactor shows up as
"does not apply" (exit 2) instead of a mutant that silently tests nothing. Then, in a temporary
copy of the repository (the real one is never touched), the tests that guard the code run
unmutated (they must pass), and for each mutant the listed tests run with ``-x``: the mutant is
*caught* when a test fails. The table is printed; the exit status is 1 if any mutant survived
(or a run broke: a mutant must be a valid program), 0 when every one was caught.

Mutants of ``addon/`` (scripts/mutants_addon.py) are caught by a few tests of the extension suite,
run under a Blender line's interpreter (``--addon-python``; default: .venv-5.3 of the repository's
main checkout): those tests build the extension zip from the mutated copy and install it, so the
mutant is what Blender runs.

Usage: python scripts/mutate.py [--list] [--only SUBSTRING] [--timeout SECONDS] [--addon-python PATH]
                                [--no-addon]
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import mutants_addon
import mutants_bake
import mutants_decal
import mutants_live
import mutants_polygon

ROOT = Path(__file__).resolve().parents[1]

PLANAR = "tests/core/test_references_planar.py"
RECON = "tests/core/test_references_reconstruction.py"
SURF = "tests/core/test_references_surfaces.py"
APPS = "tests/core/test_references_applications.py"
OPTS = "tests/core/test_references_options.py"
INJ = "tests/core/test_injectivity.py"
ARGS = "tests/core/test_arguments.py"
CORR = "tests/core/test_correspondence_minimum.py"
INSIDE = "tests/core/test_inside_set.py"
SECTIONS = "tests/core/test_region_sections.py"


@dataclass
class Mutant:
    name: str
    edits: list  # [(file, old, new), ...]
    tests: list  # pytest node ids / files that must catch it
    addon: bool = False  # caught by the extension suite (run under --addon-python)


MUTANTS = [
    # ---------------------------------------------------------------- the review's table
    Mutant(
        "swap two corners' weights",
        [
            (
                "core/pipeline.py",
                "            w = planar_coordinates(self.gradient[keep], planar)\n",
                "            w = planar_coordinates(self.gradient[keep], planar)[:, [1, 0] + list(range(2, len(self.corners)))]\n",
            )
        ],
        [f"{APPS}::test_reversing_the_corner_order_reverses_the_coordinates"],
    ),
    Mutant(
        "Euclidean instead of geodesic distances (exp^-1 and inside test)",
        [
            (
                "core/inside/classify.py",
                "    ct, dist = local.ct, local.dist\n",
                "    ct, dist, corners = local.ct, local.dist, local.corners\n"
                "    X = local.region.vertices\n"
                "    dist = np.where(np.isfinite(dist), np.sqrt(((X[:, None] - X[corners][None]) ** 2).sum(-1)), np.inf)\n",
            )
        ],
        [f"{SURF}::test_gradient_polygons_on_a_tube_match_its_development"],
    ),
    Mutant(
        "first segment = chord v_i - p projected onto the tangent plane (rescaled to d)",
        [
            (
                "core/inside/classify.py",
                "    g = exp_map_inverse(ct, frames, dist, cand, fs)\n",
                "    X, corners = local.region.vertices, local.corners\n"
                "    ch = X[corners][None] - X[cand][:, None]\n"
                "    ch = np.stack([(ch * frames.u[cand][:, None]).sum(-1), (ch * frames.v[cand][:, None]).sum(-1)], -1)\n"
                "    nrm = np.sqrt((ch ** 2).sum(-1))[..., None]\n"
                "    g = ch / np.where(nrm > 0, nrm, 1.0) * dist[cand][..., None]\n",
            )
        ],
        [f"{SURF}::test_gradient_polygons_on_a_tube_match_its_development"],
    ),
    Mutant(
        "no rescale to d(p) after the tangent projection",
        [
            (
                "core/exp_map/frames.py",
                "        out = np.stack([np.where(flat, 1.0, x / ln), np.where(flat, 0.0, y / ln)], -1)\n",
                "        out = np.stack([np.where(flat, 1.0, x), np.where(flat, 0.0, y)], -1)\n",
            )
        ],
        [f"{SURF}::test_gradient_polygons_on_a_tube_match_its_development"],
    ),
    Mutant(
        "flatten without Welch-Witkin's 2 pi angle scaling",
        [
            (
                "core/exp_map/frames.py",
                "            ang = self.scale[p] * (self.start[corner] + phi)\n",
                "            ang = self.start[corner] + phi\n",
            )
        ],
        [f"{SURF}::test_apex_gradient_polygon_closes_around_the_origin"],
    ),
    Mutant(
        "centre of mass stopping at the best vertex (no triangle step)",
        [
            (
                "core/reconstruct/center_of_mass.py",
                "        redo = np.flatnonzero(~bracketed | ",
                "        redo = np.flatnonzero(True | ",
            ),
            (
                "core/reconstruct/center_of_mass.py",
                "        keep = np.isfinite(val[r, k]) & (val[r, k] < own)\n",
                "        keep = np.zeros(q, dtype=bool)\n",
            ),
        ],
        [f"{RECON}::test_reconstruction_at_non_vertex_points_on_the_plane"],
    ),
    Mutant(
        "mean_value computing Wachspress",
        [("core/weights/planar.py", '    "mean_value": mean_value,\n', '    "mean_value": wachspress,\n')],
        [f"{PLANAR}::test_mean_value_equals_tan_half_angle_formula"],
    ),
    Mutant(
        "decal rotation ignored",
        [
            (
                "core/outputs/interpolation.py",
                "    uv = uv @ np.array([[c, s], [-s, c]])\n",
                "    uv = uv\n",
            )
        ],
        [f"{APPS}::test_decal_corners_land_where_rotation_flip_and_scale_put_them"],
    ),
    Mutant(
        "decal rotation sign reversed",
        [
            (
                "core/outputs/interpolation.py",
                "    c, s = np.cos(rotation), np.sin(rotation)\n",
                "    c, s = np.cos(rotation), np.sin(-rotation)\n",
            )
        ],
        [f"{APPS}::test_decal_corners_land_where_rotation_flip_and_scale_put_them"],
    ),
    Mutant(
        "exact mode switched off",
        [
            (
                "core/pipeline.py",
                "        if self.exact:\n            t3 = time.perf_counter()\n",
                "        if False:\n            t3 = time.perf_counter()\n",
            )
        ],
        [f"{SURF}::test_gradient_polygons_on_the_sphere_match_the_closed_form"],
    ),
    # ---------------------------------------------------------------- the further list
    Mutant(
        "vertex normals with area weights instead of Max's",
        [
            (
                "core/mesh/tables.py",
                "        w = (np.sin(self.angle) / (self.la * self.lb))[:, None] * np.cross(self.e1, self.e2)\n",
                "        w = (np.sin(self.angle) * (self.la * self.lb))[:, None] * np.cross(self.e1, self.e2)\n",
            )
        ],
        [f"{APPS}::test_max_normals_are_exact_on_a_sphere"],
    ),
    Mutant(
        "one-ring orientation flipped (successor = the clockwise neighbour)",
        [
            (
                "core/mesh/tables.py",
                "    key_pa = p * m + a\n",
                "    key_pa = p * m + b\n",
            ),
            (
                "core/mesh/tables.py",
                "    want = p * m + b\n",
                "    want = p * m + a\n",
            ),
        ],
        [f"{SURF}::test_gradient_polygons_on_a_tube_match_its_development"],
    ),
    Mutant(
        "off-by-one in the side polylines (last point dropped)",
        [
            (
                "core/pipeline.py",
                "            self._sides = [t.points for t in traced]\n",
                "            self._sides = [t.points[:-1] for t in traced]\n",
            )
        ],
        [f"{SURF}::test_sides_on_a_tube_are_its_geodesics"],
    ),
    Mutant(
        "sides join corner i to corner i+2",
        [("core/inside/sides.py", "    j = (i + 1) % n\n", "    j = (i + 2) % n\n")],
        [f"{SURF}::test_sides_on_a_tube_are_its_geodesics"],
    ),
    Mutant(
        "inside test's winding sign (only counter-clockwise polygons have an inside)",
        [
            (
                "core/inside/classify.py",
                "    flag = index_mask(m, np.r_[cand[onb | (w == o)], corners])\n",
                "    flag = index_mask(m, np.r_[cand[onb | (w == 1)], corners])\n",
            )
        ],
        [f"{APPS}::test_reversing_the_corner_order_reverses_the_coordinates"],
    ),
    Mutant(
        "colour interpolation's corner order (values rolled by one corner)",
        [
            (
                "core/outputs/interpolation.py",
                "    return w @ v if v.ndim > 1 else w @ v\n",
                "    return w @ np.roll(v, 1, axis=0)\n",
            )
        ],
        [f"{APPS}::test_interpolation_keeps_the_corner_order"],
    ),
    # ---------------------------------------------------------------- more
    Mutant(
        "mean value: tan(a_{i+1}/2) instead of tan(a_{i-1}/2)",
        [
            (
                "core/weights/planar.py",
                "    w = (np.roll(ts, 1, axis=1) + ts) * inv_r\n",
                "    w = (np.roll(ts, -1, axis=1) + ts) * inv_r\n",
            )
        ],
        [f"{PLANAR}::test_mean_value_equals_tan_half_angle_formula"],
    ),
    Mutant(
        "discrete harmonic with the mean value exponent (p = 1)",
        [
            (
                "core/weights/planar.py",
                '_three_point(polygons, 2, "discrete_harmonic")',
                '_three_point(polygons, 1, "discrete_harmonic")',
            )
        ],
        [f"{PLANAR}::test_discrete_harmonic_equals_cotangent_formula"],
    ),
    Mutant(
        "maximum entropy prior shifted by one side",
        [
            (
                "core/weights/planar.py",
                "    logp, _ = _log_products(rho)",
                "    logp, _ = _log_products(np.roll(rho, 1, axis=1))",
            )
        ],
        [f"{PLANAR}::test_maximum_entropy_satisfies_its_optimality_conditions"],
    ),
    Mutant(
        "Lagrange: the delta on the farthest corner",
        [
            (
                "core/weights/planar.py",
                "        k = np.argmin(r[rows], axis=1)\n",
                "        k = np.argmax(r[rows], axis=1)\n",
            )
        ],
        ["tests/core/test_planar_coordinates.py::test_lagrange_property"],
    ),
    Mutant(
        "virtual source unfolded onto p's side of the edge",
        [
            (
                "core/exp_map/log_map.py",
                "        Sy = (x * By - h * ABx) * invL\n",
                "        Sy = (x * By + h * ABx) * invL\n",
            )
        ],
        [f"{SURF}::test_gradient_polygons_on_a_tube_match_its_development"],
    ),
    Mutant(
        "shooter: direction not turned across an edge",
        [
            (
                "core/exp_map/shooter.py",
                "        d = along[:, None] * eu - across[:, None] * w_new\n",
                "        d = along[:, None] * eu + across[:, None] * w_new\n",
            )
        ],
        [f"{SURF}::test_shooter_follows_helices_on_a_tube"],
    ),
    Mutant(
        "shooter, scalar path (few rays): direction not turned across an edge",
        [
            (
                "core/exp_map/scalar_ray.py",
                "    d0, d1, d2 = along * q0 - across * v0, along * q1 - across * v1, along * q2 - across * v2\n",
                "    d0, d1, d2 = along * q0 + across * v0, along * q1 + across * v1, along * q2 + across * v2\n",
            )
        ],
        ["tests/core/test_shooter.py::test_scalar_and_vectorised_paths_agree_bit_for_bit"],
    ),
    Mutant(
        "shooter, scalar path (few rays): a touching exit not ranked last",
        [
            (
                "core/exp_map/scalar_ray.py",
                "                s = 1e300  # rank touching exits last\n",
                "                pass\n",
            )
        ],
        # since rays through vertices pass through them, touching exits are only met a hair beside one
        ["tests/core/test_shooter.py::test_rays_a_hair_beside_a_vertex_agree_bit_for_bit_and_stay_straight"],
    ),
    Mutant(
        "shooter: a ray through a vertex leaves it at its whole angle Theta, not Theta / 2 (turns back)",
        [
            (
                "core/exp_map/vertex_pass.py",
                "        half = ct._half_angle = 0.5 * np.bincount(ct.p, weights=ct.angle, minlength=ct.n_vertices)\n",
                "        half = ct._half_angle = 1.0 * np.bincount(ct.p, weights=ct.angle, minlength=ct.n_vertices)\n",
            )
        ],
        [
            "tests/core/test_shooter.py::test_straightest_geodesics_through_a_curved_vertex_leave_it_at_half_its_angle"
        ],
    ),
    Mutant(
        "shooter, scalar path (few rays): a ray through a vertex crosses the exit edge as anywhere else",
        [
            (
                "core/exp_map/scalar_ray.py",
                "            if arrive:  # through it\n",
                "            if False:\n",
            )
        ],
        ["tests/core/test_shooter.py::test_scalar_and_vectorised_paths_agree_bit_for_bit"],
    ),
    Mutant(
        "centre of mass: no walk beyond the best vertex's triangles",
        [
            (
                "core/reconstruct/center_of_mass.py",
                "        for it in range(1, max_steps + 1):\n",
                "        for it in range(1, 1):\n",
            )
        ],
        [f"{RECON}::test_reconstruction_at_non_vertex_points_on_the_plane"],
    ),
    Mutant(
        "centre of mass: walk across the wrong edge",
        [
            (
                "core/reconstruct/center_of_mass.py",
                "            kk = np.argmin(lam[active], axis=1)\n",
                "            kk = np.argmax(lam[active], axis=1)\n",
            )
        ],
        [f"{RECON}::test_reconstruction_at_non_vertex_points_on_the_plane"],
    ),
    Mutant(
        "centre of mass: a walk that ends in a cycle is not accepted",
        [
            (
                "core/reconstruct/center_of_mass.py",
                "        cycled = ~bracketed & np.isfinite(best_score) & (best_score > -0.1)\n",
                "        cycled = np.zeros_like(bracketed)\n",
            )
        ],
        [f"{RECON}::test_reconstruction_at_non_vertex_points_on_the_sphere"],
    ),
    Mutant(
        "correspondence searches only the polygon (no margin)",
        [("core/pipeline.py", "    MARGIN_RINGS = 3\n", "    MARGIN_RINGS = 0\n")],
        [f"{RECON}::test_correspondence_maps_to_the_affine_image_and_reports_points_outside"],
    ),
    Mutant(
        "points mapped outside the target polygon reported inside",
        [
            (
                "core/reconstruct/center_of_mass.py",
                "            inside[check] = (np.abs(np.rint(wn)) >= 1) | on_boundary(g, np.sqrt((g**2).sum(-1)))\n",
                "            inside[check] = True\n",
            )
        ],
        [f"{RECON}::test_correspondence_maps_to_the_affine_image_and_reports_points_outside"],
    ),
    Mutant(
        "center_of_mass() rebuilds the polygon in the default mode",
        [
            (
                "core/pipeline.py",
                "        SurfacePolygon(vertices, faces, corners, tangent=tangent, exact=exact, workers=workers)\n",
                "        SurfacePolygon(vertices, faces, corners, workers=workers)\n",
            )
        ],
        [f"{RECON}::test_reconstruction_uses_the_settings_the_weights_came_from"],
    ),
    Mutant(
        "decal flip mirrors v instead of u",
        [
            (
                "core/outputs/interpolation.py",
                "        uv[:, 0] = -uv[:, 0]\n",
                "        uv[:, 1] = -uv[:, 1]\n",
            )
        ],
        [f"{APPS}::test_decal_corners_land_where_rotation_flip_and_scale_put_them"],
    ),
    Mutant(
        "regular n-gon target not rotated to a horizontal first side",
        [
            (
                "core/outputs/interpolation.py",
                "    a = -np.pi / 2 - np.pi / n + 2 * np.pi * np.arange(n) / n\n",
                "    a = -np.pi / 2 + 2 * np.pi * np.arange(n) / n\n",
            )
        ],
        [f"{APPS}::test_regular_ngon_decal_target_has_its_first_side_at_the_bottom"],
    ),
    Mutant(
        "worker pool silently falls back to serial",
        [("core/distances/geodesic.py", "    if n > 1 and first < len(tasks):\n", "    if False:\n")],
        [f"{OPTS}::test_workers_run_the_propagations_in_other_processes"],
    ),
    Mutant(
        "geodesic_polygon ignores its rotation",
        [
            (
                "core/corners/polygon.py",
                "    a = rotation + 2 * np.pi * np.arange(n) / n\n    target = radius * np.stack([np.cos(a), np.sin(a)], 1)\n",
                "    a = 2 * np.pi * np.arange(n) / n\n    target = radius * np.stack([np.cos(a), np.sin(a)], 1)\n",
            )
        ],
        [f"{OPTS}::test_geodesic_polygon_places_corners_on_the_geodesic_circle"],
    ),
    Mutant(
        "second scenario's log map interpolates from the wrong end of the edge",
        [
            (
                "core/exp_map/log_map.py",
                "            ang[todo[k]] = aa + t[k] * diff\n",
                "            ang[todo[k]] = aa + (1 - t[k]) * diff\n",
            )
        ],
        [f"{OPTS}::test_coordinates_at_point_on_a_jittered_plane"],
    ),
    Mutant(
        "correspondence target built in the default tangent mode",
        [
            (
                "core/reconstruct/correspondence.py",
                "        SurfacePolygon(V, F, c, tangent=tangent, progress=step(*part), exact=exact, workers=workers)\n",
                "        SurfacePolygon(\n"
                "            V, F, c, tangent=tangent if part[0] == 0 else \"project\", progress=step(*part), exact=exact,\n"
                "            workers=workers,\n"
                "        )\n",
            )
        ],
        [f"{OPTS}::test_correspondence_reconstructs_in_the_target_in_the_chosen_mode"],
    ),
    Mutant(
        "project mode projects folded one-rings too (no intrinsic fallback)",
        [("core/exp_map/frames.py", "            self.folded[ct.p[flip]] = True\n", "            pass\n")],
        [f"{INJ}::test_a_thin_fold_inside_the_polygon_leaves_no_hole"],
    ),
    Mutant(
        "a hole in the inside is not refused",
        [("core/inside/injectivity.py", "    if len(inside.holes):\n", "    if False:\n")],
        [f"{INJ}::test_a_fold_that_would_leave_a_hole_is_refused_naming_the_face"],
    ),
    Mutant(
        "the exterior wedge at a corner counts as a hole",
        [("core/inside/classify.py", "    seed[ee[is_corner[ee[:, 0]], 1]] = True\n", "    pass\n")],
        [f"{INJ}::test_the_exterior_wedge_at_a_corner_is_not_a_hole"],
    ),
    Mutant(
        "sides winding around a tube are not refused (no cut-locus rim test)",
        [("core/inside/injectivity.py", "    if len(inside.cut):\n", "    if False:\n")],
        [f"{INJ}::test_sides_winding_around_a_tube_are_refused_at_every_resolution"],
    ),
    Mutant(
        "far-apart corners keep growing regions instead of taking the whole piece",
        [("core/region/growth.py", "WHOLE_FRACTION = 0.4\n", "WHOLE_FRACTION = 2.0\n")],
        ["tests/core/test_region.py::test_far_apart_corners_propagate_once_on_the_whole_piece"],
    ),
    Mutant(
        "the rim bound is taken at the edge's midpoint, not where the distance can dip lowest",
        [
            (
                "core/region/certificate.py",
                "    t = np.clip(0.5 * (da - db + L), 0.0, L)\n",
                "    t = 0.5 * L\n",
            )
        ],
        [
            "tests/core/test_region.py::test_rim_exit_bound_is_the_least_length_of_a_path_through_the_edge",
            "tests/core/test_region.py::test_certificate_refuses_a_one_ring_region_on_a_star",
        ],
    ),
    Mutant(
        "the rim bound forgets that the distance can fall along the edge (mean of its ends)",
        [
            (
                "core/region/certificate.py",
                "    g = np.maximum(da - t, db - (L - t))\n",
                "    g = 0.5 * (da + db)\n",
            )
        ],
        [
            "tests/core/test_region.py::test_rim_exit_bound_is_the_least_length_of_a_path_through_the_edge",
            "tests/core/test_region.py::test_certificate_refuses_a_one_ring_region_on_a_star",
        ],
    ),
    Mutant(
        "the certificate's filter trusts the rounded Gram distances (no margin for their rounding)",
        [
            (
                "core/region/certificate.py",
                "        close = lb[None] + py - d[idx[sl]][:, None] < 1e-9 * (1.0 + d[idx[sl]][:, None]) + gram\n",
                "        close = lb[None] + py - d[idx[sl]][:, None] < 1e-9 * (1.0 + d[idx[sl]][:, None])\n",
            )
        ],
        ["tests/core/test_region.py::test_rim_shortfall_sees_a_point_next_to_an_exit_point"],
    ),
    Mutant(
        "the rim certificate passes every distance (a corner whose region is short is never grown)",
        [
            (
                "core/region/certificate.py",
                "    if len(c.rim_bound) == 0 or len(idx) == 0:\n        return short\n",
                "    return short\n",
            )
        ],
        [
            "tests/core/test_region_sizes.py::"
            "test_convex_polygons_of_16_to_40_edges_read_the_whole_meshs_distances[stanford-bunny.obj-1-3]"
        ],
    ),
    Mutant(
        "the section bound adds the section's reach to the chord (c + 2ρ: above the geodesic)",
        [
            (
                "core/region/sections.py",
                "        got = (np.sqrt(a**2 + rho**2) + np.sqrt(b**2 + rho**2)) * (1.0 - 1e-9)\n",
                "        got = (a + b + 2 * rho) * (1.0 - 1e-9)\n",
            )
        ],
        [f"{SECTIONS}::test_section_bound_on_a_sphere_is_at_most_the_geodesic_and_near_the_closed_form"],
    ),
    Mutant(
        "the section bound skips a face whose centre is beyond the reach though the face comes closer",
        [
            (
                "core/region/sections.py",
                "        j, f = np.nonzero(dc <= cap[sl, None] + rad[None])\n",
                "        j, f = np.nonzero(dc <= cap[sl, None])\n",
            )
        ],
        [f"{SECTIONS}::test_section_bound_is_the_chord_when_a_sheet_crosses_the_chord"],
    ),
    Mutant(
        "every pair the section bound looks at is certified (its shortfall dropped)",
        [
            (
                "core/region/certificate.py",
                "        over[b] = target[b] - section_bound(surface, Y[b], X[b], target[b])\n",
                "        over[b] = np.minimum(0.0, target[b] - section_bound(surface, Y[b], X[b], target[b]))\n",
            )
        ],
        [f"{SECTIONS}::test_the_section_certificate_passes_no_wrong_distance_on_a_one_ring_region[star]"],
    ),
    Mutant(
        "the rim certificate uses the chord alone (no section bound): large bent polygons retry",
        [("core/region/growth.py", "SECTIONS = True\n", "SECTIONS = False\n")],
        [
            "tests/core/test_region_sizes.py::"
            "test_the_bunnys_large_convex_octagons_propagate_every_corner_once[octagon]"
        ],
    ),
    Mutant(
        "a small polygon starts from the large polygons' rings and slack",
        [("core/region/growth.py", "    small = edges < SMALL_EDGES\n", "    small = False\n")],
        ["tests/core/test_region.py::test_small_polygon_regions_are_within_three_times_its_faces"],
    ),
    Mutant(
        "a small polygon starts from fewer rings than the construction reads",
        [
            (
                "core/region/growth.py",
                "    k0 = max(SMALL_RINGS if small else MIN_RINGS, int(read_rings), int(np.ceil(RINGS_PER_EDGE * edges)))\n",
                "    k0 = max(SMALL_RINGS if small else MIN_RINGS, int(np.ceil(RINGS_PER_EDGE * edges)))\n",
            )
        ],
        [
            "tests/core/test_region.py::test_a_small_polygon_with_two_outer_rings_starts_from_the_rings_it_reads"
        ],
    ),
    Mutant(
        "the injectivity refusal names the first corner, not the one next to the wrong-way vertices",
        [
            (
                "core/inside/injectivity.py",
                "        c = int(np.bincount(near, minlength=n).argmax())\n",
                "        c = 0\n",
            )
        ],
        [f"{INJ}::test_the_injectivity_refusal_names_the_corner_next_to_the_wrong_way_vertices"],
    ),
    Mutant(
        "a forked child keeps its parent's worker pool",
        [
            (
                "core/distances/pool.py",
                "    os.register_at_fork(after_in_child=_forget_pool_in_child)\n",
                "    pass\n",
            )
        ],
        ["tests/core/test_workers.py::test_a_forked_child_never_uses_its_parents_workers"],
    ),
    # ---------------------------------------------------------------- the decal's edge
    Mutant(
        "outer ring keeps rows that are no coordinates (no centre-of-mass check)",
        [
            (
                "core/outputs/coordinates.py",
                "        & (res <= tolerance * np.maximum(scale, 1e-300))\n",
                "",
            )
        ],
        ["tests/core/test_decal_edge.py::test_maximum_entropy_has_no_outer_ring"],
    ),
    Mutant(
        "outer ring's negative coordinates clipped to zero (renormalised)",
        [
            (
                "core/outputs/coordinates.py",
                "            w[rows] = planar_coordinates(g[rows], planar)\n",
                "            w[rows] = np.abs(planar_coordinates(g[rows], planar))\n"
                "            w[rows] /= w[rows].sum(1, keepdims=True)\n",
            )
        ],
        ["tests/core/test_decal_edge.py::test_outer_ring_has_linear_precision_on_the_plane"],
    ),
    # ---------------------------------------------------------------- exact placement
    Mutant(
        "geodesic_polygon snaps its corners to vertices by default",
        [
            (
                "core/corners/polygon.py",
                "    rotation: float = 0.0,\n    *,\n    snap: bool = False,\n",
                "    rotation: float = 0.0,\n    *,\n    snap: bool = True,\n",
            )
        ],
        ["tests/core/test_input_checks.py::test_geodesic_polygon_places_corners_exactly_by_default"],
    ),
    Mutant(
        "Placer reuses a centre's region for another centre",
        [
            (
                "core/corners/frame.py",
                "            if k == key and r >= reach:\n",
                "            if r >= reach:\n",
            )
        ],
        ["tests/core/test_surface_points.py::test_placer_redo_steps_are_the_same_exact_rectangles"],
    ),
    Mutant(
        "a rectangle whose corners insertion put onto edges is refused (the allowance for the move dropped)",
        [
            (
                "core/corners/rectangle.py",
                "        0 < snap and side_miss <= SIDE_RTOL + snap and diagonal_miss <= SIDE_RTOL\n",
                "        0 > snap and side_miss <= SIDE_RTOL + snap and diagonal_miss <= SIDE_RTOL\n",
            )
        ],
        [
            "tests/core/test_surface_points.py::test_rectangle_on_a_blender_grid_with_corners_on_its_lines_is_placed"
        ],
    ),
    Mutant(
        "a moved centre is inserted into the last region at the wrong point (barycentrics reversed)",
        [
            (
                "core/corners/frame.py",
                "[SurfacePoint(int(cand[j]), _clean(bc[[j]])[0])])\n",
                "[SurfacePoint(int(cand[j]), _clean(bc[[j]])[0][::-1])])\n",
            )
        ],
        [
            "tests/core/test_surface_points.py::test_a_moved_centre_inside_the_last_region_reuses_it_and_places_the_same_rectangle"
        ],
    ),
    Mutant(
        "the rectangle's Newton step takes a side's direction at its source the wrong way round",
        [
            (
                "core/corners/side_lengths.py",
                "            tangents[(s, t)] = -back[j]\n",
                "            tangents[(s, t)] = back[j]\n",
            )
        ],
        [
            "tests/core/test_surface_points.py::test_the_rectangle_jacobian_from_the_sides_end_directions_matches_finite_differences"
        ],
    ),
    Mutant(
        "a side not reached within its bound is measured again within the same bound (never extended)",
        [
            (
                "core/corners/side_lengths.py",
                "            B[k] = guess[k] + max(3 * (B[k] - guess[k]), 2 * h)\n",
                "            B[k] = guess[k] + (B[k] - guess[k])\n",
            )
        ],
        [
            "tests/core/test_surface_points.py::"
            "test_sides_measured_from_a_guess_too_short_are_extended_to_the_exact_lengths"
        ],
    ),
    Mutant(
        "a rectangle the planar first guess misses is not grown from a smaller one",
        [
            (
                "core/corners/placement.py",
                "            return self._grow(center, w, hgt, float(rotation), reference, ex)\n",
                "            raise ex\n",
            )
        ],
        ["tests/core/test_surface_points.py::test_rectangles_on_the_cat_are_found_where_they_exist"],
    ),
    Mutant(
        "two outer rings certified like one (the certificate reads two rings whatever the depth)",
        [
            (
                "core/pipeline.py",
                "            read_rings=1 + self.ring_depth,\n",
                "            read_rings=2,\n",
            )
        ],
        ["tests/core/test_decal_edge.py::test_outer_rings_are_certified_with_the_inside"],
    ),
    Mutant(
        "a vertex on a side that the inside encloses counts as a hole",
        [("core/inside/classify.py", "SIDE_SNAP = 0.5\n", "SIDE_SNAP = 0.0\n")],
        [f"{INJ}::test_a_vertex_on_a_side_that_the_inside_encloses_is_inside"],
    ),
    Mutant(
        "a worker reuses its solver for another mesh",
        [
            (
                "core/distances/pool.py",
                "                if self.mesh == key[j]:\n",
                "                if self.mesh is not None:\n",
            )
        ],
        ["tests/core/test_workers.py::test_workers_keep_each_mesh_once_per_call_and_switch_between_meshes"],
    ),
    # ---------------------------------------------------------------- arguments and sizes
    Mutant(
        "a large rotation used as given (not reduced modulo 2 pi)",
        [
            (
                "core/inputs.py",
                "    return float(reduce_angles(v)) if abs(v) > TURN else v\n",
                "    return v\n",
            )
        ],
        [f"{ARGS}::test_a_large_rotation_places_the_rectangle_of_its_remainder"],
    ),
    Mutant(
        "the surface's extent bound without its factor 2 and its last edge (refuses sizes that fit)",
        [
            (
                "core/region/extent.py",
                "    return 2.0 * longest * (int(hops.max()) + 1)\n",
                "    return 0.5 * longest * int(hops.max())\n",
            )
        ],
        [f"{ARGS}::test_the_extent_bound_is_never_below_a_geodesic_distance"],
    ),
    Mutant(
        "closest_points takes a NaN max_distance (the distance check turned off)",
        [
            (
                "core/corners/surface_point.py",
                "    if max_distance is not None:\n        max_distance = as_length(max_distance, "
                "\"max_distance\", allow_zero=True)\n",
                "",
            )
        ],
        [f"{ARGS}::test_other_scalar_arguments_are_checked"],
    ),
    Mutant(
        "a point inserted into a copy of the mesh named as a vertex of it",
        [
            (
                "core/errors.py",
                "    extra = idx >= n_input if n_input is not None else np.zeros(len(idx), dtype=bool)\n",
                "    extra = np.zeros(len(idx), dtype=bool)\n",
            )
        ],
        [f"{ARGS}::test_a_duplicate_face_message_names_only_vertices_of_the_mesh"],
    ),
    Mutant(
        "centre of mass starts from the vertex with the smallest |grad U| instead of the smallest U",
        [
            (
                "core/reconstruct/center_of_mass.py",
                "            best[i : i + step] = self.allowed[np.argmin(w[i : i + step] @ self.D2.T, axis=1)]\n",
                (
                    "            best[i : i + step] = self.allowed[np.argmin((np.einsum('qn,knd->qkd', w[i : i + step], "
                    "self.gradient) ** 2).sum(-1), axis=1)]\n"
                ),
            )
        ],
        [
            f"{CORR}::test_points_next_to_corners_land_on_the_truth_at_local_minima_of_U",
            f"{CORR}::test_camel_poses_map_to_local_minima_of_U",
        ],
    ),
    Mutant(
        "centre of mass: the zero of the estimated grad U accepted without checking U around it",
        [
            (
                "core/reconstruct/center_of_mass.py",
                "        redo = np.flatnonzero(~bracketed | ~(potential <= ring_min + MINIMUM_TOL * self.edge2[face]))\n",
                "        redo = np.flatnonzero(~bracketed)\n",
            ),
            (
                "core/reconstruct/center_of_mass.py",
                "        if (known & ~minimum).any():\n",
                "        if False:\n",
            ),
        ],
        [f"{CORR}::test_camel_poses_map_to_local_minima_of_U"],
    ),
    Mutant(
        "centre of mass: the minimiser over a triangle's third side solved with the wrong sign",
        [
            (
                "core/reconstruct/center_of_mass.py",
                "    t_s = np.clip((c2 - c1 + 2 * (g22 - g12)) / (2 * safe(g33)), 0, 1)\n",
                "    t_s = np.clip((c1 - c2 + 2 * (g22 - g12)) / (2 * safe(g33)), 0, 1)\n",
            )
        ],
        [f"{CORR}::test_the_minimiser_over_a_triangle_is_that_of_the_quadratic"],
    ),
    # ---------------------------------------------------------------- the generated reference pages
    Mutant(
        "the Python API page is generated without the docstrings",
        [("scripts/make_docs.py", '    out += [doc, ""]\n', '    out += [""]\n')],
        [
            "tests/core/test_docs_reference.py::test_python_api_page_is_what_the_generator_writes_from_core_all"
        ],
    ),
    # ---------------------------------------------------------------- the inside set
    Mutant(
        "the inside chosen by connectivity to the corners alone (the traced sides' enclosure unused)",
        [
            (
                "core/inside/classify.py",
                "    if enc is not None:\n"
                "        anchor = np.r_[corners, np.flatnonzero(flag & (enc.inside | enc.on_curve | enc.cut_off))]\n",
                "    if False:\n"
                "        anchor = np.r_[corners, np.flatnonzero(flag & (enc.inside | enc.on_curve | enc.cut_off))]\n",
            )
        ],
        [f"{INSIDE}::test_decal_rectangles_on_a_uv_sphere_hold_every_enclosed_vertex"],
    ),
    Mutant(
        "collinear corners accepted (no area check)",
        [("core/inside/injectivity.py", "DEGENERATE_QUOTIENT = 1e-3\n", "DEGENERATE_QUOTIENT = 0.0\n")],
        [f"{INSIDE}::test_polygons_without_area_are_refused"],
    ),
    Mutant(
        "an edge the sides cross twice counted as crossed (parity dropped)",
        [
            (
                "core/inside/sides.py",
                "    odd = np.isin(und[:, 0] * m + und[:, 1], ck[cc % 2 == 1])\n",
                "    odd = np.isin(und[:, 0] * m + und[:, 1], ck)\n",
            )
        ],
        [INSIDE],
    ),
    Mutant(
        "a rectangle too large for any geodesic ball solved instead of refused",
        [
            (
                "core/corners/placement.py",
                "        self._refuse_unfit(v, max(w, hgt), f\"a {w:g} x {hgt:g} rectangle\")\n",
                "",
            )
        ],
        [f"{ARGS}::test_a_rectangle_no_geodesic_ball_can_hold_is_refused_before_solving"],
    ),
    Mutant(
        "the Placer skips the geodesic-ball refusal on a piece where any smaller rectangle passed it",
        [
            (
                "core/corners/placement.py",
                "        if size <= self._fits.get(piece, 0.0):\n",
                "        if piece in self._fits:\n",
            )
        ],
        [f"{ARGS}::test_a_rectangle_too_large_for_a_geodesic_ball_is_refused_after_a_smaller_one_was_placed"],
    ),
    Mutant(
        "the Placer takes a failed try at the piece's extent bound for a pass (every size then skips the refusal)",
        [
            (
                "core/corners/placement.py",
                "                pass  # some sizes do not fit here: test this one\n",
                "                self._fits[piece] = self.extent(v)\n                return\n",
            )
        ],
        [f"{ARGS}::test_a_rectangle_too_large_for_a_geodesic_ball_is_refused_after_a_smaller_one_was_placed"],
    ),
    Mutant(
        "geodesic_polygon's rectangle returned without checking that it has coordinates",
        [
            (
                "core/corners/polygon.py",
                "        SurfacePolygon(vertices, faces, corners)\n        return corners\n",
                "        return corners\n",
            )
        ],
        [f"{INSIDE}::test_a_placed_rectangle_has_coordinates_or_is_refused_with_the_size_that_does"],
    ),
    # ---------------------------------------------------------------- the redo's fused last measurement
    Mutant(
        "the coordinates' corner distances end the rectangle's solve without judging its sides",
        [
            (
                "core/corners/rectangle_solve.py",
                "        return (pts, pol) if converged else None\n",
                "        return (pts, pol)\n",
            )
        ],
        [
            "tests/core/test_rectangle_polygon.py::"
            "test_a_last_measurement_by_the_coordinates_that_misses_is_solved_on"
        ],
    ),
    Mutant(
        "the coordinates measure each side from the wrong corner's field (never converged: no fast path)",
        [
            (
                "core/corners/rectangle_solve.py",
                "        ahead, back = cd[nxt, np.arange(n)], cd[np.arange(n), nxt]\n",
                "        ahead, back = cd[np.arange(n), np.arange(n)], cd[np.arange(n), nxt]\n",
            )
        ],
        [
            "tests/core/test_rectangle_polygon.py::"
            "test_rectangle_with_its_coordinates_gives_the_reference_corners_and_coordinates"
        ],
    ),
    Mutant(
        "the coordinates measure a step whatever the last step's rate predicts (a polygon that misses)",
        [
            (
                "core/corners/rectangle.py",
                "    return before is None or miss * min(1.0, miss / before) <= 0.5 * SIDE_RTOL\n",
                "    return True\n",
            )
        ],
        ["tests/core/test_rectangle_polygon.py::test_no_redo_step_builds_its_coordinates_twice"],
    ),
    Mutant(
        "a Newton step's corners are measured where the step put them, not shot again (no landing correction)",
        [("core/corners/rectangle.py", "LANDING_ROUNDS = 3\n", "LANDING_ROUNDS = 0\n")],
        [
            "tests/core/test_rectangle_polygon.py::test_a_warm_redo_step_on_the_wavy_sheet_takes_two_or_three_rounds_of_side_propagations"
        ],
    ),
    Mutant(
        "the landing correction predicts the sides from the corners' displacement the wrong way round",
        [("core/corners/rectangle.py", "    dX = ends - m.ends\n", "    dX = m.ends - ends\n")],
        [
            "tests/core/test_rectangle_polygon.py::test_a_warm_redo_step_on_the_wavy_sheet_takes_two_or_three_rounds_of_side_propagations"
        ],
    ),
    Mutant(
        "the coordinates' measurement of a solve's last corners is accepted at a looser tolerance",
        [
            (
                "core/corners/rectangle_solve.py",
                "        return (pts, pol) if converged else None\n",
                "        return (pts, pol) if miss <= 1e-6 else None\n",
            )
        ],
        [
            "tests/core/test_rectangle_polygon.py::"
            "test_a_last_measurement_by_the_coordinates_that_misses_is_solved_on"
        ],
    ),
    Mutant(
        "the fallback region's propagations are not recorded (the bench's retry count)",
        [("core/region/lens.py", "        self.propagated += [len(region.faces)] * len(loc)\n", "")],
        ["tests/core/test_propagation_record.py::test_the_fallback_regions_propagations_are_recorded_too"],
    ),
    Mutant(
        "a pool started in the background is never started",
        [
            (
                "core/distances/pool.py",
                "            worker_pool(size)\n",
                "            worker_pool(size, start=False)\n",
            )
        ],
        [
            "tests/core/test_workers.py::test_a_pool_started_in_the_background_is_the_one_the_next_calls_run_on"
        ],
    ),
]


def all_mutants() -> list:
    """MUTANTS, then the core and addon lists of scripts/mutants_addon.py, then mutants_decal.py's,
    mutants_live.py's and mutants_polygon.py's."""
    return (
        MUTANTS
        + [Mutant(n, e, t) for n, e, t in mutants_addon.CORE]
        + [Mutant(n, e, t, addon=True) for n, e, t in mutants_addon.ADDON]
        + [Mutant(n, e, t, addon=True) for n, e, t in mutants_decal.ADDON]
        + [Mutant(n, e, t, addon=True) for n, e, t in mutants_bake.ADDON]
        + [Mutant(n, e, t, addon=True) for n, e, t in mutants_live.ADDON]
        + [Mutant(n, e, t) for n, e, t in mutants_polygon.CORE]
    )


def default_addon_python() -> str:
    """The extension suite's interpreter: $SURFACE_COORDS_ADDON_PYTHON, else .venv-5.3 of the main
    checkout (where a worktree's venvs live), else of this one."""
    env = os.environ.get("SURFACE_COORDS_ADDON_PYTHON")
    if env:
        return env
    try:
        common = subprocess.run(
            ["git", "rev-parse", "--path-format=absolute", "--git-common-dir"],
            cwd=ROOT,
            check=True,
            capture_output=True,
            text=True,
        ).stdout.strip()
        main = Path(common).parent / ".venv-5.3" / "bin" / "python"
        if main.is_file():
            return str(main)
    except (OSError, subprocess.CalledProcessError):
        pass
    return str(ROOT / ".venv-5.3" / "bin" / "python")


def check_applies(root: Path) -> list[str]:
    """Every snippet must occur exactly once in the given tree; returns the problems."""
    problems = []
    for k, m in enumerate(all_mutants(), 1):
        texts = {}
        for f, old, _ in m.edits:
            path = root / f
            if not path.is_file():
                problems.append(f"mutant {k} ({m.name}) does not apply: {f} does not exist")
                continue
            text = texts.setdefault(f, path.read_text())
            n = text.count(old)
            if n != 1:
                problems.append(
                    f"mutant {k} ({m.name}) does not apply: its snippet occurs {n} times in {f} "
                    f"(expected exactly once):\n    {old.strip()[:120]}"
                )
        for t in m.tests:
            if not (root / t.split("::")[0]).is_file():
                problems.append(f"mutant {k} ({m.name}): test file {t.split('::')[0]} does not exist")
    return problems


def copy_tree(dst: Path) -> Path:
    """The repository's files (tracked and untracked-but-not-ignored) copied to dst/repo, with
    dst/shared pointing at the shared data beside the checkout (as tests expect it)."""
    files = (
        subprocess.run(
            ["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT, check=True, capture_output=True
        )
        .stdout.decode()
        .split("\0")
    )
    repo = dst / "repo"
    for f in files:
        if not f or not (ROOT / f).is_file():
            continue
        (repo / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / f, repo / f)
    shared = ROOT.parent / "shared"
    if shared.is_dir():
        (dst / "shared").symlink_to(shared.resolve(), target_is_directory=True)
    if (ROOT / "wheels").is_dir():  # gitignored: the extension zip's wheels, fetched once
        shutil.copytree(ROOT / "wheels", repo / "wheels")
    return repo


def run_tests(
    repo: Path, tests: list[str], timeout: float, python: str = sys.executable
) -> tuple[str, str, float]:
    """(outcome, last line, seconds): outcome 'passed', 'failed', 'timeout' or 'error'."""
    t0 = time.perf_counter()
    cmd = [python, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
    try:
        r = subprocess.run(cmd, cwd=repo, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return "timeout", f"no result after {timeout:.0f} s", time.perf_counter() - t0
    lines = [ln for ln in (r.stdout + r.stderr).strip().splitlines() if ln.strip()]
    last = lines[-1] if lines else ""
    outcome = {0: "passed", 1: "failed"}.get(r.returncode, "error")
    if outcome == "error":
        last = f"pytest exit {r.returncode}: " + " | ".join(lines[-3:])
    return outcome, last, time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
    ap.add_argument(
        "--only", action="append", help="run only mutants whose name contains this (repeat for several)"
    )
    ap.add_argument("--timeout", type=float, default=600, help="seconds per test run (default 600)")
    ap.add_argument(
        "--addon-python",
        default=None,
        help="interpreter of the extension suite for addon mutants (default: .venv-5.3)",
    )
    ap.add_argument("--no-addon", action="store_true", help="leave the addon mutants out")
    args = ap.parse_args(argv)
    every = all_mutants()
    mutants = [
        m
        for m in every
        if (not args.only or any(o in m.name for o in args.only)) and not (args.no_addon and m.addon)
    ]
    if args.list:
        for k, m in enumerate(every, 1):
            print(f"{k:2d}. {m.name}  [{', '.join(sorted({f for f, _, _ in m.edits}))}]")
        return 0
    # absolute: the tests run in a temporary copy of the repository
    addon_python = str(Path(args.addon_python or default_addon_python()).absolute())
    if any(m.addon for m in mutants) and not Path(addon_python).is_file():
        print(
            f"no interpreter for the addon mutants at {addon_python} (make venvs, or give --addon-python; "
            "--no-addon leaves them out)",
            file=sys.stderr,
        )
        return 2
    problems = check_applies(ROOT)
    if problems:
        print("\n".join(problems), file=sys.stderr)
        print(
            "\nThe code changed under these mutants: update their snippets in scripts/mutate.py.",
            file=sys.stderr,
        )
        return 2
    env_ci = os.environ.get("CI")
    with tempfile.TemporaryDirectory(prefix="surface-coords-mutate-") as tmp:
        repo = copy_tree(Path(tmp))
        t0 = time.perf_counter()
        for addon in (False, True):
            guard = sorted({t for m in mutants if m.addon == addon for t in m.tests})
            if not guard:
                continue
            python = addon_python if addon else sys.executable
            outcome, last, secs = run_tests(repo, guard, args.timeout, python)
            print(
                f"unmutated: the {len(guard)} guarding {'extension' if addon else 'core'} tests {outcome} "
                f"({secs:.0f} s): {last}"
            )
            if outcome != "passed":
                print("the tests must pass on the unmutated code first", file=sys.stderr)
                return 1
        rows = []
        for k, m in enumerate(mutants, 1):
            originals = {}
            for f, old, new in m.edits:
                path = repo / f
                if f not in originals:
                    originals[f] = path.read_text()
                path.write_text(path.read_text().replace(old, new, 1))
            try:
                outcome, last, secs = run_tests(
                    repo, m.tests, args.timeout, addon_python if m.addon else sys.executable
                )
            finally:
                for f, text in originals.items():
                    (repo / f).write_text(text)
            verdict = {
                "failed": "caught",
                "timeout": "caught (timeout)",
                "passed": "SURVIVED",
                "error": "ERROR",
            }[outcome]
            rows.append((k, m, verdict, last, secs))
            print(f"  {k:2d}/{len(mutants)} {verdict:8s} {m.name} ({secs:.0f} s)", flush=True)
        total = time.perf_counter() - t0
    print()
    print("| # | planted bug | file | caught by | result | tests | s |")
    print("|---|---|---|---|---|---|---|")
    for k, m, verdict, last, secs in rows:
        files = ", ".join(sorted({f for f, _, _ in m.edits}))
        by = "; ".join(t.split("/")[-1] for t in m.tests)
        print(f"| {k} | {m.name} | {files} | {by} | {verdict} | {last.replace('|', '/')} | {secs:.0f} |")
    bad = [r for r in rows if not r[2].startswith("caught")]
    print(
        f"\n{len(rows) - len(bad)} of {len(rows)} planted bugs caught in {total:.0f} s"
        + (f"; NOT caught: {', '.join(r[1].name for r in bad)}" if bad else "")
        + ("" if env_ci is None else f" (CI={env_ci})")
    )
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
