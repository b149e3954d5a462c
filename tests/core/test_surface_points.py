"""Surface-point corners: corners on faces and edges, closest-point
snapping, exact placement by geodesics shot from a centre, and bad input.

References the code under test did not produce: closed forms on a flat sheet (planar mean value
coordinates of the corner positions, linear interpolation along a straight side), the same
polygon with vertex corners, an isometric roll of the sheet, and pygeodesic's own exact path
lengths between points inserted here by a separate 1-to-3 split of the whole mesh.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import triangles, vid
from references import insert_plainly, plain_side_lengths

import core
from core.corners.surface_point import SurfacePoint, closest_points, insert_points
from core.errors import MeshError, PolygonError
from core.mesh import shapes


def face_of(V, F, xy):
    """The point at (x, y) of a z = 0 sheet as a SurfacePoint (closest point)."""
    return closest_points(V, F, [[xy[0], xy[1], 0.0]]).points()[0]


def at_vertex(F, v):
    f = int(np.flatnonzero((F == v).any(1))[0])
    b = np.zeros(3)
    b[int(np.flatnonzero(F[f] == v)[0])] = 1.0
    return SurfacePoint(f, b)


# ---------------------------------------------------------------------------- helpers
def test_closest_points_on_a_sheet_are_the_vertical_projections():
    V, F = shapes.grid(21, 2.0, jitter=0.3)
    rng = np.random.default_rng(1)
    X = np.c_[rng.uniform(-0.9, 0.9, (20, 2)), rng.uniform(-1, 1, 20)]
    cp = closest_points(V, F, X)
    np.testing.assert_allclose(cp.xyz, np.c_[X[:, :2], np.zeros(20)], atol=1e-12)
    np.testing.assert_allclose(cp.distance, np.abs(X[:, 2]), atol=1e-12)
    np.testing.assert_allclose(np.einsum("kj,kjd->kd", cp.barycentric, V[F[cp.face]]), cp.xyz, atol=1e-12)
    assert (cp.barycentric >= -1e-12).all()


def test_closest_points_off_the_sheet_land_on_its_rim():
    V, F = shapes.grid(11, 2.0)
    cp = closest_points(V, F, [[3.0, 0.2, 0.5], [2.0, 2.0, 0.0]])
    np.testing.assert_allclose(cp.xyz, [[1.0, 0.2, 0.0], [1.0, 1.0, 0.0]], atol=1e-12)
    np.testing.assert_allclose(cp.distance, [np.hypot(2, 0.5), np.sqrt(2)], atol=1e-12)
    with pytest.raises(PolygonError, match="farther than"):
        closest_points(V, F, [[3.0, 0.2, 0.5]], max_distance=1.0)


def test_insertion_never_touches_the_callers_arrays_and_keeps_the_surface():
    V, F = shapes.icosphere(2)
    V0, F0 = V.copy(), F.copy()
    pts = [
        SurfacePoint(5, (0.2, 0.3, 0.5)),
        SurfacePoint(5, (0.6, 0.2, 0.2)),
        SurfacePoint(9, (0.5, 0.5, 0.0)),
        17,
    ]
    ins = insert_points(V, F, pts)
    assert np.array_equal(V, V0) and np.array_equal(F, F0)
    assert np.array_equal(ins.vertices[: len(V)], V) and ins.index[3] == 17

    # the pieces tile their input triangles: same total area per input triangle
    def area(VV, FF):
        return 0.5 * np.linalg.norm(
            np.cross(VV[FF[:, 1]] - VV[FF[:, 0]], VV[FF[:, 2]] - VV[FF[:, 0]]), axis=1
        )

    per = np.bincount(ins.origin, area(ins.vertices, ins.faces), minlength=len(F))
    np.testing.assert_allclose(per, area(V, F), rtol=1e-12)
    for k, p in enumerate(pts[:3]):
        np.testing.assert_allclose(ins.vertices[ins.index[k]], p.position(V, F), atol=1e-15)
    # consistently oriented: every directed edge once
    he = np.concatenate([ins.faces[:, [0, 1]], ins.faces[:, [1, 2]], ins.faces[:, [2, 0]]])
    assert len(np.unique(he, axis=0)) == len(he)


# ---------------------------------------------------------------------------- properties
def test_vertex_as_surface_point_equals_the_vertex_corner():
    V, F = shapes.height_field("paraboloid", 41)
    corners = [vid(41, 14, 14), vid(41, 14, 26), vid(41, 26, 22), vid(41, 25, 13)]
    a = core.surface_coordinates(V, F, corners)
    mixed = [at_vertex(F, corners[0]), corners[1], at_vertex(F, corners[2]), at_vertex(F, corners[3])]
    b = core.surface_coordinates(V, F, mixed)
    assert np.array_equal(a.vertices, b.vertices)
    np.testing.assert_allclose(b.weights, a.weights, atol=1e-9, rtol=0)
    # a hair inside the face next to the vertex: the same to first order
    f = at_vertex(F, corners[0])
    bb = np.array(f.barycentric) * (1 - 3e-9) + 1e-9
    c = core.surface_coordinates(V, F, [SurfacePoint(f.face, bb)] + mixed[1:])
    assert np.array_equal(a.vertices, c.vertices)
    np.testing.assert_allclose(c.weights, a.weights, atol=1e-6)


def test_coordinates_change_continuously_as_a_corner_slides_across_a_face_and_over_an_edge():
    n = 41
    V, F = shapes.height_field("saddle", n)
    h = 2.0 / (n - 1)
    fixed = [vid(n, 14, 26), vid(n, 27, 25), vid(n, 26, 13)]
    # corner 0 slides along x through cell interiors and over the vertical edge at x = x0 + h
    x0, y0 = -1 + 14 * h, -1 + 14.3 * h
    ts = np.linspace(0.1, 1.9, 37) * h
    probe = None
    W = []
    for t in ts:
        p = closest_points(V, F, [[x0 + t, y0, 0.5 * ((x0 + t) ** 2 - y0**2)]]).points()[0]
        res = core.surface_coordinates(V, F, [p] + fixed)
        if probe is None:
            probe = res.vertices[len(res.vertices) // 2 :: max(1, len(res.vertices) // 12)]
        lut = {int(v): k for k, v in enumerate(res.vertices)}
        W.append(np.array([res.weights[lut[int(v)]] for v in probe]))
    W = np.array(W)  # (steps, probes, 4)
    jump = np.abs(np.diff(W, axis=0)).max(axis=(1, 2))
    # Lipschitz in the corner's position: no step jumps more than a few times the typical one
    assert jump.max() <= 3 * np.median(jump) + 1e-9, jump
    assert jump.max() < 0.05


def test_coordinates_just_before_and_after_an_edge_agree():
    n = 31
    V, F = shapes.height_field("paraboloid", n)
    h = 2.0 / (n - 1)
    fixed = [vid(n, 10, 20), vid(n, 20, 19), vid(n, 19, 9)]
    x, y0 = -1 + 10 * h, -1 + 10.4 * h  # the grid line x = const is an edge of the mesh
    out = []
    for dx in (-1e-7, 0.0, 1e-7):
        p = closest_points(V, F, [[x + dx, y0, 0.5 * ((x + dx) ** 2 + y0**2)]]).points()[0]
        out.append(core.surface_coordinates(V, F, [p] + fixed))
    assert all(np.array_equal(out[0].vertices, o.vertices) for o in out)
    np.testing.assert_allclose(out[0].weights, out[1].weights, atol=1e-5)
    np.testing.assert_allclose(out[2].weights, out[1].weights, atol=1e-5)


@pytest.mark.parametrize("kind", ["mean_value", "wachspress", "discrete_harmonic"])
def test_planar_reproduction_with_surface_point_corners(kind):
    V, F = shapes.grid(41, 2.0, jitter=0.3)
    C = np.array([[-0.43, -0.37], [0.51, -0.29], [0.38, 0.47], [-0.31, 0.55]])
    pts = [face_of(V, F, c) for c in C]
    res = core.surface_coordinates(V, F, pts, planar=kind)
    P = V[res.vertices][:, :2]
    ref = core.planar_coordinates(C[None] - P[:, None], kind)
    np.testing.assert_allclose(res.weights, ref, atol=1e-9)
    np.testing.assert_allclose(res.weights.sum(1), 1, atol=1e-12)
    # the inside set is the planar one (every vertex strictly inside the quadrilateral)
    Q = V[:, :2]

    def cross(a, b):
        return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]

    wn = sum(
        np.arctan2(cross(C[i] - Q, C[(i + 1) % 4] - Q), ((C[i] - Q) * (C[(i + 1) % 4] - Q)).sum(1))
        for i in range(4)
    ) / (2 * np.pi)
    strictly = np.flatnonzero(np.abs(wn) > 0.5)
    assert set(strictly.tolist()) <= set(res.vertices.tolist())
    assert len(res.vertices) - len(strictly) <= 2  # only vertices on a side can be added


def test_lagrange_and_partition_of_unity_with_surface_point_corners():
    V, F = shapes.height_field("saddle", 41)
    pts = [
        closest_points(V, F, [[x, y, 0.5 * (x * x - y * y)]]).points()[0]
        for x, y in ((-0.31, -0.27), (0.33, -0.3), (0.29, 0.34), (-0.26, 0.31))
    ]
    pts[1] = int(np.argmin(((V[:, :2] - [0.33, -0.3]) ** 2).sum(1)))  # one vertex corner
    pol = core.SurfacePolygon(V, F, pts)
    res = pol.coordinates()
    np.testing.assert_allclose(res.weights.sum(1), 1, atol=1e-12)
    # Lagrange at the vertex corner (an input vertex) ...
    row = res.weights[list(res.vertices).index(pts[1])]
    np.testing.assert_allclose(row, [0, 1, 0, 0], atol=1e-12)
    assert res.corners[1] == pts[1] and (res.corners[[0, 2, 3]] == -1).all()
    # ... and at the inserted corners (rows of the polygon's own copy of the mesh)
    g_all = pol.gradient
    at = pol.region.to_global[pol.inside_local]
    for k in (0, 2, 3):
        r = int(np.flatnonzero(at == pol.inserted.index[k])[0])
        np.testing.assert_allclose(core.mean_value(g_all[r : r + 1])[0], np.eye(4)[k], atol=1e-12)
    # results are per input vertex only
    assert res.vertices.max() < len(V)


def test_edge_linearity_between_surface_point_corners():
    n = 41
    V, F = shapes.grid(n, 2.0)
    h = 2.0 / (n - 1)
    y = -1 + 14 * h  # a grid row: the side runs along mesh edges
    xa, xb = -1 + 12.37 * h, -1 + 27.61 * h  # off the vertices: the corners lie on edges
    pts = [
        face_of(V, F, (xa, y)),
        face_of(V, F, (xb, y)),
        face_of(V, F, (0.1, 0.52)),
        face_of(V, F, (-0.33, 0.41)),
    ]
    res = core.surface_coordinates(V, F, pts)
    on = np.flatnonzero(np.isclose(V[res.vertices, 1], y, atol=1e-12))
    assert len(on) == 15
    t = (V[res.vertices[on], 0] - xa) / (xb - xa)
    np.testing.assert_allclose(res.weights[on, 0], 1 - t, atol=1e-9)
    np.testing.assert_allclose(res.weights[on, 1], t, atol=1e-9)
    np.testing.assert_allclose(res.weights[on, 2:], 0, atol=1e-9)


@pytest.mark.parametrize("tangent", ["project", "flatten"])
def test_isometry_invariance_with_surface_point_corners(tangent):
    n = 61
    V, F = shapes.grid(n, 2.0)
    C = np.array([[-0.42, -0.35], [0.47, -0.31], [0.36, 0.44], [-0.29, 0.5]])
    pts = [face_of(V, F, c) for c in C]
    flat = core.surface_coordinates(V, F, pts, tangent=tangent, exact=True)
    R = shapes.roll_onto_cylinder(V, 0.6)
    rolled = core.surface_coordinates(R, F, pts, tangent=tangent, exact=True)  # same faces + barycentrics
    assert np.array_equal(flat.vertices, rolled.vertices)
    # the rolled sheet's flat triangles are chords of the cylinder: edge lengths change by
    # ~(h/R)^2/24 ~ 1e-4 relative, so the discrete metric is isometric only to that order;
    # "project" frames also see the roll through the vertex normals
    np.testing.assert_allclose(rolled.weights, flat.weights, atol=1e-5 if tangent == "flatten" else 1e-4)


# ---------------------------------------------------------------------------- exact placement
@pytest.mark.parametrize("surface", ["sphere", "paraboloid"])
def test_rectangle_by_size_has_the_requested_geodesic_side_lengths(surface):
    if surface == "sphere":
        V, F = shapes.icosphere(4)
        c = closest_points(V, F, [[0.31, 0.17, 2.0]]).points()[0]
        w, hgt = 0.55, 0.32
    else:
        V, F = shapes.height_field("paraboloid", 81)
        c = closest_points(V, F, [[0.11, -0.07, 1.0]]).points()[0]
        w, hgt = 0.7, 0.45
    pts = core.geodesic_polygon(V, F, c, width=w, height=hgt, rotation=0.4)
    assert len(pts) == 4 and all(isinstance(p, SurfacePoint) for p in pts)
    L = plain_side_lengths(V, F, pts)
    np.testing.assert_allclose(L, [w, hgt, w, hgt], rtol=1e-6)
    assert all(max(p.barycentric) < 1 - 1e-6 for p in pts)  # not snapped to vertices
    res = core.surface_coordinates(V, F, pts)
    np.testing.assert_allclose(res.weights.sum(1), 1, atol=1e-12)


@pytest.mark.parametrize("first", [True, False])
def test_side_measurements_in_their_strips_equal_whole_mesh_geodesics(first):
    """The sides of a placement are measured on a strip along each chord (the bound's ellipsoid
    lies within sqrt(B^2 - chord^2) / 2 of it): those lengths must equal pygeodesic's on the whole
    mesh (points inserted independently) to rounding, also when the strip is as thin as a redo
    step makes it (a bound 0.2% beyond the last lengths) and
    on a surface curved enough that the geodesics bow far from the chords."""
    from core.corners.frame import shoot_from
    from core.corners.side_lengths import measure_sides

    V, F = shapes.icosphere(5)  # edges ~0.04: a thin strip is thin in faces too
    c = closest_points(V, F, [[0.31, 0.17, 2.0]]).points()[0]
    pl = core.Placer(V, F)
    a = np.array([0.3, 1.9, 3.4, 4.6])  # an irregular quadrilateral
    r = np.array([0.75, 0.82, 0.68, 0.9])
    fr = pl.frame(c, 2.6 * r.max())
    pts, loc, end = shoot_from(fr, a, r)
    exact = plain_side_lengths(V, F, pts)
    chord = np.linalg.norm(np.roll(end, -1, 0) - end, axis=1)
    assert (exact / chord - 1).min() > 1e-2  # the geodesics bow away from the chords
    guess = exact
    got = measure_sides(fr, loc, end, guess, margin=0.03 if first else 0.002, first=first)
    np.testing.assert_allclose(got, exact, rtol=1e-12)


def test_the_rectangle_jacobian_from_the_sides_end_directions_matches_finite_differences():
    """The rectangle's Newton step uses the first variation of length (a side changes by -u . dx
    at each end, u its unit direction there, read from the distance field and by shooting back):
    against central differences of the exact measured sides (pygeodesic on the strips) on a smooth
    surface, every entry agrees to 1e-3 of the matrix's scale."""
    from core.corners.frame import directions, shoot_from
    from core.corners.rectangle import ANGLE_STEP, first_variation
    from core.corners.side_lengths import measure_sides

    V, F = shapes.height_field("paraboloid", 121)
    c = closest_points(V, F, [[0.11, -0.07, 1.0]]).points()[0]
    pl = core.Placer(V, F)
    sign = np.array([1, -1, 1, -1])
    base = np.array([np.pi, 0.0, 0.0, np.pi])
    x0 = np.array([0.41, 0.43, 0.40, 0.42, 0.6])
    fr = pl.frame(c, 2.6 * x0[:4].max())

    def measure(x, tangents=None):
        ang = 0.4 + base + sign * x[4]
        _, loc, end = shoot_from(fr, ang, x[:4])
        dr = fr.last_directions.copy()
        d = measure_sides(fr, loc, end, np.full(4, 0.6), tangents=tangents)
        return np.r_[d, x[0] + x[2] - x[1] - x[3]], dr, ang

    tangents = {}
    _, dr, ang = measure(x0, tangents)
    ce, pe = directions(fr, ang + ANGLE_STEP)
    _, loc0, end0 = shoot_from(fr, ang, x0[:4])
    dth = (fr.shooter.shoot(ce, pe, x0[:4], fr.ct)[0] - end0) / ANGLE_STEP
    Ja = first_variation(tangents, dr, dth, sign)
    assert Ja is not None
    Jd = np.zeros((5, 5))
    for k in range(5):
        e = np.zeros(5)
        e[k] = 1e-5
        Jd[:, k] = (measure(x0 + e)[0] - measure(x0 - e)[0]) / 2e-5
    np.testing.assert_allclose(Ja, Jd, atol=1e-3 * np.abs(Jd).max())


