"""Gradient polygons, distances, sides and the shooter against closed forms on surfaces where chords
are not geodesics: a tube and a cone (intrinsically flat meshes, so their developments give the
mesh's own exact answer, and the smooth surfaces' log maps give the limit), and the unit sphere.

Comparisons are frame-free: the lengths |g_i| and the signed angles from g_i to g_j, with the
orientation of the outward normal (the code's tangent frames follow the faces' orientation, and
every mesh here is checked to be outward-oriented).
"""

import numpy as np
import pytest
from references import (
    cone,
    cone_log_map,
    cylinder_helix,
    cylinder_log_map,
    development_log_map,
    lengths_and_angles,
    outward_oriented,
    polar_development_log_map,
    sphere_log_map,
    triangle_area_ratios,
    tube,
)

import core
from core.exp_map.shooter import Shooter
from core.mesh import shapes
from core.mesh.tables import CornerTable


def _errors(g, ref, min_length=1e-6, per_row=False):
    """(max |length error| relative to the largest length, max |signed angle error| in radians)
    over pairs of non-zero vectors; per_row: the angle errors (r,) of each polygon."""
    l1, a1 = lengths_and_angles(g)
    l2, a2 = lengths_and_angles(ref)
    ok = (l2[..., :, None] > min_length) & (l2[..., None, :] > min_length)
    da = np.where(ok, np.abs(np.angle(np.exp(1j * (a1 - a2)))), 0.0)
    dl = float(np.abs(l1 - l2).max() / l2.max())
    return (dl, da.reshape(len(da), -1).max(1)) if per_row else (dl, float(da.max()))


MODES = [("project", False), ("flatten", False), ("project", True), ("flatten", True)]


# --------------------------------------------------------------------------- tube (cylinder)
N_AROUND = 96


@pytest.fixture(scope="module")
def tube_polygon():
    """A pentagon spanning 120 degrees of a unit tube: the chord to a corner 60 degrees away is
    0.05 shorter than the geodesic and points 0.5 rad off its direction."""
    V, F, th, y, dev, period = tube(N_AROUND, 41)
    assert outward_oriented(V, F, np.c_[V[:, 0], 0 * V[:, 1], V[:, 2]][F[:, 0]])
    tv = lambda j, k: k * N_AROUND + j % N_AROUND  # noqa: E731
    corners = [tv(-16, 12), tv(16, 10), tv(18, 28), tv(0, 33), tv(-16, 26)]
    return V, F, th, y, dev, period, corners


@pytest.mark.parametrize("tangent,exact", MODES)
def test_gradient_polygons_on_a_tube_match_its_development(tube_polygon, tangent, exact):
    """The tube's rectangles make it intrinsically flat: exp_p^{-1}(v) is the straight segment of
    the development. Lengths are exact geodesic distances (1e-12). Directions: flattening is an
    isometry of the flat one-ring, so exact (5e-14 measured, 1e-11 asked); projecting onto the
    tangent plane shrinks the across-rulings part of a direction by cos(pi / 96) at most, so
    directions turn by up to 5.4e-4 rad (measured): 1e-3 asked. (Lengths relative to the largest.)"""
    V, F, th, y, dev, period, corners = tube_polygon
    res = core.surface_coordinates(V, F, corners, tangent=tangent, exact=exact)
    assert len(res.vertices) > 500
    ref = development_log_map(dev[res.vertices], dev[corners], period)
    dl, da = _errors(res.gradient, ref)
    assert dl < 1e-12
    assert da < (1e-11 if tangent == "flatten" else 1e-3), da
    np.testing.assert_allclose(res.distances, np.linalg.norm(ref, axis=-1), rtol=0, atol=1e-12)
    # the centre of mass property against the closed-form gradient polygon (not the code's own,
    # for which it holds by construction): |sum_i b_i g_i| relative to the polygon's size
    resid = np.linalg.norm(np.einsum("rn,rnk->rk", res.weights, ref), axis=1) / np.abs(ref).max()
    # (measured: flatten 3e-15; project 3.5e-5, from its direction error)
    assert resid.max() < (1e-11 if tangent == "flatten" else 1e-4), resid.max()


