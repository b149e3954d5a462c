"""The local region (core/region/local.py): its distances are the whole mesh's wherever they are read.

The reference is a propagation over the whole connected mesh, which the region code never sees:
no cut, no certificate. It is bounded by 1.02 x the farthest distance compared (MMP is exact below
its bound, so every compared vertex gets its whole-mesh distance); the first case also checks one
corner unbounded.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
from conftest import meshes_dir
from references import one_ring_corner_region

import core
from bench import polygons
from core.distances.geodesic import GeodesicSolver
from core.mesh.tables import connected_components, extract_region, face_edges, index_mask
from core.region.certificate import (
    CornerRegion,
    corner_region,
    one_ring,
    rim_certified,
    rim_edges,
    rim_exit_bound,
    rim_shortfall,
)
from core.region.growth import RegionGrowth


@lru_cache(maxsize=None)
def _mesh(name):
    meshes_dir()  # skips (or fails under CI) without the shared meshes
    return polygons.load(name)


@lru_cache(maxsize=None)
def _whole(name, corner):
    """The whole connected piece of the mesh holding ``corner``, and its solver."""
    V, F = _mesh(name)
    lab = connected_components(len(V), face_edges(F))
    whole = extract_region(V, F, index_mask(len(F), np.flatnonzero(lab[F[:, 0]] == lab[corner])))
    return whole, GeodesicSolver(whole.vertices, whole.faces)


CASES = [(f"{m} 5% octagon", m, ("octagon",)) for m in polygons.TABLE1 if not m.startswith("icosphere")]
CASES += [
    (label, mesh, how)
    for label, mesh, how, _ in polygons.SPEED_CASES
    if (mesh, how) != ("ogre.obj", ("octagon",))
]


@pytest.mark.parametrize("label,mesh,how", CASES, ids=[c[0] for c in CASES])
def test_inside_distances_equal_whole_mesh_distances(label, mesh, how):
    """Every corner's distance at every inside vertex and at the two rings around them (all that
    the construction reads) equals the whole mesh's to 1e-12."""
    V, F = _mesh(mesh)
    corners = polygons.make_corners(V, F, how)
    pol = core.SurfacePolygon(V, F, corners)
    R = pol.region
    read = one_ring(R.faces, len(R.vertices), pol.inside_local, rings=2)
    whole, solver = _whole(mesh, int(corners[0]))
    rows = whole.local(R.to_global[read])
    assert (rows >= 0).all()
    for i, c in enumerate(whole.local(corners)):
        mine = pol.dist[read, i]
        assert np.isfinite(mine).all(), f"corner {i}: the region does not reach what the construction reads"
        ref = solver.distances(int(c), 1.02 * float(mine.max()))[rows]
        np.testing.assert_allclose(mine, ref, rtol=0, atol=1e-12, err_msg=f"{label}, corner {i}")
    if label == CASES[0][0]:
        ref = solver.distances(int(whole.local(corners[:1])[0]))[rows]
        np.testing.assert_allclose(pol.dist[read, 0], ref, rtol=0, atol=1e-12)


def test_certificate_refuses_a_one_ring_region_on_a_star():
    """On the faces of a star polygon plus one ring, some distances really are wrong (shortest
    paths leave the region); the rim certificate refuses every one of them, and certifies only
    values that equal the whole mesh's."""
    V, F = _mesh("stanford-bunny.obj")
    corners = polygons.sqrt_area_polygon(V, F, 0.08, "star")
    pol = core.SurfacePolygon(V, F, corners)
    inside = pol.inside  # input indices
    whole, solver = _whole("stanford-bunny.obj", int(corners[0]))
    full = np.bincount(F.ravel(), minlength=len(V))
    wrong_total, refused_total = 0, 0
    for i, c in enumerate(corners):
        reg, src, d = one_ring_corner_region(V, F, inside, c)
        cr = corner_region(reg, reg.to_global, d, rim_edges(reg, full[reg.to_global]))
        pts = reg.local(inside)
        pts = pts[pts >= 0]
        ref = solver.distances(int(whole.local([c])[0]), 1.02 * float(d[pts].max()))[
            whole.local(reg.to_global[pts])
        ]
        ok = rim_certified(cr, reg.vertices[pts], d[pts])
        wrong = np.abs(d[pts] - ref) > 1e-12
        assert not (ok & wrong).any(), f"corner {i}: the certificate passed a wrong distance"
        assert (np.abs(d[pts][ok] - ref[ok]) <= 1e-12).all()
        wrong_total += int(wrong.sum())
        refused_total += int((~ok).sum())
    assert wrong_total > 0, "a one-ring region should lose some shortest paths on this star"
    assert refused_total >= wrong_total


