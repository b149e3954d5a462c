"""The inside set: every vertex a polygon encloses is returned, none it does not.

References the code under test did not produce: on a sphere, a convex geodesic polygon is the
intersection of the hemispheres its great-circle sides bound; on a flat sheet, the planar
point-in-polygon test of its straight sides. Vertices within a band around the sides (where the
mesh's geodesics and the smooth ones may put them either way) are not compared.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import triangles

import core
from core.mesh.shapes import grid, uv_sphere

#: placements per surface in the sweep (500 in all)
SWEEP = {"uv_sphere_diagonal_0": 170, "uv_sphere_diagonal_1": 130, "jittered_sheet": 200}


def sphere_inside(X: np.ndarray, C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(inside, band) over unit vectors X (m, 3) for the convex spherical polygon with corners C
    (n, 3): inside every side's hemisphere; band: within 0.02 rad of a side's great circle."""
    C = C / np.linalg.norm(C, axis=1)[:, None]
    nrm = np.cross(C, np.roll(C, -1, axis=0))
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    s = X @ nrm.T  # (m, n) signed sines to each side
    o = np.sign((C.mean(0) @ nrm.T).sum())
    return (o * s > 0).all(1), (np.abs(s) < 0.02).any(1)


def planar_inside(X: np.ndarray, C: np.ndarray, band: float) -> tuple[np.ndarray, np.ndarray]:
    """The same for a convex planar polygon C (n, 2) and points X (m, 2)."""
    a, b = C, np.roll(C, -1, axis=0)
    ab = b - a
    cr = ab[None, :, 0] * (X[:, None, 1] - a[None, :, 1]) - ab[None, :, 1] * (X[:, None, 0] - a[None, :, 0])
    d = cr / np.linalg.norm(ab, axis=1)[None]
    o = np.sign(d[np.argmin(np.abs(X - C.mean(0)).sum(1))].sum())
    return (o * d > 0).all(1), (np.abs(d) < band).any(1)


def _compare(res, inside_ref, band, what):
    got = np.zeros(len(inside_ref), dtype=bool)
    got[res.vertices] = True
    assert np.allclose(res.weights.sum(1), 1.0)
    off = ~band
    missing = np.flatnonzero(inside_ref & off & ~got)
    extra = np.flatnonzero(~inside_ref & off & got)
    assert len(missing) == 0 and len(extra) == 0, (
        f"{what}: {len(missing)} enclosed vertices missing (e.g. {missing[:5]}), {len(extra)} outside "
        "returned "
        f"(e.g. {extra[:5]}); {int(got.sum())} returned, {int((inside_ref & off).sum())} expected off the "
        "band"
    )


@pytest.mark.parametrize("diagonal", [0, 1])
@pytest.mark.parametrize("center, w, h, rot", [((0, -0.3, 0.954), 0.5, 0.3, 1.2), ((1, 0, 0), 0.6, 0.6, 1.2)])
def test_decal_rectangles_on_a_uv_sphere_hold_every_enclosed_vertex(diagonal, center, w, h, rot):
    """The rectangles whose corner triangles hold no inside vertex (every corner's three neighbours
    outside) used to return no vertex at all: the whole inside is returned now."""
    V, F = uv_sphere(64, 32, diagonal=diagonal)
    c = core.closest_points(V, F, [center]).points()[0]
    corners = core.Placer(V, F).rectangle(c, w, h, rot, reference=(1, 0, 0))
    res = core.surface_coordinates(V, F, corners)
    C = np.array([q.position(V, F) for q in corners])
    ref, band = sphere_inside(V, C)
    assert (ref & ~band).sum() >= 20
    _compare(res, ref, band, f"{w} x {h} at {center}")


def test_regular_polygons_on_a_uv_sphere_hold_every_enclosed_vertex():
    """The 4-gon at rotation 0.7 on the equator and the triangle near the pole of the report."""
    V, F = uv_sphere(64, 32)
    for center, n, width, rot in [((1, 0, 0), 4, 0.6, 0.7), ((0, 0.05, 0.998), 3, 0.4, 0.0)]:
        c = core.closest_points(V, F, [center]).points()[0]
        corners = core.geodesic_polygon(V, F, c, radius=width / 2, n=n, rotation=rot)
        res = core.surface_coordinates(V, F, corners)
        ref, band = sphere_inside(V, np.array([q.position(V, F) for q in corners]))
        _compare(res, ref, band, f"{n}-gon at {center}")