@pytest.mark.parametrize("tangent", core.TANGENT_MODES)
def test_gradient_polygons_on_a_tube_match_the_cylinders_log_map(tube_polygon, tangent):
    """Against the smooth cylinder (closed form): the mesh's chords are shorter than its arcs by
    1 - sin(x)/x = 1.8e-4 (x = pi / 96), so lengths agree to 1.8e-4 of the largest distance
    (1.6e-4 measured, 2.5e-4 asked) and directions to 2e-4 (flatten) / 7e-4 (project) rad measured."""
    V, F, th, y, dev, period, corners = tube_polygon
    res = core.surface_coordinates(V, F, corners, tangent=tangent)
    ref = cylinder_log_map(th[res.vertices], y[res.vertices], th[corners], y[corners], 1.0)
    dl, da = _errors(res.gradient, ref)
    assert dl < 2.5e-4, dl
    assert da < (5e-4 if tangent == "flatten" else 1.5e-3), da


def _tube_development_of(points, n_around, radius=1.0):
    """Development coordinates (k, 2) of points on the tube's faces (each on one chord plane)."""
    step = 2 * np.pi / n_around
    th = np.mod(np.arctan2(points[:, 0], points[:, 2]), 2 * np.pi)
    j = np.floor(th / step + 1e-12).astype(int) % n_around
    a = np.stack([radius * np.sin(j * step), radius * np.cos(j * step)], 1)
    b = np.stack([radius * np.sin((j + 1) * step), radius * np.cos((j + 1) * step)], 1)
    q = np.stack([points[:, 0], points[:, 2]], 1)
    t = ((q - a) * (b - a)).sum(1) / ((b - a) ** 2).sum(1)
    chord = 2 * radius * np.sin(np.pi / n_around)
    return np.stack([chord * (j + t), points[:, 1]], 1)


def test_shooter_follows_helices_on_a_tube():
    """Straightest geodesics shot from a vertex, up to 1.5 turns around the tube: their endpoints
    are the straight lines of the development (exact for this mesh: 1e-10 asked), and the smooth
    cylinder's helices to 1.8e-4 x length (the chord/arc ratio) plus the faces' sagitta
    R (1 - cos(pi / 96)) = 5.4e-4 (an endpoint inside a face lies that far inside the cylinder)."""
    V, F, th, y, dev, period = tube(N_AROUND, 61, half_length=3.0)
    ct = CornerTable(V, F)
    p = 30 * N_AROUND + 7
    cs = ct.by_vertex[ct.vertex_start[p] : ct.vertex_start[p + 1]]
    rng = np.random.default_rng(0)
    c = np.repeat(cs, 12)
    phi = rng.uniform(0.05, 0.95, len(c)) * ct.angle[c]
    L = rng.uniform(0.5, 9.0, len(c))
    end, ok, _, _ = Shooter(V, F).shoot(c, phi, L, ct)
    lost = ~ok
    # the start direction in the development: the corner's triangle develops isometrically
    d3 = np.cos(phi)[:, None] * ct.e1[c] + np.sin(phi)[:, None] * ct.e2[c]
    ea, eb = V[ct.a[c]] - V[p], V[ct.b[c]] - V[p]
    G = np.stack(
        [np.einsum("kd,kd->k", ea, ea), np.einsum("kd,kd->k", ea, eb), np.einsum("kd,kd->k", eb, eb)], 1
    )
    ra, rb = np.einsum("kd,kd->k", d3, ea), np.einsum("kd,kd->k", d3, eb)
    det = G[:, 0] * G[:, 2] - G[:, 1] ** 2
    al, be = (ra * G[:, 2] - rb * G[:, 1]) / det, (rb * G[:, 0] - ra * G[:, 1]) / det
    da = development_log_map(dev[[p]], dev[ct.a[c]], period)[0]
    db = development_log_map(dev[[p]], dev[ct.b[c]], period)[0]
    ddev = al[:, None] * da + be[:, None] * db
    ddev /= np.linalg.norm(ddev, axis=1)[:, None]
    want = dev[p] + L[:, None] * ddev
    # rays that reach an end of the tube stop there (ok False): exactly those whose line leaves it
    leaves = np.abs(want[:, 1]) > 3.0
    np.testing.assert_array_equal(lost, leaves)
    assert (~leaves).sum() >= 20
    end, L, ddev, want = end[~leaves], L[~leaves], ddev[~leaves], want[~leaves]
    got = _tube_development_of(end, N_AROUND)
    off = got - want
    off[:, 0] = np.mod(off[:, 0] + period / 2, period) - period / 2
    assert np.abs(off).max() < 1e-10, np.abs(off).max()
    assert (L * np.abs(ddev[:, 0]) > 2 * np.pi).any()  # some wind more than once around
    beta = np.arctan2(ddev[:, 1], ddev[:, 0])
    helix = cylinder_helix(th[p], y[p], beta, L, 1.0)
    err = np.linalg.norm(end - helix, axis=1)
    sagitta = 1 - np.cos(np.pi / N_AROUND)
    assert (err < 2e-4 * L + sagitta).all(), ((err - sagitta) / L).max()


