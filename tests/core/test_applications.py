"""Applications (section 8) and the second scenario of section 6, as functions."""

import numpy as np
import pytest
from conftest import vid

import core
from core.mesh import shapes


@pytest.fixture(scope="module")
def sheet():
    n = 41
    V, F = shapes.grid(n, size=2.0, jitter=0.2, seed=2)
    corners = [vid(n, 8, 8), vid(n, 8, 32), vid(n, 32, 32), vid(n, 32, 8)]
    return V, F, corners


def test_interpolation_reproduces_corner_values_and_is_affine_on_the_plane(sheet):
    V, F, corners = sheet
    res = core.surface_coordinates(V, F, corners)
    colours = np.array([[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1], [1, 1, 0, 1]], dtype=float)
    out = core.interpolate(res.weights, colours)
    assert out.shape == (len(res.vertices), 4)
    rows = {int(v): k for k, v in enumerate(res.vertices)}
    for j, c in enumerate(corners):
        np.testing.assert_allclose(out[rows[c]], colours[j])
    np.testing.assert_allclose(out[:, 3], 1.0)
    # a linear function of the plane is reproduced (linear precision of the planar coordinates)
    f = 2 * V[corners, 0] - V[corners, 1] + 3
    np.testing.assert_allclose(
        core.interpolate(res.weights, f), 2 * V[res.vertices, 0] - V[res.vertices, 1] + 3, atol=1e-9
    )


def test_interpolation_rejects_wrong_number_of_values(sheet):
    with pytest.raises(ValueError, match="one value per corner"):
        core.interpolate(np.ones((3, 4)) / 4, [1.0, 2.0])


def test_decal_quad_maps_corners_to_unit_square(sheet):
    V, F, corners = sheet
    res = core.surface_coordinates(V, F, corners)
    uv = core.decal_uv(res.weights)
    rows = {int(v): k for k, v in enumerate(res.vertices)}
    np.testing.assert_allclose(uv[[rows[c] for c in corners]], [[0, 0], [1, 0], [1, 1], [0, 1]], atol=1e-12)
    assert (uv > -1e-9).all() and (uv < 1 + 1e-9).all()
    # on the plane the quad is a square: the decal is the affine map
    P = V[corners, :2]
    expect = (V[res.vertices, :2] - P[0]) / (P[2] - P[0])
    assert np.abs(uv - expect).max() < 0.02  # the corners are jittered slightly


def test_decal_options_and_regular_ngon():
    w = np.eye(6)
    t = core.regular_polygon(6)
    assert t.shape == (6, 2) and (t >= -1e-12).all() and (t <= 1 + 1e-12).all()
    np.testing.assert_allclose(np.linalg.norm(t - 0.5, axis=1), 0.5)
    np.testing.assert_allclose(core.decal_uv(w), t, atol=1e-12)
    rot = core.decal_uv(w, rotation=np.pi / 2)
    np.testing.assert_allclose(np.linalg.norm(rot - 0.5, axis=1), 0.5)
    np.testing.assert_allclose(core.decal_uv(w, flip=True)[:, 0], 1 - t[:, 0], atol=1e-12)
    np.testing.assert_allclose(core.decal_uv(w, scale=2.0) - 0.5, (t - 0.5) / 2, atol=1e-12)
    target = np.array([[0, 0], [2, 0], [2, 1], [1, 2], [0, 1], [-1, 0.5]])
    np.testing.assert_allclose(core.decal_uv(w, target=target), target, atol=1e-12)


def test_correspondence_recovers_an_isometry():
    """Source: a flat sheet; target: the same sheet rolled on a cylinder and remeshed by a
    different jitter is not isometric vertex-wise, so use the same connectivity here and check
    the refined points land on the images of the source vertices."""
    n = 41
    V, F = shapes.grid(n, size=2.0, jitter=0.2, seed=4)
    C = shapes.roll_onto_cylinder(V, 0.8)
    corners = core.geodesic_polygon(V, F, vid(n, 20, 20), 0.6, 5, snap=True)
    m = core.correspond(V, F, corners, C, F, corners)
    h = np.median(np.linalg.norm(V[F[:, 1]] - V[F[:, 0]], axis=1))
    assert len(m.source_vertices) > 100
    err = np.linalg.norm(m.target_points - C[m.source_vertices], axis=1)
    # isometric up to the rolled mesh's chords and the fast exp^-1 estimate: 1.5e-3 h measured
    assert err.max() < 5e-3 * h
    assert (m.target_vertices == m.source_vertices).all() and m.target_inside.all()


