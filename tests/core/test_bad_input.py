"""Bad input: a clear error that says what to fix, never a crash, never a silent wrong answer;
defects away from the polygon do not matter."""

import numpy as np
import pytest

import core
from core.mesh import shapes
from core.mesh.tables import connected_components, face_edges
from core.mesh.triangulation import triangulate


@pytest.fixture(scope="module")
def plane():
    return shapes.grid(31, size=2.0, jitter=0.2, seed=5)


def _square(n=31):
    return [5 * n + 5, 5 * n + 25, 25 * n + 25, 25 * n + 5]


@pytest.mark.parametrize(
    "corners,match",
    [
        ([0, 1], "at least 3 corners"),
        ([0, 40, 40, 200], "repeated"),
        ([0, 40, 10**6], "out of range"),
        ([0, 40, -1], "out of range"),
    ],
)
def test_bad_corner_lists_raise_polygon_error(plane, corners, match):
    V, F = plane
    with pytest.raises(core.PolygonError, match=match):
        core.surface_coordinates(V, F, corners)


def test_loose_corner_vertex(plane):
    V, F = plane
    V2 = np.r_[V, [[5.0, 5.0, 0.0]]]
    with pytest.raises(core.PolygonError, match="belong to no face"):
        core.surface_coordinates(V2, F, [len(V), 40, 200])


def test_polygon_wrapping_around_sphere_is_not_injective():
    V, F = shapes.icosphere(4)
    a = np.arange(4) * np.pi / 2
    eq = np.stack([np.cos(a), np.sin(a), np.zeros(4)], 1)
    corners = [int(np.argmin(((V - p) ** 2).sum(1))) for p in eq]
    with pytest.raises(core.PolygonError, match="injective"):
        core.surface_coordinates(V, F, corners)


def test_corners_on_different_components(shared_mesh):
    V, faces = shared_mesh("ogre.obj")
    F = triangulate(faces)[0]
    lab = connected_components(len(V), face_edges(F))
    roots, counts = np.unique(lab, return_counts=True)
    big = roots[np.argsort(counts)[-2:]]
    a = np.flatnonzero(lab == big[0])[:2]
    b = np.flatnonzero(lab == big[1])[:1]
    with pytest.raises(core.PolygonError, match="connected"):
        core.surface_coordinates(V, F, [int(a[0]), int(a[1]), int(b[0])])


def test_defect_inside_polygon_raises_mesh_error_naming_it(shared_mesh):
    """A duplicated triangle next to beast's vertex 13841 (the mesh itself has none)."""
    V, faces = shared_mesh("beast.obj")
    F = triangulate(faces, V)[0]
    h = np.median(np.linalg.norm(V[F[:, 1]] - V[F[:, 0]], axis=1))
    d = np.linalg.norm(V - V[13841], axis=1)
    # (corners 3-5 edges out make a triangle that also encloses a sliver folded over onto its
    # neighbours, refused for that: this one holds the quads in its region, not the sliver)
    ring = np.flatnonzero((d > 2.5 * h) & (d < 3.5 * h))
    ang = np.arctan2(*(V[ring] - V[13841])[:, :2].T)
    corners = [int(ring[np.argmin(np.abs(np.angle(np.exp(1j * (ang - t)))))]) for t in (-2.5, -0.5, 1.5)]
    near = int(np.flatnonzero((F == 13841).any(1))[0])
    with pytest.raises(core.MeshError, match="duplicate faces") as e:
        core.surface_coordinates(V, np.r_[F, F[near : near + 1, ::-1]], corners)
    assert all(str(int(v)) in str(e.value) for v in F[near])