def test_placer_redo_steps_are_the_same_exact_rectangles():
    """A redo panel's steps (size, angle, another centre) through one core.Placer: it reuses the
    centre's region and starts from the last solution, but every rectangle still has the requested
    geodesic sides (pygeodesic on the whole mesh, points inserted independently) and matches a cold
    geodesic_rectangle; the warm start needs no more side measurements than the cold solve, fewer on
    average."""
    V, F = shapes.height_field("paraboloid", 81)
    c = closest_points(V, F, [[0.11, -0.07, 1.0]]).points()[0]
    c2 = closest_points(V, F, [[0.16, -0.05, 1.0]]).points()[0]
    pl = core.Placer(V, F)
    pl.rectangle(c, 0.7, 0.45, 0.4)
    cold_iterations = pl.info["iterations"]
    warm_iterations, reused = [], []
    steps = ((c, 0.72, 0.45, 0.4), (c, 0.72, 0.47, 0.55), (c, 0.7, 0.44, 0.7), (c2, 0.72, 0.47, 0.55))
    for center, w, hgt, rot in steps:
        pts = pl.rectangle(center, w, hgt, rot)
        assert pl.info["warm"]
        warm_iterations.append(pl.info["iterations"])
        reused.append(pl.info.get("frames_reused", 0))
        np.testing.assert_allclose(plain_side_lengths(V, F, pts), [w, hgt, w, hgt], rtol=1e-6)
        cold = core.geodesic_rectangle(V, F, center, w, hgt, rot)
        X = np.array([q.position(V, F) for q in pts])
        Y = np.array([q.position(V, F) for q in cold])
        np.testing.assert_allclose(X, Y, atol=1e-8)
    # same centre: its region is kept (cut larger once the decal grew); another centre: a new one
    assert reused[1] >= 1 and reused[2] >= 1 and reused[3] == 0, reused
    # Newton from the sides' first variation needs 3-4 measurements either way; the warm start never
    # needs more, and fewer on average
    assert max(warm_iterations[:3]) <= cold_iterations and sum(warm_iterations[:3]) < 3 * cold_iterations, (
        cold_iterations,
        warm_iterations,
    )