def test_sides_on_a_tube_are_its_geodesics(tube_polygon):
    """Side i runs from corner i to corner i+1 along the straight segment of the development
    (exact for this mesh), with the closed-form length: a chord or a wrong pair of corners fails."""
    V, F, th, y, dev, period, corners = tube_polygon
    pol = core.SurfacePolygon(V, F, corners)
    n = len(corners)
    assert len(pol.sides) == n
    for i, s in enumerate(pol.sides):
        a, b = corners[i], corners[(i + 1) % n]
        np.testing.assert_allclose(s[0], V[a], atol=1e-12)
        np.testing.assert_allclose(s[-1], V[b], atol=1e-12)
        seg = development_log_map(dev[[a]], dev[[b]], period)[0, 0]
        q = development_log_map(dev[[a]], _tube_development_of(s, N_AROUND), period)[0]
        t = q @ seg / (seg @ seg)
        assert np.all(np.diff(t) >= -1e-12) and abs(t[0]) < 1e-12 and abs(t[-1] - 1) < 1e-12
        np.testing.assert_allclose(q, t[:, None] * seg[None], atol=1e-10)
        np.testing.assert_allclose(
            np.linalg.norm(np.diff(s, axis=0), axis=1).sum(), np.linalg.norm(seg), rtol=1e-12
        )


# --------------------------------------------------------------------------- cone
HALF_ANGLE = np.arcsin(0.85)  # development angle 0.85 * 2 pi: the apex's angle defect is 0.3 pi
N_RINGS, N_CONE = 24, 48


