"""The decal's edge at pixel sharpness: coordinates on the ring of vertices just
outside the polygon, so that texture coordinates continue across the sides inside the faces that
straddle them, and the material can clip per pixel at the target polygon.

References the code under test did not produce: the mesh's own edges (which vertices are the ring),
linear precision of the planar coordinates outside the polygon on a flat sheet (sum_i b_i v_i = p, a
closed form), the target polygon's sides (core.regular_polygon is a closed form checked in
test_applications), and the points where the traced geodesic sides cross the mesh's edges, located on
the input triangles by an exact closest-point search."""

import numpy as np
import pytest

import core
from core.inside.winding import winding_number
from core.mesh import shapes


def _outside_neighbours(F, inside, corners):
    """Input vertices next to an inside vertex (by the mesh's edges) or on a face holding a corner that
    is a surface point, and not inside themselves."""
    ins = np.zeros(F.max() + 1, bool)
    ins[inside] = True
    e = np.r_[F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]
    e = np.r_[e, e[:, ::-1]]
    out = set(e[ins[e[:, 0]] & ~ins[e[:, 1]], 1].tolist())
    for c in corners:
        if isinstance(c, core.SurfacePoint):
            out |= {int(v) for v in F[c.face] if not ins[v]}
    return out


def _sphere_rectangle():
    V, F = shapes.icosphere(5)
    p = core.closest_points(V, F, [[0.3, 0.2, 1.0]]).points()[0]
    return V, F, core.geodesic_polygon(V, F, p, width=0.6, height=0.4, rotation=0.3)


def _sphere_hexagon():
    V, F = shapes.icosphere(5)
    p = core.closest_points(V, F, [[0.3, 0.2, 1.0]]).points()[0]
    return V, F, core.geodesic_polygon(V, F, p, 0.35, 6, snap=False)


def _bent_rectangle():
    V, F = shapes.grid(61, 2.0, jitter=0.3)
    V = shapes.roll_onto_cylinder(V, 0.7)
    p = core.closest_points(V, F, [V[30 * 61 + 30] + [0.01, 0.003, 0]]).points()[0]
    return V, F, core.geodesic_polygon(V, F, p, width=0.9, height=0.6, rotation=0.4)