def _random_sphere_polygon(rng, V, F, pl):
    x = rng.normal(size=3)
    c = core.closest_points(V, F, [x / np.linalg.norm(x)]).points()[0]
    if rng.random() < 0.25:
        w, h = rng.uniform(0.25, 0.7, 2)
        return pl.rectangle(c, float(w), float(h), float(rng.uniform(0, 2 * np.pi)), reference=(1, 0, 0))
    n = int(rng.choice([3, 4, 5, 6, 8]))
    return core.geodesic_polygon(
        V, F, c, radius=float(rng.uniform(0.15, 0.4)), n=n, rotation=float(rng.uniform(0, 2 * np.pi))
    )


@pytest.mark.parametrize("diagonal", [0, 1])
def test_random_polygons_on_a_uv_sphere_match_the_spherical_inside(diagonal):
    """The sweep: random regular polygons and decal rectangles on Blender's UV sphere, each one's
    inside against the hemispheres of its great-circle sides."""
    V, F = uv_sphere(64, 32, diagonal=diagonal)
    pl = core.Placer(V, F)
    rng = np.random.default_rng(18 + diagonal)
    done = 0
    for k in range(SWEEP[f"uv_sphere_diagonal_{diagonal}"]):
        try:
            corners = _random_sphere_polygon(rng, V, F, pl)
        except core.PolygonError:
            continue  # a rectangle that does not exist there is refused, not placed
        res = core.surface_coordinates(V, F, corners)
        ref, band = sphere_inside(V, np.array([q.position(V, F) for q in corners]))
        _compare(res, ref, band, f"placement {k}")
        done += 1
    assert done >= 0.9 * SWEEP[f"uv_sphere_diagonal_{diagonal}"]


def test_random_polygons_on_a_jittered_sheet_match_the_planar_inside():
    """The sweep on a flat irregular sheet: geodesics are straight, the inside is planar."""
    V, F = grid(31, 2.0, jitter=0.3, seed=5)
    rng = np.random.default_rng(180)
    for k in range(SWEEP["jittered_sheet"]):
        c = core.closest_points(V, F, [(*rng.uniform(-0.45, 0.45, 2), 0.0)]).points()[0]
        n = int(rng.choice([3, 4, 5, 6, 8]))
        corners = core.geodesic_polygon(
            V, F, c, radius=float(rng.uniform(0.08, 0.45)), n=n, rotation=float(rng.uniform(0, 2 * np.pi))
        )
        res = core.surface_coordinates(V, F, corners)
        C = np.array([q.position(V, F) for q in corners])[:, :2]
        ref, band = planar_inside(V[:, :2], C, 1e-6)
        _compare(res, ref, band, f"placement {k}")


@pytest.mark.parametrize(
    "corners, what",
    [
        ([214, 218, 222], "three collinear"),
        ([214, 216, 218, 220], "four collinear"),
        ([214, 220, 217], "folded back"),
    ],
)
def test_polygons_without_area_are_refused(corners, what):
    """Corners on one straight line span no area: refused, not given erratic weights."""
    V, F = grid(21, 2.0)
    with pytest.raises(core.PolygonError, match="collinear"):
        core.surface_coordinates(V, F, corners)


def test_a_thin_polygon_with_area_is_accepted():
    """A 1 x 8 edge rectangle is thin, not degenerate: its coordinates are computed."""
    V, F = grid(21, 2.0)
    res = core.surface_coordinates(V, F, [2 * 21 + 6, 2 * 21 + 14, 3 * 21 + 14, 3 * 21 + 6])
    assert np.allclose(res.weights.sum(1), 1.0) and len(res.vertices) == 18