def test_correspondence_between_different_meshes(shared_mesh):
    """cat -> lion with the landmark pairs: every mapped point lies inside the target polygon."""
    Vc, Fc = shared_mesh("cat-00.off")
    Vl, Fl = shared_mesh("lion-00.off")
    from conftest import meshes_dir

    pairs = np.loadtxt(meshes_dir() / "cat-lion-landmarks.txt", dtype=int)
    # the smallest landmark triangle that is a polygon on both shapes (the very smallest winds
    # around a part of the lion, the next hold slivers of the mesh folded over: both are refused)
    from itertools import combinations

    d = np.linalg.norm(Vc[pairs[:, 0]][:, None] - Vc[pairs[:, 0]][None], axis=-1)
    by_size = sorted(
        combinations(range(len(pairs)), 3), key=lambda t: d[t[0], t[1]] + d[t[1], t[2]] + d[t[0], t[2]]
    )
    for t in by_size[:10]:
        tri = pairs[list(t)]
        try:
            core.surface_coordinates(Vc, Fc, tri[:, 0])
            core.surface_coordinates(Vl, Fl, tri[:, 1])
            break
        except (core.PolygonError, core.MeshError):
            continue
    else:
        pytest.fail("none of the ten smallest landmark triangles is a polygon on both shapes")
    try:
        m = core.correspond(Vc, Fc, tri[:, 0], Vl, Fl, tri[:, 1])
    except core.PolygonError as e:
        pytest.fail(f"landmark triangle refused: {e}")
    inside = core.surface_coordinates(Vl, Fl, tri[:, 1]).vertices
    # a small landmark triangle on two similar shapes: every point maps inside the target polygon
    # (a side may cut a triangle none of whose vertices is inside: within an edge of those)
    assert m.target_inside.all()
    from conftest import triangles

    Tl = triangles(Fl)
    near = Tl[np.isin(Tl, inside).any(1)]
    h = np.linalg.norm(Vl[near] - Vl[np.roll(near, 1, axis=1)], axis=-1).max()  # longest edge there
    gap = np.linalg.norm(m.target_points[:, None] - Vl[inside][None], axis=-1).min(1)
    assert gap.max() < h
    assert np.isfinite(m.target_points).all()
    # the corners map to the corners (Lagrange + reconstruction)
    src = {int(v): r for r, v in enumerate(m.source_vertices)}
    for a, b in tri:
        assert m.target_vertices[src[int(a)]] == b


def test_correspondence_needs_matching_corner_counts(sheet):
    V, F, corners = sheet
    with pytest.raises(core.PolygonError, match="same number of corners"):
        core.correspond(V, F, corners, V, F, corners[:3])


def test_fixed_point_many_polygons_matches_fixed_polygon(sheet):
    """Second scenario (one propagation from the point) against the first, on a curved surface."""
    V, F = shapes.height_field("saddle", n=61)
    n = 61
    p = vid(n, 30, 31)
    polys = [
        core.geodesic_polygon(V, F, vid(n, 30, 30), r, k, rotation=0.3 * k, snap=True)
        for r, k in ((0.5, 5), (0.7, 6), (0.4, 4))
    ]
    for poly in polys:
        one = core.surface_coordinates(V, F, poly)
        row = int(np.flatnonzero(one.vertices == p)[0])
        pc = core.coordinates_at_point(V, F, p, [poly])
        assert pc.inside[0]
        assert np.abs(pc.weights[0] - one.weights[row]).max() < 2e-3
    # many polygons at once, including one that does not contain the point
    far = core.geodesic_polygon(V, F, vid(n, 10, 10), 0.2, 4, snap=True)
    pc = core.coordinates_at_point(V, F, p, [polys[2], [int(x) for x in far]])
    assert pc.inside.tolist() == [True, False]


def test_sides_are_exact_geodesics_between_corners(sheet):
    V, F, corners = sheet
    pol = core.SurfacePolygon(V, F, corners)
    sides = pol.sides
    assert len(sides) == 4
    for i, s in enumerate(sides):
        np.testing.assert_allclose(s[0], V[corners[i]], atol=1e-12)
        np.testing.assert_allclose(s[-1], V[corners[(i + 1) % 4]], atol=1e-12)
        # on the plane the geodesic is the straight segment
        np.testing.assert_allclose(
            np.linalg.norm(np.diff(s, axis=0), axis=1).sum(),
            np.linalg.norm(V[corners[(i + 1) % 4]] - V[corners[i]]),
            rtol=1e-9,
        )