@pytest.fixture(scope="module")
def cone_polygon():
    V, F, s, phi, beta = cone(N_RINGS, N_CONE, half_angle=HALF_ANGLE)
    outward = np.c_[
        np.cos(phi) * np.cos(HALF_ANGLE),
        np.sin(phi) * np.cos(HALF_ANGLE),
        -np.full(len(phi), np.sin(HALF_ANGLE)),
    ]
    assert outward_oriented(V, F, outward[F[:, 1]])
    corners = [int(c) for c in 1 + 15 * N_CONE + (np.arange(5) * N_CONE) // 5]  # ring 16, around the apex
    return V, F, s, phi, beta, corners


def _unambiguous(s, psi, corners, full, h):
    """Vertices whose shortest geodesic to every corner beats the one around the apex's other side
    by 2 edges: near a corner's cut locus (the ray beyond the apex) the two are nearly equal and
    the distance field mixes them, so there is no single closed form to compare with."""
    d = np.mod(psi[corners][None] - psi[:, None] + full / 2, full) - full / 2
    sc = s[corners][None]
    sp = s[:, None]
    L1 = np.sqrt(sp**2 + sc**2 - 2 * sp * sc * np.cos(d))
    L2 = np.sqrt(sp**2 + sc**2 - 2 * sp * sc * np.cos(full - np.abs(d)))
    return (L2 - L1).min(1) > 2 * h


@pytest.mark.parametrize("tangent,exact", MODES)
def test_gradient_polygons_on_a_cone_match_its_development(cone_polygon, tangent, exact):
    """Away from the apex the cone's trapezoids are flat: exp^{-1} is the development's straight
    segment. Tolerances as on the tube (flatten 4e-14 measured, project 6e-4 rad measured), and
    against the smooth cone 1.2e-4 in length and 7e-4 rad measured."""
    V, F, s, phi, beta, corners = cone_polygon
    res = core.surface_coordinates(V, F, corners, tangent=tangent, exact=exact)
    P = res.vertices
    J = np.r_[0, np.tile(np.arange(N_CONE), N_RINGS)]
    psi = J * beta
    keep = (P != 0) & _unambiguous(s[P], psi[P], np.searchsorted(P, corners), N_CONE * beta, 1 / N_RINGS)
    assert keep.sum() > 100
    ref = polar_development_log_map(s[P], psi[P], s[corners], psi[corners], N_CONE * beta)
    dl, da = _errors(res.gradient[keep], ref[keep])
    assert dl < 1e-12
    assert da < (1e-11 if tangent == "flatten" else 1e-3), da
    smooth = cone_log_map(s[P], phi[P], s[corners], phi[corners], HALF_ANGLE)
    dl, da = _errors(res.gradient[keep], smooth[keep])
    assert dl < 2e-4 and da < 1.5e-3, (dl, da)


@pytest.mark.parametrize("tangent", core.TANGENT_MODES)
def test_apex_gradient_polygon_closes_around_the_origin(cone_polygon, tangent):
    """At the apex the one-ring's angles sum to 0.85 x 2 pi. Welch–Witkin flattening scales them to
    2 pi, so the generator to corner i leaves at the corner's azimuth: the gradient polygon is
    s_i (cos phi_i, -sin phi_i) up to a rotation (projecting along the axis gives the same).
    Without the scaling the angles between corners would shrink by 0.85. Exact up to rounding."""
    V, F, s, phi, beta, corners = cone_polygon
    res = core.surface_coordinates(V, F, corners, tangent=tangent)
    row = int(np.flatnonzero(res.vertices == 0)[0])
    ref = np.stack([s[corners] * np.cos(phi[corners]), -s[corners] * np.sin(phi[corners])], -1)
    dl, da = _errors(res.gradient[row][None], ref[None])
    assert dl < 1e-12 and da < 1e-11, (dl, da)
    assert abs(core.inside.winding.winding_number(res.gradient[row][None])[0]) == pytest.approx(
        1.0, abs=1e-12
    )


# --------------------------------------------------------------------------- sphere
@pytest.fixture(scope="module")
def sphere_polygon():
    V, F = shapes.icosphere(5)  # 10,242 vertices, edge 0.035
    assert outward_oriented(V, F, V[F[:, 0]])
    a = 2 * np.pi * np.arange(5) / 5
    pts = np.stack([np.sin(0.5) * np.cos(a), np.sin(0.5) * np.sin(a), np.full(5, np.cos(0.5))], 1)
    return V, F, [int(np.argmin(((V - p) ** 2).sum(1))) for p in pts]


@pytest.mark.parametrize("tangent,exact", MODES[:3])
def test_gradient_polygons_on_the_sphere_match_the_closed_form(sphere_polygon, tangent, exact):
    """The icosphere's geodesic distances are the sphere's to 1.5e-4 (its chords lie inside the
    sphere): lengths to 2e-4 of the largest asked (1.6e-4 measured). Directions: the icosphere's
    exact polyhedral geodesics leave a vertex up to 0.011 rad off the sphere's great circles
    (4.4e-3 at the median; shooting them exactly: 1.8e-3 median, 7e-3 at most)."""
    V, F, corners = sphere_polygon
    res = core.surface_coordinates(V, F, corners, tangent=tangent, exact=exact)
    ref = sphere_log_map(V[res.vertices], V[corners])
    dl, da = _errors(res.gradient, ref, per_row=True)
    assert dl < 2e-4, dl
    assert da.max() < (0.01 if exact else 0.015), da.max()
    assert np.median(da) < (2.5e-3 if exact else 6e-3), np.median(da)
    resid = np.linalg.norm(np.einsum("rn,rnk->rk", res.weights, ref), axis=1) / np.abs(ref).max()
    # the centre of mass property with the closed-form gradient polygon: 8e-4 measured
    assert resid.max() < 1.5e-3, resid.max()


def test_surface_triangle_coordinates_are_area_ratios(sphere_polygon):
    """Uniqueness on triangles: every kind gives the area ratios of the gradient triangle (1e-12),
    and those of the closed-form gradient triangle to what the mesh's exp^{-1} achieves (1.4e-3
    measured, 2e-3 asked)."""
    V, F, _ = sphere_polygon
    a = 2 * np.pi * np.arange(3) / 3
    pts = np.stack([np.sin(0.45) * np.cos(a), np.sin(0.45) * np.sin(a), np.full(3, np.cos(0.45))], 1)
    corners = [int(np.argmin(((V - p) ** 2).sum(1))) for p in pts]
    pol = core.SurfacePolygon(V, F, corners)
    ref = triangle_area_ratios(pol.coordinates().gradient)
    closed = triangle_area_ratios(sphere_log_map(V[pol.inside], V[corners]))
    for kind in core.PLANAR_KINDS:
        w = pol.coordinates(kind).weights
        np.testing.assert_allclose(w, ref, rtol=0, atol=1e-12)
        assert np.abs(w - closed).max() < 2e-3


# --------------------------------------------------------------------------- smoothness
def _fine_rolled_sheet(nx=21, ny=121, width=1.2, height=1.0, radius=0.6):
    """A sheet meshed finely along y (h = height / (ny - 1)), rolled onto a cylinder about y."""
    x, y = np.linspace(-width / 2, width / 2, nx), np.linspace(-height / 2, height / 2, ny)
    X, Y = np.meshgrid(x, y)
    V = np.c_[X.ravel(), Y.ravel(), np.zeros(X.size)]
    idx = np.arange(nx * ny).reshape(ny, nx)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    return shapes.roll_onto_cylinder(V, radius), np.r_[np.c_[a, b, c], np.c_[a, c, d]].astype(np.int64)


@pytest.mark.parametrize("kind", core.PLANAR_KINDS)
@pytest.mark.parametrize("tangent", core.TANGENT_MODES)
def test_coordinates_are_smooth_along_a_fine_line_of_surface_points(tangent, kind):
    """Along a line of 81 vertices (spacing h = 1/120) through a hexagon on a rolled sheet, every
    coordinate has second differences O(h^2) (measured 2.8 h^2 for mean value, 6.8 h^2 for
    discrete harmonic, whose weights vary most; first differences 0.9 h): the exp^{-1} estimate, the inside
    test and the planar kind add no kink (second
    differences of the slope jump times h, i.e. 120 h^2 per unit of slope) nor jump (O(1))."""
    V, F = _fine_rolled_sheet()
    nx = 21
    vid = lambda i, j: i * nx + j  # noqa: E731
    corners = [vid(12, 4), vid(12, 17), vid(60, 18), vid(108, 17), vid(108, 4), vid(60, 2)]
    pol = _smooth_polygon(tangent, V, F, tuple(corners))
    res = pol.coordinates(kind)
    line = np.array([vid(k, 11) for k in range(20, 101)])
    rows = np.searchsorted(res.vertices, line)
    assert (res.vertices[rows] == line).all()
    w = res.weights[rows]
    h = 1.0 / 120
    d2 = np.abs(w[2:] - 2 * w[1:-1] + w[:-2])
    assert d2.max() < (12 if kind == "discrete_harmonic" else 5) * h**2, d2.max() / h**2


_SMOOTH = {}


def _smooth_polygon(tangent, V, F, corners):
    if tangent not in _SMOOTH:
        _SMOOTH[tangent] = core.SurfacePolygon(V, F, list(corners), tangent=tangent)
    return _SMOOTH[tangent]
