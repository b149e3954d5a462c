"""Malformed arguments get our own error naming the argument: never a
TypeError/IndexError/OverflowError from inside, never a silent truncation, rounding, flattening
or a shorter result than asked for."""

import numpy as np
import pytest

import core
from core.mesh import shapes


@pytest.fixture(scope="module")
def plane():
    return shapes.grid(21, size=2.0)


def _square(n=21):
    return [5 * n + 5, 5 * n + 15, 15 * n + 15, 15 * n + 5]


@pytest.mark.parametrize(
    "faces,match",
    [
        (None, "faces is None"),
        ("0 1 2", "faces must be"),
        (42, "faces must be"),
        ("flat", "shape"),  # the (T, 3) array raveled to 1-D
        ("fraction", "whole vertex indices"),
        ("strings", "strings"),
        ("bools", "booleans"),
        ("two columns", "at least 3"),
        ("ragged flat", "not a list of vertex indices"),
        ("huge", "too large"),
        ("out of range", "outside"),
    ],
)
def test_malformed_faces_raise_mesh_error(plane, faces, match):
    V, F = plane
    bad = {
        "flat": F.ravel(),
        "fraction": F + 0.25,
        "strings": F.astype(str),
        "bools": F > 5,
        "two columns": F[:, :2],
        "ragged flat": [list(F[0]), 7, 8],
        "huge": [[0, 1, 2**70]],
        "out of range": np.r_[F, [[0, 1, len(V)]]],
    }.get(faces, faces)
    with pytest.raises(core.MeshError, match=match):
        core.surface_coordinates(V, bad, _square())


@pytest.mark.parametrize(
    "corners,match",
    [
        (None, "corners is None"),
        ([0, 40, 2**70], "too large"),
        ([0.0, 40.6, 300.0], "whole vertex indices"),
        ([[110, 115], [325, 320]], "1-D"),
        (["110", "115", "325"], "strings"),
        ("110 115 325", "string"),
        ([True, False, True], "booleans"),
        (110, "1-D"),
        ([110, 115, float("nan")], "whole vertex indices"),
        ([0, 40, 2**63 + 5], "too large"),
    ],
)
def test_malformed_corners_raise_polygon_error(plane, corners, match):
    V, F = plane
    with pytest.raises(core.PolygonError, match=match):
        core.surface_coordinates(V, F, corners)


@pytest.mark.parametrize(
    "vertices,match",
    [
        (None, "vertices is None"),
        ("strings", "strings"),
        ("two columns", r"shape \(M, 3\)"),
        ("complex", "complex"),
        ("objects", "entry"),
    ],
)
def test_malformed_vertices_raise_mesh_error(plane, vertices, match):
    V, F = plane
    bad = {
        "strings": V.astype(str),
        "two columns": V[:, :2],
        "complex": V + 0j,
        "objects": np.array([list(v) for v in V[:-1]] + [["a", 0, 0]], dtype=object),
    }.get(vertices, vertices)
    with pytest.raises(core.MeshError, match=match):
        core.surface_coordinates(bad, F, _square())


def test_whole_float_indices_are_accepted(plane):
    V, F = plane
    ref = core.surface_coordinates(V, F, _square())
    res = core.surface_coordinates(V, F.astype(float), np.array(_square(), dtype=float))
    np.testing.assert_array_equal(ref.vertices, res.vertices)
    np.testing.assert_array_equal(ref.weights, res.weights)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(radius=-0.3), r"radius must be a finite number > 0 \(got -0.3\)"),
        (dict(radius=float("nan")), r"radius must be a finite number > 0 \(got nan\)"),
        (dict(radius=float("inf")), r"radius must be a finite number > 0 \(got inf\)"),
        (dict(radius=0.0), r"radius must be a finite number > 0 \(got 0\)"),
        (dict(radius="0.3"), r"radius must be a finite number > 0 \(got '0.3'\)"),
        (dict(center=10**9), "out of range"),
        (dict(center=-1), "out of range"),
        (dict(center=110.5), "whole vertex index"),
        (dict(center=True), "vertex index"),
        (dict(n=2), r"n \(the number of corners\) must be a whole number >= 3 \(got 2\)"),
        (dict(n=0), r"must be a whole number >= 3 \(got 0\)"),
        (dict(n=4.5), r"must be a whole number >= 3 \(got 4.5\)"),
        (dict(rotation=float("nan")), r"rotation must be a finite number of radians \(got nan\)"),
        (dict(rotation=float("-inf")), r"rotation must be a finite number of radians \(got -inf\)"),
    ],
)
@pytest.mark.parametrize("snap", [False, True], ids=["exact", "snapped"])
def test_bad_geodesic_polygon_arguments(plane, capfd, kwargs, match, snap):
    V, F = plane
    args = dict(center=10 * 21 + 10, radius=0.3, n=5) | kwargs
    with pytest.raises(core.PolygonError, match=match):
        core.geodesic_polygon(V, F, **args, snap=snap)
    out, err = capfd.readouterr()
    assert out == ""  # nothing reaches pygeodesic (it prints to stdout)