CASES = {
    "sphere rectangle": _sphere_rectangle,
    "sphere hexagon": _sphere_hexagon,
    "bent sheet rectangle": _bent_rectangle,
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_outer_ring_is_every_outside_neighbour_of_the_inside(case):
    V, F, corners = CASES[case]()
    res = core.surface_coordinates(V, F, corners, outer_ring=True)
    ring = res.ring
    assert set(ring.vertices.tolist()) | set(ring.undefined.tolist()) == _outside_neighbours(
        F, res.vertices, corners
    )
    assert len(ring.undefined) == 0 and not np.isin(ring.vertices, res.vertices).any()
    # the inside rows are untouched by the ring, and the concatenation keeps the inside mask apart
    plain = core.surface_coordinates(V, F, corners)
    np.testing.assert_array_equal(plain.weights, res.weights)
    v, w, inside = res.with_ring()
    np.testing.assert_array_equal(v[inside], res.vertices)
    np.testing.assert_array_equal(w[~inside], ring.weights)


@pytest.mark.parametrize("planar", ["mean_value", "wachspress", "discrete_harmonic"])
def test_outer_ring_rows_are_coordinates_of_a_point_outside_its_gradient_polygon(planar):
    V, F, corners = _sphere_hexagon()
    ring = core.surface_coordinates(V, F, corners, planar=planar, outer_ring=True).ring
    assert len(ring.vertices) > 40
    np.testing.assert_allclose(ring.weights.sum(1), 1.0, atol=1e-12)  # partition of unity
    size = np.linalg.norm(ring.gradient, axis=2).max(1)
    com = np.linalg.norm(np.einsum("rn,rnk->rk", ring.weights, ring.gradient), axis=1)
    assert (com <= 1e-9 * size).all()  # centre of mass
    assert (np.abs(winding_number(ring.gradient)) < 1e-6).all()  # outside: winds 0 times
    assert (ring.weights.min(1) < 0).all()  # outside, some coordinate is negative


def test_maximum_entropy_has_no_outer_ring():
    # b >= 0 with sum_i b_i g_i = 0 is infeasible outside the gradient polygon's convex hull
    V, F, corners = _sphere_hexagon()
    res = core.surface_coordinates(V, F, corners, planar="maximum_entropy", outer_ring=True)
    assert len(res.ring.vertices) == 0
    assert set(res.ring.undefined.tolist()) == _outside_neighbours(F, res.vertices, corners)


@pytest.mark.parametrize("planar", ["mean_value", "wachspress"])
def test_outer_ring_has_linear_precision_on_the_plane(planar):
    # planar reproduction extends outside: sum_i b_i v_i = p for the ring too (a closed form), so the
    # decal of a square is the affine map of the plane across its sides
    n = 41
    V, F = shapes.grid(n, 2.0, jitter=0.3, seed=4)
    corners = [9 * n + 9, 9 * n + 31, 31 * n + 31, 31 * n + 9]
    res = core.surface_coordinates(V, F, corners, planar=planar, outer_ring=True)
    ring = res.ring
    assert len(ring.vertices) > 60
    np.testing.assert_allclose(ring.weights @ V[corners], V[ring.vertices], atol=1e-9)


def _side_crossings(V, F, res, uv):
    """For every side i: the UV interpolated in the input triangles at the points where the traced
    geodesic crosses the mesh's edges (the polyline's inner points), and whether the triangle
    holding each has UVs at all its corners."""
    out = []
    for s in res.sides:
        cp = core.closest_points(V, F, s[1:-1])
        assert cp.distance.max() < 1e-9
        q = np.einsum("kj,kjd->kd", cp.barycentric, uv[F[cp.face]])
        out.append(q)
    return out


def _distance_to_segment(P, a, b):
    d = b - a
    t = np.clip(((P - a) @ d) / (d @ d), 0.0, 1.0)
    return np.linalg.norm(P - (a + t[:, None] * d), axis=1)


@pytest.mark.parametrize(
    "case,planar",
    [
        ("sphere rectangle", "mean_value"),
        ("sphere hexagon", "mean_value"),
        ("sphere hexagon", "wachspress"),
        ("bent sheet rectangle", "mean_value"),
    ],
)
def test_decal_uv_at_every_side_crossing_lies_on_the_target_boundary(case, planar):
    """Inside every face crossing a side, the UV the renderer interpolates at the exact
    crossing point lies on the target polygon's side, within 1e-3 of the decal's size (1 in UV)."""
    V, F, corners = CASES[case]()
    res = core.surface_coordinates(V, F, corners, planar=planar, outer_ring=True)
    v, w, _ = res.with_ring()
    n = w.shape[1]
    uv = np.full((len(V), 2), np.nan)
    uv[v] = core.decal_uv(w)
    target = core.regular_polygon(n)
    worst = 0.0
    for i, q in enumerate(_side_crossings(V, F, res, uv)):
        assert len(q) >= 8
        assert np.isfinite(q).all(), f"side {i}: a face it crosses has a vertex without coordinates"
        dev = _distance_to_segment(q, target[i], target[(i + 1) % n])
        worst = max(worst, float(dev.max()))
    assert worst < 1e-3, worst
    # without the ring (the inside vertices only, the previous state) the crossings are not even defined
    uv_inside = np.full((len(V), 2), np.nan)
    uv_inside[res.vertices] = core.decal_uv(res.weights)
    assert any(np.isnan(q).any() for q in _side_crossings(V, F, res, uv_inside))


def test_with_ring_needs_the_ring():
    V, F, corners = _sphere_rectangle()
    with pytest.raises(core.SurfaceCoordsError, match="outer_ring=True"):
        core.surface_coordinates(V, F, corners).with_ring()


def test_two_outer_rings_have_linear_precision_on_the_plane():
    # the second ring is as exact as the first: its distances (and their one-rings') are certified
    n = 41
    V, F = shapes.grid(n, 2.0, jitter=0.3, seed=4)
    corners = [9 * n + 9, 9 * n + 31, 31 * n + 31, 31 * n + 9]
    one = core.surface_coordinates(V, F, corners, outer_ring=True).ring
    two = core.surface_coordinates(V, F, corners, outer_ring=2).ring
    assert (
        set(one.vertices.tolist()) < set(two.vertices.tolist()) and len(two.vertices) > len(one.vertices) + 60
    )
    np.testing.assert_allclose(two.weights @ V[corners], V[two.vertices], atol=1e-9)
    with pytest.raises(core.SurfaceCoordsError, match="ring_depth=2"):
        core.SurfacePolygon(V, F, corners).coordinates(outer_ring=2)


def test_two_outer_rings_cover_every_face_a_side_crosses_on_a_coarse_mesh(shared_mesh):
    # spot (2 to 5 edges across these decals): a side leaving a corner that lies on a face crosses
    # faces with no inside vertex and a vertex beyond the first ring, where the decal edge then
    # followed the mesh; with two rings every such face has coordinates at all its corners. The
    # faces crossed are found from the traced sides by a closest-point search on the input mesh
    from core.mesh.triangulation import triangulate

    V, faces = shared_mesh("spot.obj")
    V = np.asarray(V, float)
    F = triangulate(faces)[0]
    diag = np.linalg.norm(np.ptp(V, 0))
    rng = np.random.default_rng(1)  # scripts/decal_edge_sweep.py's first spot decals
    missed = {1: 0, 2: 0}
    for _ in range(3):
        p = core.closest_points(V, F, [V[rng.integers(len(V))]]).points()[0]
        corners = core.geodesic_polygon(V, F, p, width=0.06 * diag, height=0.04 * diag, rotation=0.3)
        pol = core.SurfacePolygon(V, F, corners, ring_depth=2)
        for depth in (1, 2):
            v, w, _ = pol.coordinates(outer_ring=depth).with_ring()
            np.testing.assert_allclose(w.sum(1), 1.0, atol=1e-12)
            has = np.zeros(len(V), bool)
            has[v] = True
            for s in pol.sides:
                cp = core.closest_points(V, F, s[1:-1])
                missed[depth] += int((~has[F[cp.face]].all(1)).sum())
    assert missed[1] > 0 and missed[2] == 0, missed


def test_outer_rings_are_certified_with_the_inside(monkeypatch):
    # what the certificate must hold exact: the inside and depth + 1 rings (the ring's own one-rings)
    import core.region.growth as region

    seen = []
    real = region.RegionGrowth.certify

    def spy(self, local, inside):
        seen.append(self.read_rings)
        return real(self, local, inside)

    monkeypatch.setattr(region.RegionGrowth, "certify", spy)
    V, F, corners = _sphere_hexagon()
    for depth in (1, 2, 3):
        seen.clear()
        core.SurfacePolygon(V, F, corners, ring_depth=depth)
        assert seen and set(seen) == {depth + 1}