@pytest.mark.parametrize("short", [0.999, 0.95])
def test_sides_measured_from_a_guess_too_short_are_extended_to_the_exact_lengths(short):
    """A warm start's first measurement propagates only a little beyond the guessed sides: where a
    side is longer than that (a guess too short, as a start that lands farther off than usual), its
    propagation is extended until it is reached, and every side is the exact length (pygeodesic on
    the whole mesh, the points inserted independently), as with a generous guess."""
    from core.corners.frame import shoot_from
    from core.corners.side_lengths import measure_sides

    V, F = shapes.height_field("paraboloid", 81)
    c = closest_points(V, F, [[0.11, -0.07, 1.0]]).points()[0]
    fr = core.Placer(V, F).frame(c, 1.2)
    ang = 0.4 + np.array([np.pi + 0.6, -0.6, 0.6, np.pi - 0.6])
    pts, loc, end = shoot_from(fr, ang, np.array([0.42, 0.4, 0.41, 0.43]))
    exact = plain_side_lengths(V, F, pts)
    got = measure_sides(fr, loc, end, short * exact, margin=1e-4, first=False)
    np.testing.assert_allclose(got, exact, rtol=1e-9)


def test_a_moved_centre_inside_the_last_region_reuses_it_and_places_the_same_rectangle():
    """An offset or a moved handle: the new centre lies a little away from the last one, inside its
    region. The placer inserts it into a copy of that region instead of cutting a new one; the
    rectangle is the one a fresh placer finds (and has the requested geodesic sides)."""
    V, F = shapes.height_field("paraboloid", 81)
    c = closest_points(V, F, [[0.11, -0.07, 1.0]]).points()[0]
    pl = core.Placer(V, F)
    pl.rectangle(c, 0.5, 0.3, 0.4)
    for off in (0.01, 0.03):
        moved = pl.shoot(c, [0.4], [off])[0]
        pts = pl.rectangle(moved, 0.5, 0.3, 0.4)
        assert pl.info.get("frames_within", 0) == 1, pl.info
        fresh = core.Placer(V, F).rectangle(moved, 0.5, 0.3, 0.4)
        X = np.array([q.position(V, F) for q in pts])
        Y = np.array([q.position(V, F) for q in fresh])
        np.testing.assert_allclose(X, Y, atol=1e-8)
        np.testing.assert_allclose(plain_side_lengths(V, F, pts), [0.5, 0.3, 0.5, 0.3], rtol=1e-6)


