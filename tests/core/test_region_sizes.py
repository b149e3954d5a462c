"""Certified regions on convex polygons 16 to 40 median edges across, away from the bench's polygons:
their distances are the whole mesh's wherever the construction reads them, whatever rings each
corner ended with (the first round's, or grown after its certificate fell short).

The polygons are regular geodesic n-gons (n = 4, 5, 6, 8) around vertices drawn with a fixed seed on
the bunny and the ogre; the reference is a propagation over the whole connected mesh, bounded by
1.02 x the farthest distance compared (exact below its bound), which the region code never sees.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
from conftest import meshes_dir

import core
from bench import polygons
from core.distances.geodesic import GeodesicSolver
from core.mesh.tables import connected_components, extract_region, face_edges, index_mask
from core.region.certificate import one_ring

PER_MESH = 4


@lru_cache(maxsize=None)
def _mesh(name):
    meshes_dir()  # skips (or fails under CI) without the shared meshes
    V, F = polygons.load(name)
    lab = connected_components(len(V), face_edges(F))
    return V, F, lab


@lru_cache(maxsize=None)
def _cases(name, seed):
    """[(corners, polygon, edges across)] convex polygons 16-40 median edges across that the library
    accepts."""
    V, F, _ = _mesh(name)
    h = float(np.median(np.linalg.norm(V[F[:, 1]] - V[F[:, 0]], axis=1)))
    used = np.unique(F)
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < PER_MESH:
        c, across, n = int(rng.choice(used)), rng.uniform(16, 40), int(rng.choice([4, 5, 6, 8]))
        try:
            corners = core.geodesic_polygon(V, F, c, across * h / 2, n, snap=True)
            pol = core.SurfacePolygon(V, F, corners, workers=1)
        except core.SurfaceCoordsError:
            continue
        P = V[corners]
        edges = float(np.sqrt(((P[:, None] - P[None]) ** 2).sum(-1)).max()) / pol.h
        if edges > 15 and pol.region_kind == "certified":
            out.append((corners, pol, edges))
    return out


@pytest.mark.parametrize(
    "name,seed,i",
    [(m, s, i) for m, s in (("stanford-bunny.obj", 1), ("ogre.obj", 2)) for i in range(PER_MESH)],
)
def test_convex_polygons_of_16_to_40_edges_read_the_whole_meshs_distances(name, seed, i):
    V, F, lab = _mesh(name)
    corners, pol, edges = _cases(name, seed)[i]
    R = pol.region
    read = one_ring(R.faces, len(R.vertices), pol.inside_local, rings=2)
    whole = extract_region(V, F, index_mask(len(F), np.flatnonzero(lab[F[:, 0]] == lab[corners[0]])))
    solver = GeodesicSolver(whole.vertices, whole.faces)
    rows = whole.local(R.to_global[read])
    assert (rows >= 0).all()
    retries = len(pol.propagated) - len(corners)
    for j, c in enumerate(whole.local(corners)):
        mine = pol.dist[read, j]
        assert np.isfinite(mine).all(), f"corner {j}: the region does not reach what is read"
        ref = solver.distances(int(c), 1.02 * float(mine.max()))[rows]
        np.testing.assert_allclose(
            mine,
            ref,
            rtol=0,
            atol=1e-12,
            err_msg=f"{name} polygon {i} ({edges:.1f} edges, {retries} retries)",
        )


@pytest.mark.parametrize(
    "how", [("sqrt_area", 0.10, "octagon"), ("ring", 0.10)], ids=["octagon", "ring-vertices"]
)
def test_the_bunnys_large_convex_octagons_propagate_every_corner_once(how):
    """The bunny's 0.10·√area octagons (32.5 median edges across, built two ways) bend over its back
    more than the chord between a rim point and a read vertex allows for: the section bound
    certifies every corner's first region (no retry round), and the distances read are the whole
    mesh's."""
    V, F, lab = _mesh("stanford-bunny.obj")
    corners = polygons.make_corners(V, F, how)
    pol = core.SurfacePolygon(V, F, corners, workers=1)
    assert len(pol.propagated) == len(corners), f"rings {pol.local.rings}"
    R = pol.region
    read = one_ring(R.faces, len(R.vertices), pol.inside_local, rings=2)
    whole = extract_region(V, F, index_mask(len(F), np.flatnonzero(lab[F[:, 0]] == lab[corners[0]])))
    solver = GeodesicSolver(whole.vertices, whole.faces)
    rows = whole.local(R.to_global[read])
    for j, c in enumerate(whole.local(corners)):
        mine = pol.dist[read, j]
        ref = solver.distances(int(c), 1.02 * float(mine.max()))[rows]
        np.testing.assert_allclose(mine, ref, rtol=0, atol=1e-12, err_msg=f"corner {j}")