def test_geodesic_polygon_returns_what_was_asked(plane):
    V, F = plane
    for n in (3, 5, 12):
        assert len(core.geodesic_polygon(V, F, 10 * 21 + 10, 0.5, n, snap=True)) == n
        exact = core.geodesic_polygon(V, F, 10 * 21 + 10, 0.5, n)
        assert len(exact) == n and all(isinstance(p, core.SurfacePoint) for p in exact)


def test_geodesic_polygon_places_corners_exactly_by_default(plane):
    """No snapping unless asked. On the plane exp_c is c + r (cos a, sin a)
    (a closed form), at a = rotation + 2 pi k / n from +X; the snapped corners are vertices."""
    V, F = plane
    c = 10 * 21 + 10
    pts = core.geodesic_polygon(V, F, c, 0.37, 7, rotation=0.25)
    a = 0.25 + 2 * np.pi * np.arange(7) / 7
    want = V[c] + 0.37 * np.c_[np.cos(a), np.sin(a), np.zeros(7)]
    got = np.array([p.position(V, F) for p in pts])
    np.testing.assert_allclose(got, want, atol=1e-12)
    assert pts == core.geodesic_polygon(V, F, c, 0.37, 7, rotation=0.25, snap=False)
    snapped = core.geodesic_polygon(V, F, c, 0.37, 7, rotation=0.25, snap=True)
    assert np.asarray(snapped).dtype.kind == "i" and len(snapped) == 7


def test_geodesic_polygon_radius_below_the_mesh_resolution_says_so():
    """Item 9: a radius of 1-2 edges was reported as "the surface ends or folds before; pick a
    smaller radius" although a larger radius works there."""
    V, F = shapes.grid(21, size=2.0, jitter=0.3, seed=1)
    centre, h = 10 * 21 + 10, 0.1
    for r in (0.8 * h, 1.0 * h):
        with pytest.raises(core.PolygonError, match="edge lengths") as e:
            core.geodesic_polygon(V, F, centre, r, 8, snap=True)
        assert "smaller radius" not in str(e.value)
    assert len(core.geodesic_polygon(V, F, centre, 5 * h, 8, snap=True)) == 8


@pytest.mark.parametrize(
    "point,polygons,match",
    [
        (-1, [[110, 115, 325]], "out of range"),
        (2.5, [[110, 115, 325]], "whole vertex index"),
        (220, [[110.5, 115, 325]], "whole vertex indices"),
        (220, [[[110, 115, 325]]], "shape"),
        (220, [[110, 115]], "at least 3"),
    ],
)
def test_bad_coordinates_at_point_arguments(plane, point, polygons, match):
    V, F = plane
    with pytest.raises(core.PolygonError, match=match):
        core.coordinates_at_point(V, F, point, polygons)


def test_unknown_kinds_are_our_errors(plane):
    V, F = plane
    for kw in (dict(planar="harmonic"), dict(tangent="exp"), dict(planar=["mean_value"])):
        with pytest.raises(core.SurfaceCoordsError, match="choose one of"):
            core.surface_coordinates(V, F, _square(), **kw)
    with pytest.raises(core.SurfaceCoordsError, match="workers"):
        core.surface_coordinates(V, F, _square(), workers=0)


@pytest.mark.parametrize(
    "bad, match",
    [(2.6, "whole vertex index"), ("3", "vertex index"), (10**9, "out of range"), (True, "vertex index")],
)
def test_vertex_corners_in_a_surface_point_list_are_checked_like_vertex_lists(plane, bad, match):
    """A list mixing surface points and vertex indices must not truncate or accept what a vertex-only list
    refuses (2.6 used to become vertex 2)."""
    V, F = plane
    corners = [core.SurfacePoint(0, (0.2, 0.3, 0.5)), 40, 45, bad]
    with pytest.raises(core.PolygonError, match=match):
        core.surface_coordinates(V, F, corners)