# placement must succeed at most random points of the scan meshes. On cat-00 a 3% x 2%
# (of the bounding-box diagonal) rectangle, ~4.5 edges wide, at two of the random points:
CAT_POINTS = [
    (7937, (0.978807180998904, 0.019014278822406774, 0.0021785401786893178), 2.5549638088547897),
    (13272, (0.15865173381980024, 0.17789920231940143, 0.6634490638607984), 2.9376166571460542),
    # 4% x 2.67%: Newton from the planar guess wanders off here too; continuation finds it
    (9106, (0.46708838393391505, 0.05403205750091181, 0.47887955856517317), 0.6744254013518456),
]
CAT_SIZES = [(0.03, 0.02), (0.03, 0.02), (0.04, 0.04 * 2 / 3)]


@pytest.mark.parametrize("k", [0, 1, 2])
def test_rectangles_on_the_cat_are_found_where_they_exist(shared_mesh, k):
    """Point 0: the centre's region cut from a copy of its neighbourhood must not be refused for the
    bow-ties the cut itself makes (a false "non-manifold vertices" refusal on a clean mesh). Point
    1: the surface curves so much at this scale that the planar first guess is 26% off and Broyden
    wandered off ("does not exist"); Newton from the sides' first variation finds it now. Point 2:
    Newton from the planar guess wanders off too; continuation in size finds it (the placer says
    so). All have exact sides (pygeodesic on the whole mesh, points inserted independently)."""
    V, faces = shared_mesh("cat-00.off")
    F = triangles(faces)
    diag = float(np.linalg.norm(V.max(0) - V.min(0)))
    f, b, rot = CAT_POINTS[k]
    w, hgt = CAT_SIZES[k][0] * diag, CAT_SIZES[k][1] * diag
    pl = core.Placer(V, F)
    pts = pl.rectangle(SurfacePoint(f, b), w, hgt, rot)
    assert pl.info.get("continued", False) == (k == 2), pl.info
    np.testing.assert_allclose(plain_side_lengths(V, F, pts), [w, hgt, w, hgt], rtol=1e-6)
    res = core.surface_coordinates(V, F, pts)
    np.testing.assert_allclose(res.weights.sum(1), 1, atol=1e-12)


