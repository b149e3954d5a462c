"""The section bound of the rim certificate (core/region/sections.py): a lower bound of the length of
any path on the surface between two points, sharper than their chord where the surface bends.

References the code does not produce: the closed form on a sphere (a path between two points an
angle θ apart is at least 4 sin(θ/4) long by the bisector plane's section, a great circle), exact
whole-mesh geodesics (MMP), and distances on a region cut too small that are really wrong.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import meshes_dir
from references import one_ring_corner_region

import core
from bench import polygons
from core.distances.geodesic import GeodesicSolver
from core.mesh import shapes
from core.mesh.tables import connected_components, extract_region, face_edges, index_mask
from core.region.certificate import corner_region, rim_edges, rim_shortfall
from core.region.sections import Surface, section_bound


def _sphere_pairs(V, rng, q):
    i, j = rng.integers(0, len(V), size=(2, q))
    theta = np.arccos(np.clip((V[i] * V[j]).sum(1), -1, 1))
    keep = (theta > 0.3) & (theta < 2.6)
    return i[keep], j[keep], theta[keep]


def test_section_bound_on_a_sphere_is_at_most_the_geodesic_and_near_the_closed_form():
    """On an icosphere, for vertex pairs 0.3-2.6 rad apart: the bound never exceeds the mesh's exact
    geodesic distance (it is a lower bound), is above the chord, and within 2% of the sphere's
    bisector bound 4 sin(θ/4) (the inscribed mesh sits a little inside the sphere)."""
    V, F = shapes.icosphere(4)
    rng = np.random.default_rng(3)
    i, j, theta = _sphere_pairs(V, rng, 40)
    bound = section_bound(Surface(V, F), V[i], V[j], np.full(len(i), 10.0))
    solver = GeodesicSolver(V, F)
    exact = np.array([solver.distances(int(a))[b] for a, b in zip(i, j)])
    chord = np.linalg.norm(V[i] - V[j], axis=1)
    assert (bound <= exact).all(), np.max(bound - exact)
    assert (bound > chord * (1 + 1e-3)).all()
    np.testing.assert_allclose(bound, 4 * np.sin(theta / 4), rtol=0.02)


def test_section_bound_is_the_chord_when_a_sheet_crosses_the_chord():
    """A half cylinder (radius 1) bends away from the chord between two of its points; one long
    triangle across the chord (its centroid far from it) holds the chord's middle part: then every
    cutting plane meets the surface on the chord, and the bound is the chord. Without the triangle
    it is well above."""
    a = np.linspace(0, np.pi, 61)
    z = np.linspace(0, 1, 11)
    A, Z = np.meshgrid(a, z, indexing="ij")
    V = np.stack([np.cos(A), np.sin(A), Z], -1).reshape(-1, 3)
    n = len(z)
    q = (np.arange(len(a) - 1)[:, None] * n + np.arange(n - 1)[None]).ravel()
    F = np.concatenate([np.stack([q, q + n, q + 1], 1), np.stack([q + 1, q + n, q + n + 1], 1)])
    y, p = V[10 * n + 5], V[50 * n + 5]
    chord = np.linalg.norm(p - y)
    target = np.array([2.0 * chord])
    bent = section_bound(Surface(V, F), y[None], p[None], target)[0]
    assert bent > 1.1 * chord  # 2 sin(π/3) against 2 by the bisector (the arc: 2π/3)
    m = 0.5 * (y + p)
    # across the chord (x) and through it, its centroid 2.6 from the chord's middle
    sheet = m + np.array([[-2.0, 0.0, -0.05], [2.0, 0.0, -0.05], [0.0, 0.0, 8.0]])
    V2 = np.vstack([V, sheet])
    F2 = np.vstack([F, [[len(V), len(V) + 1, len(V) + 2]]])
    crossed = section_bound(Surface(V2, F2), y[None], p[None], target)[0]
    assert crossed <= chord * (1 + 1e-6)
    assert crossed < bent


@pytest.mark.parametrize("shape", ["star", "ear"])
def test_the_section_certificate_passes_no_wrong_distance_on_a_one_ring_region(shape):
    """On the faces of a non-convex polygon plus one ring, some distances really are wrong (shortest
    paths leave the region): the certificate with the section bound passes none of them, passes at
    least what the chord alone passes, and what it passes equals the whole mesh's distance."""
    meshes_dir()
    V, F = polygons.load("stanford-bunny.obj")
    corners = polygons.sqrt_area_polygon(V, F, 0.08, shape)
    pol = core.SurfacePolygon(V, F, corners)
    lab = connected_components(len(V), face_edges(F))
    whole = extract_region(V, F, index_mask(len(F), np.flatnonzero(lab[F[:, 0]] == lab[corners[0]])))
    solver = GeodesicSolver(whole.vertices, whole.faces)
    full = np.bincount(F.ravel(), minlength=len(V))
    surface = Surface(V, F)
    wrong_total = gained = 0
    for c in corners:
        reg, src, d = one_ring_corner_region(V, F, pol.inside, c)
        cr = corner_region(reg, reg.to_global, d, rim_edges(reg, full[reg.to_global]))
        pts = reg.local(pol.inside)
        pts = pts[pts >= 0]
        ref = solver.distances(int(whole.local([c])[0]), 1.02 * float(d[pts].max()))[
            whole.local(reg.to_global[pts])
        ]
        chord_ok = rim_shortfall(cr, reg.vertices[pts], d[pts]) == 0
        ok = rim_shortfall(cr, reg.vertices[pts], d[pts], surface, settle_all=True) == 0
        wrong = np.abs(d[pts] - ref) > 1e-12
        assert not (ok & wrong).any(), "the section certificate passed a wrong distance"
        assert (ok >= chord_ok).all()
        wrong_total += int(wrong.sum())
        gained += int((ok & ~chord_ok).sum())
    assert wrong_total > 0, "a one-ring region should lose some shortest paths here"
    assert gained > 0, "the section bound should certify some distances the chord does not"