def test_folded_quads_stay_valid(shared_mesh):
    """Item 5: beast's quads 13901 and 13902 share three vertices, folded onto each other. Fanned
    from their first vertex they became two copies of one triangle and the polygon was refused
    ("duplicate faces ... 13841, 14192, 13842"), although the mesh has none; split on their other
    diagonal (as Blender's triangulation does) the mesh is valid there. Checked by brute force:
    no triangle twice, no edge on three triangles, the folded quads split along 1-3."""
    from collections import Counter

    V, faces = shared_mesh("beast.obj")
    F, origin = triangulate(faces, V)
    assert max(Counter(tuple(sorted(t)) for t in F.tolist()).values()) == 1
    edges = Counter(tuple(sorted(e)) for t in F.tolist() for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])))
    assert max(edges.values()) == 2
    fan = [
        (i, tuple(sorted((f[0], f[j], f[j + 1])))) for i, f in enumerate(faces) for j in range(1, len(f) - 1)
    ]
    count = Counter(t for _, t in fan)
    folded = {i for i, t in fan if count[t] > 1}
    assert {13901, 13902} <= folded
    for i in folded:
        a, b, c, d = faces[i]
        assert sorted(map(tuple, F[origin == i].tolist())) == sorted([(b, c, d), (b, d, a)])
    h = np.median(np.linalg.norm(V[F[:, 1]] - V[F[:, 0]], axis=1))
    d = np.linalg.norm(V - V[13841], axis=1)
    # (corners 3-5 edges out make a triangle that also encloses a sliver folded over onto its
    # neighbours, refused for that: this one holds the quads in its region, not the sliver)
    ring = np.flatnonzero((d > 2.5 * h) & (d < 3.5 * h))
    ang = np.arctan2(*(V[ring] - V[13841])[:, :2].T)
    corners = [int(ring[np.argmin(np.abs(np.angle(np.exp(1j * (ang - t)))))]) for t in (-2.5, -0.5, 1.5)]
    pol = core.SurfacePolygon(V, faces, corners)
    assert {13841, 14192, 13842} <= set(pol.region.to_global.tolist())  # the fold is in the region
    res = pol.coordinates()
    assert len(res.vertices) > 20
    np.testing.assert_allclose(res.weights.sum(1), 1, atol=1e-12)
    rows = {int(v): k for k, v in enumerate(res.vertices)}
    for j, c in enumerate(corners):
        np.testing.assert_array_equal(res.weights[rows[c]], np.eye(3)[j])


def test_defects_away_from_polygon_do_not_matter(shared_mesh):
    V, faces = shared_mesh("beast.obj")  # quads and n-gons, far from its defects
    F = triangulate(faces)[0]
    far = int(np.argmax(np.linalg.norm(V - V[13841], axis=1)))
    corners = core.geodesic_polygon(
        V, faces, far, 8 * np.median(np.linalg.norm(V[F[:, 1]] - V[F[:, 0]], axis=1)), 5, snap=True
    )
    res = core.surface_coordinates(V, faces, corners)
    assert len(res.vertices) > 20 and np.isfinite(res.weights).all()
    np.testing.assert_allclose(res.weights.sum(1), 1, atol=1e-12)


def test_nan_coordinates(plane):
    V, F = plane
    far = V.copy()
    far[0] = np.nan  # a corner of the sheet, far from the polygon
    corners = [13 * 31 + 13, 13 * 31 + 18, 18 * 31 + 18, 18 * 31 + 13]
    res = core.surface_coordinates(far, F, corners)
    assert np.isfinite(res.weights).all()
    near = V.copy()
    near[15 * 31 + 16] = np.nan  # inside the polygon
    with pytest.raises(core.MeshError, match="NaN"):
        core.surface_coordinates(near, F, corners)


def test_zero_area_faces_inside_polygon(plane):
    V, F = plane
    V2 = V.copy()
    V2[15 * 31 + 15] = V2[15 * 31 + 16]  # collapse an edge: zero-length edge, zero-area faces
    with pytest.raises(core.MeshError, match="degenerate"):
        core.surface_coordinates(V2, F, _square())


def test_non_manifold_edge_inside_polygon(plane):
    V, F = plane
    extra_v = np.r_[V, [[0.0, 0.0, 0.5]]]
    F2 = np.r_[F, [[F[500, 0], F[500, 1], len(V)]]]  # a fin on an interior edge
    with pytest.raises(core.MeshError, match="non-manifold"):
        core.surface_coordinates(extra_v, F2, _square())


def test_inconsistent_orientation_inside_polygon(plane):
    V, F = plane
    F2 = F.copy()
    F2[500] = F2[500, ::-1]
    with pytest.raises(core.MeshError, match="orientation"):
        core.surface_coordinates(V, F2, _square())


def test_unused_vertices_holes_and_components_are_handled(shared_mesh):
    V, faces = shared_mesh("stanford-bunny.obj")  # 1,113 unused vertices, holes
    F = triangulate(faces)[0]
    used = np.zeros(len(V), dtype=bool)
    used[F.ravel()] = True
    center = int(np.flatnonzero(used)[1000])
    corners = core.geodesic_polygon(V, F, center, 0.01, 6, snap=True)
    res = core.surface_coordinates(V, F, corners)
    assert len(res.vertices) > 10
    assert used[res.vertices].all()
    np.testing.assert_allclose(res.weights.sum(1), 1, atol=1e-12)