def test_a_rectangle_too_large_for_the_curvature_says_up_to_which_size_one_exists(shared_mesh):
    """Where no larger rectangle is found, the refusal names a size that was found there, and asking
    for it next (as the redo panel does, on the same Placer) places it with exact sides."""
    import re

    V, faces = shared_mesh("cat-00.off")
    F = triangles(faces)
    diag = float(np.linalg.norm(V.max(0) - V.min(0)))
    f, b, rot = CAT_POINTS[1]
    w, hgt = 0.048 * diag, 0.032 * diag
    pl = core.Placer(V, F)
    with pytest.raises(PolygonError, match="make the decal at most") as e:
        pl.rectangle(SurfacePoint(f, b), w, hgt, rot)
    w2, h2 = (float(x) for x in re.search(r"at most ([0-9.e-]+) x ([0-9.e-]+)", str(e.value)).groups())
    assert w2 < w and h2 < hgt and abs(w2 / h2 - 1.5) < 0.01
    pts = pl.rectangle(SurfacePoint(f, b), w2, h2, rot)
    np.testing.assert_allclose(plain_side_lengths(V, F, pts), [w2, h2, w2, h2], rtol=1e-6)


def test_rectangle_on_a_plane_is_the_planar_rectangle():
    V, F = shapes.grid(41, 2.0, jitter=0.3)
    c = face_of(V, F, (0.07, -0.04))
    rot = 0.5
    pts = core.geodesic_polygon(V, F, c, width=0.8, height=0.5, rotation=rot)
    X = np.array([p.xyz for p in pts])[:, :2]
    u = np.array([np.cos(rot), np.sin(rot)])
    v = np.array([-u[1], u[0]])
    half = np.array([[-0.4, -0.25], [0.4, -0.25], [0.4, 0.25], [-0.4, 0.25]])
    ref = np.array([0.07, -0.04]) + half @ np.stack([u, v])
    np.testing.assert_allclose(X, ref, atol=1e-9)


