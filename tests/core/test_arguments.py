"""Scalar arguments of the core's entry points: a refusal names the argument and its valid range,
nothing is ignored, a large rotation is the same direction as its remainder modulo 2 pi, and a size
that cannot fit on the surface is refused before any geodesic is propagated."""

import math

import numpy as np
import pytest

import core
import core.corners.placement
import core.corners.rectangle
from core.distances.geodesic import GeodesicSolver
from core.mesh import shapes
from core.region.extent import diameter_bound


@pytest.fixture(scope="module")
def plane():
    return shapes.grid(21, size=2.0)


@pytest.fixture(scope="module")
def sphere():
    return shapes.icosphere(3)


CENTRE = 10 * 21 + 10  # the plane's vertex at the origin


def _planar_rectangle(theta, w, h):
    """Closed form: the corners of a w x h rectangle about the origin of the plane z = 0, its width
    axis at theta from +X, counter-clockwise from the (-w/2, -h/2) corner."""
    c, s = np.cos(theta), np.sin(theta)
    local = np.array([[-w / 2, -h / 2], [w / 2, -h / 2], [w / 2, h / 2], [-w / 2, h / 2]])
    xy = local @ np.array([[c, s], [-s, c]])
    return np.c_[xy, np.zeros(4)]


@pytest.mark.parametrize("rotation", [1e12, 1e15, -3e13, 7.0])
def test_a_large_rotation_places_the_rectangle_of_its_remainder(plane, rotation):
    V, F = plane
    pts = core.geodesic_rectangle(V, F, CENTRE, 0.5, 0.3, rotation=rotation)
    xyz = np.array([p.xyz for p in pts])
    np.testing.assert_allclose(
        xyz, _planar_rectangle(math.remainder(rotation, 2 * math.pi), 0.5, 0.3), atol=1e-9
    )


def test_a_large_rotation_places_the_regular_polygon_of_its_remainder(plane):
    V, F = plane
    pts = core.geodesic_polygon(V, F, CENTRE, radius=0.4, n=5, rotation=1e15)
    a = math.remainder(1e15, 2 * math.pi) + 2 * np.pi * np.arange(5) / 5
    np.testing.assert_allclose(
        np.array([p.xyz for p in pts]), 0.4 * np.c_[np.cos(a), np.sin(a), np.zeros(5)], atol=1e-9
    )


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(width=-1.0, height=0.3), r"width must be a finite number > 0 \(got -1\)"),
        (dict(width=0.0, height=0.3), r"width must be a finite number > 0 \(got 0\)"),
        (dict(width=0.3, height=float("nan")), r"height must be a finite number > 0 \(got nan\)"),
        (dict(width=float("inf"), height=0.3), r"width must be a finite number > 0 \(got inf\)"),
        (
            dict(width=0.3, height=0.3, rotation=float("inf")),
            r"rotation must be a finite number of radians \(got inf\)",
        ),
        (
            dict(width=0.3, height=0.3, rotation=float("nan")),
            r"rotation must be a finite number of radians \(got nan\)",
        ),
    ],
)
def test_bad_rectangle_arguments_are_named_with_their_range(plane, kwargs, match):
    V, F = plane
    for call in (
        lambda: core.geodesic_polygon(V, F, CENTRE, **kwargs),
        lambda: core.Placer(V, F).rectangle(
            CENTRE, kwargs["width"], kwargs["height"], kwargs.get("rotation", 0.0)
        ),
    ):
        with pytest.raises(core.PolygonError, match=match):
            call()


def test_shot_lengths_and_angles_are_checked(plane):
    V, F = plane
    pl = core.Placer(V, F)
    with pytest.raises(core.PolygonError, match=r"lengths must be finite numbers > 0 \(got nan\)"):
        pl.shoot(CENTRE, [0.0], [float("nan")])
    with pytest.raises(core.PolygonError, match=r"angles must be finite numbers of radians \(got inf\)"):
        pl.shoot(CENTRE, [float("inf")], [0.3])
    with pytest.raises(core.PolygonError, match="cannot fit on this surface"):
        pl.shoot(CENTRE, [0.0], [1e30])


def test_other_scalar_arguments_are_checked(plane):
    V, F = plane
    with pytest.raises(core.PolygonError, match=r"max_distance must be a finite number >= 0 \(got nan\)"):
        core.closest_points(V, F, [[0.0, 0.0, 29.0]], max_distance=float("nan"))
    with pytest.raises(core.PolygonError, match=r"positions must be finite numbers \(position 0 is \(nan"):
        core.closest_points(V, F, [[float("nan"), 0.0, 0.0]])
    w = np.full((3, 4), 0.25)
    with pytest.raises(core.PolygonError, match=r"rotation must be a finite number of radians \(got nan\)"):
        core.decal_uv(w, rotation=float("nan"))
    with pytest.raises(core.PolygonError, match=r"scale must be a finite number > 0 \(got 0\)"):
        core.decal_uv(w, scale=0.0)
    with pytest.raises(core.PolygonError, match=r"n \(the number of corners\) must be a whole number >= 3"):
        core.regular_polygon(2)
    quad = [[5 * 21 + 5, 5 * 21 + 15, 15 * 21 + 15, 15 * 21 + 5]]
    with pytest.raises(core.PolygonError, match=r"columns must be a whole number >= 1 \(got 1.5\)"):
        core.layout_uv(V, F, quad, 1.5)
    with pytest.raises(core.PolygonError, match="polygons must be whole vertex indices"):
        core.layout_uv(V, F, np.array(quad) + 0.5, 1)
    edges = [[0, 1], [1, 2], [2, 23], [23, 22]]
    with pytest.raises(core.PolygonError, match=r"turn_degrees must be a finite number > 0 \(got nan\)"):
        core.layout_from_edges(V, F, edges, turn_degrees=float("nan"))
    with pytest.raises(
        core.PolygonError, match=r"turn_degrees must be a finite number in \(0, 180\) \(got 200\)"
    ):
        core.layout_from_edges(V, F, edges, turn_degrees=200.0)
    with pytest.raises(core.PolygonError, match="edges must be whole vertex indices"):
        core.layout_from_edges(V, F, np.array(edges) + 0.5)