def test_rim_exit_bound_is_the_least_length_of_a_path_through_the_edge():
    """The certificate's bound per rim edge, g(t*) + |y* - p|, against a brute-force minimum over
    1e5 exit points of max(da - t, db - (L - t)) + |y(t) - p| (the least length the Lipschitz
    distance allows a path from the corner through y(t) to p): equal to the sampling's error, for
    random edges, distances and points, and never below the segment bound it replaced (sharper for
    most pairs)."""
    rng = np.random.default_rng(7)
    e, q = 60, 40
    A, B = rng.normal(size=(e, 3)), rng.normal(size=(e, 3))
    L = np.linalg.norm(B - A, axis=1)
    da = rng.uniform(1.0, 3.0, e)
    db = da + rng.uniform(-1.0, 1.0, e) * L  # 1-Lipschitz along the edge
    db[:5] = da[:5] + L[:5] * (1 + 1e-12)  # rounding past the bound: clipped
    P = rng.normal(size=(q, 3)) * 2
    y, g = rim_exit_bound(A, B, da, db)
    closed = g[:, None] + np.linalg.norm(P[None] - y[:, None], axis=-1)  # (e, q)
    t = np.linspace(0.0, 1.0, 100_001)[None, :] * L[:, None]  # (e, s)
    gt = np.maximum(da[:, None] - t, db[:, None] - (L[:, None] - t))
    Y = A[:, None] + (t / L[:, None])[..., None] * (B - A)[:, None]  # (e, s, 3)
    brute = np.stack([(gt + np.linalg.norm(Y - p, axis=-1)).min(1) for p in P], axis=1)
    np.testing.assert_allclose(closed, brute, rtol=0, atol=2 * L.max() / 100_000)
    assert (closed <= brute + 1e-12).all()  # a lower bound: never above the minimum
    ab = B - A
    s_ = np.clip((((P[None] - A[:, None]) * ab[:, None]).sum(-1)) / (L**2)[:, None], 0, 1)
    seg = np.linalg.norm(P[None] - A[:, None] - s_[..., None] * ab[:, None], axis=-1)
    segment_bound = 0.5 * (da + db - L)[:, None] + seg
    assert (closed >= segment_bound - 1e-12).all()
    assert (closed > segment_bound + 1e-6).mean() > 0.5


def test_rim_shortfall_sees_a_point_next_to_an_exit_point():
    """A read point 1e-9 from a rim edge's exit point, its distance 5e-9 above the bound there (far
    read points beside it make the Gram form of the distances round by ~1e-8): the shortfall is
    found and measured exactly, 200 times out of 200 (the filter used to miss 44 of them, so a
    distance 5e-9 too long would have been certified)."""
    rng = np.random.default_rng(0)
    for _ in range(200):
        y = rng.normal(size=3)
        p = y + rng.normal(size=3) * 1e-9 / np.sqrt(3)
        X = np.vstack([p, rng.normal(size=(5, 3)) * 3])
        g = 2.0
        d = np.r_[g + np.linalg.norm(p - y) + 5e-9, np.zeros(5)]
        c = CornerRegion(
            rings=0, faces=0, to_global=np.zeros(0), dist=np.zeros(0), rim_y=y[None], rim_bound=np.array([g])
        )
        short = rim_shortfall(c, X, d)
        np.testing.assert_allclose(short[0], 5e-9, rtol=0, atol=1e-14)
        assert (short[1:] == 0).all()


def test_small_polygon_regions_are_within_three_times_its_faces():
    """Cheburashka's 0.08·√area octagon (70 inside vertices, ~7 edges across) starts from two rings
    and little estimate slack, and its rim certificate holds there: every corner's region is at
    most 3x the polygon's faces (it was 6.3x from three rings and a full edge of slack per corner),
    with no retry."""
    V, F = _mesh("cheburashka.obj")
    corners = polygons.sqrt_area_polygon(V, F, 0.08, "octagon")
    pol = core.SurfacePolygon(V, F, corners, workers=1)
    inside = np.zeros(len(V), dtype=bool)
    inside[pol.inside] = True
    poly_faces = int(inside[F].any(1).sum())
    assert (pol.local.rings == 2).all()
    assert pol.local.corner_faces.max() <= 3 * poly_faces


def test_a_small_polygon_with_two_outer_rings_starts_from_the_rings_it_reads():
    """With two outer rings of coordinates the construction reads three rings around the inside, so
    a small polygon starts from three rings, not its usual two (a region short of what is read fails
    its certificate by construction and retries: every corner ended at 4+ rings), and the distances
    it reads there are the whole mesh's."""
    V, F = _mesh("spot.obj")
    corners, _ = polygons.octagon(V, F)
    pol = core.SurfacePolygon(V, F, corners, workers=1, ring_depth=2)
    assert (pol.local.rings == 3).all(), pol.local.rings
    R = pol.region
    read = one_ring(R.faces, len(R.vertices), pol.inside_local, rings=3)
    whole, solver = _whole("spot.obj", int(corners[0]))
    mine = pol.dist[read, 0]
    ref = solver.distances(int(whole.local(corners[:1])[0]), 1.02 * float(mine.max()))[
        whole.local(R.to_global[read])
    ]
    np.testing.assert_allclose(mine, ref, rtol=0, atol=1e-12)