@pytest.mark.parametrize("w,hgt", [(0.3, 0.2), (0.4, 0.3), (0.5, 0.3)])
def test_rectangle_on_a_blender_grid_with_corners_on_its_lines_is_placed(w, hgt):
    """Blender's 30 x 30 grid of size 2 (float32 coordinates, quads split as its loop triangles
    are): a rectangle at (-0.4, -0.3) with rotation 0 puts its corners within float32 rounding of
    the grid lines, where insertion puts them onto the lines. The sides between the inserted
    points are then off by that rounding whatever the step, and this was refused as "does not
    exist". It is the planar rectangle (closed form: on a plane the geodesic sides are the
    chords), and its coordinates reproduce the plane."""
    n = 31
    f32 = np.float32
    xs = (f32(-1) + np.arange(n, dtype=f32) * f32(2 / 30)).astype(np.float64)  # as Blender computes them
    X, Y = np.meshgrid(xs, xs, indexing="xy")
    V = np.c_[X.ravel(), Y.ravel(), np.zeros(X.size)]
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    F = np.r_[np.c_[a, b, c], np.c_[a, c, d]]
    center = closest_points(V, F, [[-0.4, -0.3, 0.0]]).points()[0]
    pts = core.geodesic_polygon(V, F, center, width=w, height=hgt, rotation=0.0, reference=[1.0, 0.0, 0.0])
    X = np.array([p.xyz for p in pts])[:, :2]
    ref = np.array([-0.4, -0.3]) + np.array([[-w, -hgt], [w, -hgt], [w, hgt], [-w, hgt]]) / 2
    np.testing.assert_allclose(X, ref, atol=1e-7)
    res = core.surface_coordinates(V, F, pts)
    np.testing.assert_allclose(res.weights.sum(1), 1, atol=1e-12)
    np.testing.assert_allclose(res.weights @ X, V[res.vertices, :2], atol=1e-6)  # planar reproduction