def test_polygon_next_to_a_hole(shared_mesh):
    """A polygon whose region reaches a boundary (hole) of the bunny still works."""
    V, faces = shared_mesh("stanford-bunny.obj")
    F = triangulate(faces)[0]
    he = np.sort(face_edges(F), 1)
    m = len(V)
    u, c = np.unique(he[:, 0] * m + he[:, 1], return_counts=True)
    bnd = int(u[c == 1][0] // m)
    d = np.linalg.norm(V - V[bnd], axis=1)
    h = np.median(np.linalg.norm(V[F[:, 1]] - V[F[:, 0]], axis=1))
    used = np.zeros(len(V), dtype=bool)
    used[F.ravel()] = True
    near = np.flatnonzero(used & (d > 2 * h) & (d < 4 * h))
    ang = np.arctan2(*(V[near] - V[bnd])[:, :2].T)
    picks = [int(near[np.argmin(np.abs(np.angle(np.exp(1j * (ang - t)))))]) for t in (-2.0, 0.0, 2.0)]
    res = core.surface_coordinates(V, F, picks)
    assert np.isfinite(res.weights).all()
    np.testing.assert_allclose(res.weights.sum(1), 1, atol=1e-12)


def test_unknown_kinds_are_refused(plane):
    V, F = plane
    with pytest.raises(ValueError, match="choose one of"):
        core.surface_coordinates(V, F, _square(), planar="harmonic")
    with pytest.raises(ValueError, match="choose one of"):
        core.surface_coordinates(V, F, _square(), tangent="exp")


def test_geodesic_polygon_refuses_corners_off_the_surface(plane):
    V, F = plane
    corner_vertex = 0  # a corner of the 2 x 2 sheet
    with pytest.raises(core.PolygonError, match="no vertex lies near"):
        core.geodesic_polygon(V, F, corner_vertex, 0.5, 8, snap=True)
    ok = core.geodesic_polygon(V, F, 15 * 31 + 15, 0.5, 8, snap=True)
    assert len(set(ok.tolist())) == 8


def test_two_fans_at_one_vertex_inside_polygon(plane):
    """A cone touching the sheet only at its apex: pygeodesic would silently not cross it."""
    V, F = plane
    apex = 15 * 31 + 15
    k = 6
    a = np.arange(k) * 2 * np.pi / k
    ring = V[apex] + np.c_[0.03 * np.cos(a), 0.03 * np.sin(a), np.full(k, 0.05)]
    V2 = np.r_[V, ring]
    cone = np.array([[apex, len(V) + (i + 1) % k, len(V) + i] for i in range(k)])
    with pytest.raises(core.MeshError, match="non-manifold vertices"):
        core.surface_coordinates(V2, np.r_[F, cone], _square())


# --------------------------------------------------------------------------- bad-input regressions
@pytest.mark.parametrize("kind", ["wachspress", "discrete_harmonic"])
def test_rows_sum_to_one_where_three_gradient_vectors_share_a_ray(shared_mesh, kind):
    """Item 1: on cheburashka, vertex 5758 sees corners 1, 2, 3 of this octagon along one mesh edge
    (three gradient vectors on one ray from the origin). Its row was all zeros; it is now the
    limit, which for three points t_-1, t_0, t_1 on a ray is (t_1, 0, -t_-1) / (t_1 - t_-1)
    (Wachspress) and (-t_0, t_-1 - t_1, t_0) / (t_-1 - t_1) (discrete harmonic)."""
    V, faces = shared_mesh("cheburashka.obj")
    corners = core.geodesic_polygon(V, faces, 664, 0.07, 8, snap=True)
    res = core.surface_coordinates(V, faces, corners, planar=kind)
    assert np.isfinite(res.weights).all()
    np.testing.assert_allclose(res.weights.sum(1), 1, atol=1e-9)
    g = res.gradient
    cross = g[..., 0] * np.roll(g, -1, 1)[..., 1] - g[..., 1] * np.roll(g, -1, 1)[..., 0]
    r = np.linalg.norm(g, axis=-1)
    flat = np.abs(cross) <= 1e-12 * r * np.roll(r, -1, 1)
    ray = flat & np.roll(flat, 1, 1) & (r > 0)
    rows, mid = np.nonzero(ray)
    assert len(rows) >= 1 and 5758 in res.vertices[rows]
    for k, j in zip(rows, mid):
        n = len(corners)
        t = np.linalg.norm(g[k, [(j - 1) % n, j, (j + 1) % n]], axis=1)
        ref = np.zeros(n)
        idx = [(j - 1) % n, j, (j + 1) % n]
        if kind == "wachspress":
            ref[idx] = np.array([t[2], 0.0, -t[0]]) / (t[2] - t[0])
        else:
            ref[idx] = np.array([-t[1], t[0] - t[2], t[1]]) / (t[0] - t[2])
        np.testing.assert_allclose(res.weights[k], ref, atol=1e-9 * np.abs(ref).max())


def _pentagon(surface, shared_mesh):
    if surface == "sphere":
        V, F = shapes.icosphere(5)
        a = 2 * np.pi * np.arange(5) / 5
        pts = np.stack([np.sin(0.5) * np.cos(a), np.sin(0.5) * np.sin(a), np.full(5, np.cos(0.5))], 1)
        return V, F, [int(np.argmin(((V - p) ** 2).sum(1))) for p in pts]
    if surface == "peaks":
        V, F = shapes.height_field("peaks", n=61)
        return (
            V,
            F,
            [
                int(c)
                for c in core.geodesic_polygon(
                    V, F, int(np.argmin((V[:, :2] ** 2).sum(1))), 0.6, 5, snap=True
                )
            ],
        )
    V, F = shared_mesh("spot.obj")
    return V, F, [int(c) for c in core.geodesic_polygon(V, F, 100, 0.12, 5, snap=True)]


@pytest.mark.parametrize("surface", ["sphere", "peaks", "spot"])
@pytest.mark.parametrize("order", ["swap0", "swap1", "swap2", "swap3", "swap4", "pentagram"])
def test_self_crossing_corner_order_is_refused(surface, order, shared_mesh):
    """Item 2: two adjacent corners swapped (old: accepted 12 of 29 times, the wrong-way vertices
    with negative weights) or a pentagram order (old: accepted, 67 vertices inside twice) make
    geodesic sides cross: refused with its own message naming the corners."""
    V, F, c = _pentagon(surface, shared_mesh)
    assert len(core.surface_coordinates(V, F, c).vertices) > 20  # the proper order computes
    if order == "pentagram":
        bad = [c[i] for i in (0, 2, 4, 1, 3)]
    else:
        k = int(order[-1])
        bad = list(c)
        bad[k], bad[(k + 1) % 5] = bad[(k + 1) % 5], bad[k]
    with pytest.raises(core.PolygonError, match="corner order crosses itself") as e:
        core.surface_coordinates(V, F, bad)
    msg = str(e.value)
    assert "injective" not in msg
    named = [int(x) for x in msg.split("crosses the side")[0].split("from corner")[1].split("to")]
    assert set(named) <= set(c)


def test_too_many_corners_are_refused_at_once(shared_mesh):
    """Item 10: all 2,930 vertices of spot as corners ran past 300 s; above the documented limit
    (core.pipeline.MAX_CORNERS) it is refused before any work."""
    from core.pipeline import MAX_CORNERS

    V, F = shared_mesh("spot.obj")
    with pytest.raises(core.PolygonError, match=f"at most {MAX_CORNERS}"):
        core.surface_coordinates(V, F, np.arange(len(V)))


@pytest.mark.parametrize("name", ["stanford-bunny.obj", "spot.obj"])
def test_whole_surface_polygon_is_refused_before_any_propagation(name, shared_mesh, monkeypatch):
    """Item 10: a polygon spanning the whole bunny took 18 s to end in PolygonError. No regular
    geodesic ball of its size fits on the surface (area bound), so it is refused up front."""
    from core.distances.geodesic import GeodesicSolver

    V, faces = shared_mesh(name)
    F = triangulate(faces, V)[0]
    used = np.unique(F)
    c = [int(used[np.argmax(V[used] @ d)]) for d in ([1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0])]

    def no_propagation(*a, **k):
        raise AssertionError("a propagation ran")

    monkeypatch.setattr(GeodesicSolver, "distances", no_propagation)
    with pytest.raises(core.PolygonError, match="too large to be injective") as e:
        core.surface_coordinates(V, F, c)
    assert "geodesic ball" in str(e.value)


def test_far_off_vertex_is_named_not_its_faces(shared_mesh):
    """Item 9: one vertex at 1e30 inside the polygon was reported as "1043 degenerate faces …
    vertices 795, 798, 206"; the message now names that vertex."""
    V, F = shared_mesh("spot.obj")
    c = core.geodesic_polygon(V, F, 100, 0.12, 6, snap=True)
    inside = core.surface_coordinates(V, F, c).vertices
    v = int(inside[len(inside) // 2])
    V2 = V.copy()
    V2[v] = 1e30
    with pytest.raises(core.MeshError, match="far off") as e:
        core.surface_coordinates(V2, F, c)
    assert str(v) in str(e.value) and "degenerate" not in str(e.value)