def test_certified_growth_refuses_too_few_rings_and_grows():
    """Started from no ring at all, the growth's own certificate (section bound included) refuses
    the region where the construction reads, grows it (the fallback), and the final distances are
    still the whole mesh's."""
    V, F = _mesh("stanford-bunny.obj")
    corners = polygons.sqrt_area_polygon(V, F, 0.08, "star")
    ref_pol = core.SurfacePolygon(V, F, corners)
    growth = RegionGrowth(V, F, corners, rings=0)
    local = growth.distances()
    assert local.kind == "certified" and (local.rings == 0).all()
    ins = local.region.local(ref_pol.inside)
    assert (ins >= 0).all()
    assert not growth.certify(local, ins)
    grown = growth.distances()
    assert (grown.rings >= 2).any()
    both = grown.region.local(ref_pol.inside)
    np.testing.assert_array_equal(grown.region.to_global[both], ref_pol.inside)
    # the grown regions' distances, certified, are the whole mesh's where they are read
    assert growth.certify(grown, both)
    read = one_ring(grown.region.faces, len(grown.region.vertices), both, rings=2)
    whole, solver = _whole("stanford-bunny.obj", int(corners[0]))
    rows = whole.local(grown.region.to_global[read])
    for i, c in enumerate(whole.local(corners)):
        mine = grown.dist[read, i]
        ref = solver.distances(int(c), 1.02 * float(mine.max()))[rows]
        np.testing.assert_allclose(mine, ref, rtol=0, atol=1e-12, err_msg=f"corner {i}")


def test_lens_fallback_gives_the_same_coordinates():
    """The certified rings and the Euclidean lens (the fallback) agree on the inside set and the
    coordinates: two constructions of the region, one answer."""
    V, F = _mesh("stanford-bunny.obj")
    corners = polygons.sqrt_area_polygon(V, F, 0.08, "octagon")
    a = core.SurfacePolygon(V, F, corners)
    b = core.SurfacePolygon(V, F, corners, _certified=False)
    assert a.region_kind == "certified" and b.region_kind in ("core", "lens")
    np.testing.assert_array_equal(a.inside, b.inside)
    np.testing.assert_allclose(a.coordinates().weights, b.coordinates().weights, rtol=0, atol=1e-12)


def test_far_apart_corners_propagate_once_on_the_whole_piece():
    """Corners whose regions would cover most of the mesh (here four random bunny vertices, just
    under the area bound, a polygon too large to be injective) propagate once each on the whole
    connected piece: no rim, so nothing to certify or retry (it took three growing rounds, the
    last on the whole mesh anyway: ~2.5x the work). The verdict is the same as before."""
    V, F = _mesh("stanford-bunny.obj")
    corners = [9755, 18455, 30649, 22987]
    growth = RegionGrowth(V, F, np.asarray(corners))
    local = growth.distances()
    whole, solver = _whole("stanford-bunny.obj", corners[0])
    assert len(local.region.faces) == len(whole.faces)
    assert growth.propagated == [len(whole.faces)] * 4
    # exact: the whole piece's own propagation, from one corner (an independent solver)
    ref = solver.distances(int(np.searchsorted(whole.to_global, corners[1])))
    mine = local.dist[local.region.local(whole.to_global), 1]
    np.testing.assert_allclose(mine, ref, rtol=0, atol=1e-12)
    with pytest.raises(core.PolygonError, match="too large to be injective"):
        core.SurfacePolygon(V, F, corners, workers=1)


def test_a_defect_on_the_whole_piece_keeps_the_regions_growing(monkeypatch):
    """The whole piece is only taken when it validates: a defect far from the polygon (which its
    regions never reach) must not turn a large valid polygon into an error."""
    import core.region.growth as region

    V, F = _mesh("stanford-bunny.obj")
    corners = polygons.sqrt_area_polygon(V, F, 0.10, "octagon")
    want = core.SurfacePolygon(V, F, corners, workers=1)
    monkeypatch.setattr(region, "WHOLE_FRACTION", 0.0)  # every union counts as "most of it"
    calls = []
    real = region.validate_region

    def refuse_whole(reg, verts):
        if len(reg.faces) >= len(F) - 1000:
            calls.append(len(reg.faces))
            raise core.MeshError("a defect far away")
        return real(reg, verts)

    monkeypatch.setattr(region, "validate_region", refuse_whole)
    got = core.SurfacePolygon(V, F, corners, workers=1)
    assert calls and got.region_kind == "certified"
    np.testing.assert_array_equal(got.inside, want.inside)
    np.testing.assert_allclose(got.coordinates().weights, want.coordinates().weights, rtol=0, atol=1e-12)