@pytest.mark.parametrize("r", [0.3, 0.37, 0.5])
def test_polygons_from_vertices_of_a_regular_grid_have_their_corners_in_closed_form(r):
    """The everyday Blender case: a regular grid, a vertex centre, round angles, so that the corner
    geodesics run along the triangles' diagonals or through vertex after vertex: regular 4-gons at
    rotation pi/4 (corners at r along the diagonals) and squares at rotation 0 (corners at
    (+-r/2, +-r/2)) are the planar ones."""
    n = 21
    V, F = shapes.grid(n, 2.0)
    for v in (vid(n, 10, 10), vid(n, 6, 8), vid(n, 7, 9), vid(n, 11, 9), vid(n, 11, 10), vid(n, 14, 13)):
        pts = core.geodesic_polygon(V, F, v, r, 4, rotation=np.pi / 4)
        a = np.pi / 4 + np.pi / 2 * np.arange(4)
        np.testing.assert_allclose(
            np.array([p.xyz for p in pts]),
            V[v] + r * np.c_[np.cos(a), np.sin(a), np.zeros(4)],
            rtol=0,
            atol=1e-9,
        )
        sq = core.geodesic_polygon(V, F, v, width=r, height=r, rotation=0.0)
        half = r / 2 * np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]])
        np.testing.assert_allclose(np.array([p.xyz for p in sq]), V[v] + half, rtol=0, atol=1e-9)