@pytest.mark.parametrize("name", ["spot.obj", "cheburashka.obj"])
def test_random_polygons_on_scans_return_what_their_traced_sides_enclose(shared_mesh, name):
    """The sweep on real meshes: vertex polygons of random size, each one's inside against the
    vertices its sides (traced by pygeodesic on the whole mesh) enclose, found by brute force."""
    from pygeodesic import geodesic
    from references import enclosed_by_paths

    V, faces = shared_mesh(name)
    F = triangles(faces)
    alg = geodesic.PyGeodesicAlgorithmExact(V, F)
    # the tolerance the inside test states: within half a vertex's longest edge of a side, either way
    ee = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    longest = np.zeros(len(V))
    np.maximum.at(longest, ee[:, 0], np.sqrt(((V[ee[:, 0]] - V[ee[:, 1]]) ** 2).sum(1)))
    area = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1).sum()
    rng = np.random.default_rng(len(name))
    accepted = 0
    for k in range(25):
        c = int(rng.integers(len(V)))
        try:
            corners = core.geodesic_polygon(
                V,
                F,
                c,
                radius=float(rng.uniform(0.03, 0.1) * np.sqrt(area)),
                n=int(rng.choice([3, 4, 6, 8])),
                rotation=float(rng.uniform(0, 6.3)),
                snap=True,
            )
            res = core.surface_coordinates(V, F, corners)
        except core.PolygonError:
            continue  # too large to be injective there, or a thin part inside: refused
        paths = [
            alg.geodesicDistance(int(corners[(i + 1) % len(corners)]), int(corners[i]))[1]
            for i in range(len(corners))
        ]
        far = int(np.argmax(((V - V[corners].mean(0)) ** 2).sum(1)))
        ref, band = enclosed_by_paths(V, F, paths, far, 0.5 * longest * 1.01)
        _compare(res, ref, band, f"{name} polygon {k} around vertex {c}")
        accepted += 1
    assert accepted >= 10


def test_a_polygon_whose_sides_wind_around_a_leg_is_refused(shared_mesh):
    """A pentagon on the camel whose sides go around a leg: on the whole (closed) mesh they cut off
    a piece reaching 4x farther than the corners (brute force over pygeodesic's own paths), which
    the directions to the corners do not hold. Refused; it used to give 140 vertices coordinates."""
    from pygeodesic import geodesic
    from references import enclosed_by_paths

    V, faces = shared_mesh("camel-gallop-07.off")
    F = triangles(faces)
    corners = [int(c) for c in core.geodesic_polygon(V, F, 2286, 0.108, 5, snap=True)]
    alg = geodesic.PyGeodesicAlgorithmExact(V, F)
    paths = [alg.geodesicDistance(corners[(i + 1) % 5], corners[i])[1] for i in range(5)]
    far = int(np.argmax(((V - V[corners].mean(0)) ** 2).sum(1)))
    ref, _ = enclosed_by_paths(V, F, paths, far, np.zeros(len(V)))
    spread = np.linalg.norm(V[corners] - V[corners].mean(0), axis=1).max()
    assert np.linalg.norm(V[ref] - V[corners].mean(0), axis=1).max() > 3 * spread
    with pytest.raises(core.PolygonError, match="bound a region|wind around|too large to be injective"):
        core.surface_coordinates(V, F, corners, workers=1)


def test_a_placed_rectangle_has_coordinates_or_is_refused_with_the_size_that_does(shared_mesh):
    """geodesic_polygon(width=, height=) over cheburashka's folded sliver: the rectangle exists as
    four corners, but its coordinates would be refused (a folded face inside). It is refused where
    it is placed, naming a size whose coordinates exist, checked here."""
    import re

    from core.corners.placement import geodesic_rectangle

    V, faces = shared_mesh("cheburashka.obj")
    F = triangles(faces)
    q = [75, 2872, 1674, 1290]
    c = core.closest_points(V, F, [V[q].mean(0)]).points()[0]
    w = 1.4 * float(np.linalg.norm(V[q] - V[q].mean(0), axis=1).mean())
    corners = geodesic_rectangle(V, F, c, w, w, 0.8)
    with pytest.raises(core.MeshError, match="folded over"):
        core.surface_coordinates(V, F, corners)
    with pytest.raises(core.PolygonError, match="folded over") as err:
        core.geodesic_polygon(V, F, c, width=w, height=w, rotation=0.8)
    fit = float(re.search(r"a ([0-9.]+) x \1 one does", str(err.value)).group(1))
    assert fit < w
    res = core.surface_coordinates(V, F, core.geodesic_polygon(V, F, c, width=fit, height=fit, rotation=0.8))
    assert np.allclose(res.weights.sum(1), 1.0)