def _no_propagation(*args, **kwargs):
    raise AssertionError("a size that cannot fit was propagated")


@pytest.mark.parametrize("size", [(100.0, 100.0), (9.0, 0.2), (1e300, 1e300)])
def test_a_rectangle_larger_than_the_surface_is_refused_before_any_solving(sphere, monkeypatch, size):
    V, F = sphere
    monkeypatch.setattr(core.corners.rectangle, "measure_sides", _no_propagation)
    monkeypatch.setattr(core.corners.rectangle, "shoot_from", _no_propagation)
    monkeypatch.setattr(core.corners.placement, "shoot_from", _no_propagation)
    with pytest.raises(
        core.PolygonError, match=r"cannot fit on this surface: no two of its points are more than "
    ):
        core.geodesic_rectangle(V, F, 0, *size)
    p = core.closest_points(V, F, [[0.3, 0.2, 0.9]]).points()[0]
    with pytest.raises(core.PolygonError, match="make it smaller than"):
        core.Placer(V, F).rectangle(p, *size)


@pytest.mark.parametrize("mesh", ["plane", "sphere"])
def test_the_extent_bound_is_never_below_a_geodesic_distance(request, mesh):
    """The bound that refuses sizes must never refuse one that fits: it is at least every exact
    geodesic distance (pygeodesic) between vertices, and at least the closed-form diameter."""
    V, F = request.getfixturevalue(mesh)
    bound = diameter_bound(V, F, 0)
    solver = GeodesicSolver(V, F)
    rng = np.random.default_rng(3)
    far = max(float(solver.distances(int(s)).max()) for s in rng.choice(len(V), 6, replace=False))
    closed_form = 2 * math.sqrt(2) if mesh == "plane" else math.pi
    assert far <= bound and closed_form <= bound
    assert bound < 10 * closed_form  # and it is a bound, not infinity


def test_a_duplicate_face_message_names_only_vertices_of_the_mesh(plane):
    """A centre placed on an edge of a doubled face is inserted into every copy of it: the doubled
    faces then hold the inserted point, which must not be named as a vertex (the mesh has
    0..M-1)."""
    V, F = plane
    fi = int(np.flatnonzero((F == CENTRE).any(1))[0])
    P = V[F[fi]]
    k = int(np.argmax([np.linalg.norm(P[i] - P[(i + 1) % 3]) for i in range(3)]))
    a, b = F[fi][k], F[fi][(k + 1) % 3]
    fj = next(t for t in range(len(F)) if t != fi and a in F[t] and b in F[t])
    doubled = np.vstack([F, F[[fi, fj]]])
    bc = np.zeros(3)
    bc[k] = bc[(k + 1) % 3] = 0.5
    with pytest.raises(core.MeshError, match="duplicate faces") as got:
        core.geodesic_rectangle(V, doubled, core.SurfacePoint(fi, bc), 0.5, 0.5)
    named = [
        int(t)
        for t in str(got.value).split("on vertices ")[1].split(" (")[0].replace(" and", ",").split(",")
        if t.strip().isdigit()
    ]
    assert named and max(named) < len(V), str(got.value)
    assert set(named) <= set(F[fi]) | set(F[fj]), str(got.value)
    assert "a point inserted" in str(got.value)


def test_a_rectangle_no_geodesic_ball_can_hold_is_refused_before_solving():
    """3.0 x 0.2 on a unit sphere: its width side is a shortest geodesic of length 3, so it needs a
    regular ball of area at least 0.79 pi 3^2 = 22 > 4 pi. Refused from the areas alone, naming the
    longest side that could fit; a 2.0 x 0.5 rectangle, under that, is still placed."""
    from core.mesh.shapes import uv_sphere

    V, F = uv_sphere(64, 32)
    pl = core.Placer(V, F)
    c = core.closest_points(V, F, [(1, 0, 0)]).points()[0]
    with pytest.raises(core.errors.BeyondSurfaceError, match="cannot be injective") as err:
        pl.rectangle(c, 3.0, 0.2)
    area = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1).sum()
    assert err.value.limit == pytest.approx(np.sqrt(area / (0.75 * np.pi)))
    assert 2.0 < err.value.limit < 3.0
    assert len(pl.rectangle(c, 2.0, 0.5)) == 4


def test_a_rectangle_too_large_for_a_geodesic_ball_is_refused_after_a_smaller_one_was_placed():
    """A Placer that placed a rectangle which fits (0.4 x 0.3 on a unit sphere) still refuses a larger
    one that cannot (3.0 x 0.2, as above), before solving: having passed once says nothing of a
    larger size."""
    from core.mesh.shapes import uv_sphere

    V, F = uv_sphere(64, 32)
    pl = core.Placer(V, F)
    c = core.closest_points(V, F, [(1, 0, 0)]).points()[0]
    assert len(pl.rectangle(c, 0.4, 0.3)) == 4
    with pytest.raises(core.errors.BeyondSurfaceError, match="cannot be injective"):
        pl.rectangle(c, 3.0, 0.2)