def test_regular_ngon_exact_corners_are_at_the_radius():
    import pygeodesic.geodesic as pg

    V, F = shapes.icosphere(4)
    c = SurfacePoint(1234, (0.2, 0.35, 0.45))
    pts = core.geodesic_polygon(V, F, c, 0.4, 6, snap=False, rotation=0.2)
    assert len(pts) == 6 and all(isinstance(p, SurfacePoint) for p in pts)
    Vn, Fn, idx = insert_plainly(V, F, [c] + pts)
    alg = pg.PyGeodesicAlgorithmExact(Vn, Fn.astype(np.int32))
    d = [alg.geodesicDistance(idx[0], k)[0] for k in idx[1:]]
    np.testing.assert_allclose(d, 0.4, rtol=1e-6)


# ---------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "bad, match",
    [
        (SurfacePoint(10**6, (0.2, 0.3, 0.5)), "out of range"),
        (SurfacePoint(-1, (0.2, 0.3, 0.5)), "out of range"),
        (SurfacePoint(5, (0.2, 0.3, 0.6)), "sum to"),
        (SurfacePoint(5, (-0.2, 0.7, 0.5)), "negative"),
        (SurfacePoint(5, (np.nan, 0.5, 0.5)), "finite"),
    ],
)
def test_bad_surface_points_get_clear_errors(bad, match):
    V, F = shapes.icosphere(3)
    with pytest.raises(PolygonError, match=match):
        core.surface_coordinates(V, F, [bad, 100, 200])


def test_surface_point_on_a_degenerate_face_is_refused():
    V, F = shapes.grid(11, 2.0)
    V = V.copy()
    V[F[7, 2]] = V[F[7, 0]] + 1e-9 * (V[F[7, 1]] - V[F[7, 0]])  # face 7 collapses to a needle
    with pytest.raises(MeshError, match="degenerate"):
        core.surface_coordinates(V, F, [SurfacePoint(7, (0.3, 0.3, 0.4)), 60, 80])


def test_two_corners_on_the_same_point_are_refused():
    V, F = shapes.icosphere(3)
    p = SurfacePoint(5, (0.2, 0.3, 0.5))
    with pytest.raises(PolygonError, match="same point"):
        core.surface_coordinates(V, F, [p, SurfacePoint(5, (0.2, 0.3, 0.5)), 100])
    v = int(F[5, 0])
    with pytest.raises(PolygonError, match="same point"):
        core.surface_coordinates(V, F, [SurfacePoint(5, (1.0, 0.0, 0.0)), v, 100])


def test_bad_placements_get_clear_errors():
    V, F = shapes.grid(21, 2.0)
    c = face_of(V, F, (0.8, 0.0))
    with pytest.raises(PolygonError, match="leaves the surface"):
        core.geodesic_polygon(V, F, c, width=0.8, height=0.3)
    with pytest.raises(PolygonError, match=r"width must be a finite number > 0 \(got -1\)"):
        core.geodesic_polygon(V, F, c, width=-1, height=0.3)
    with pytest.raises(PolygonError, match="both width and height"):
        core.geodesic_polygon(V, F, c, width=0.2)


def test_unique_reconstruction_with_surface_point_corners_maps_back_to_input_triangles():
    V, F = shapes.grid(31, 2.0, jitter=0.2)
    C = np.array([[-0.41, -0.33], [0.45, -0.37], [0.39, 0.42], [-0.36, 0.47]])
    pts = [face_of(V, F, c) for c in C]
    pol = core.SurfacePolygon(V, F, pts)
    res = pol.coordinates()
    sp = pol.center_of_mass(res.weights[::7])
    assert (sp.face < len(F)).all() and (sp.vertex < len(V)).all()
    # on the plane the centre of mass with the coordinates as masses is the point itself
    np.testing.assert_allclose(sp.xyz, V[res.vertices[::7]], atol=1e-9)
    np.testing.assert_allclose(np.einsum("rk,rkd->rd", sp.barycentric, V[F[sp.face]]), sp.xyz, atol=1e-9)
