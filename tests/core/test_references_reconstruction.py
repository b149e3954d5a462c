"""Unique reconstruction (the Riemannian centre of mass) and correspondence refinement, checked at
points that are not mesh vertices, against answers the code under test does not produce: on a
plane the centre of mass of corners u_i with masses b_i is the affine combination sum_i b_i u_i; on
the unit sphere the weights come from the closed-form log map at the point."""

import numpy as np
import pytest
from conftest import vid
from references import cone, inside_polygon, sphere_log_map

import core
from core.mesh import shapes


def _sheet(kind):
    n = 41
    if kind == "jittered":
        V, F = shapes.grid(n, size=2.0, jitter=0.3, seed=3)
    else:
        # a grid sheared and stretched 3:1: the nearest vertex to a point is often not a vertex of
        # the triangle holding it, so the search must walk beyond the best vertex's one-ring
        V, F = shapes.grid(n, size=2.0, jitter=0.2, seed=8)
        V = V @ np.array([[3.0, 0.0, 0.0], [1.2, 1.0, 0.0], [0.0, 0.0, 1.0]])
    corners = [vid(n, 5, 6), vid(n, 8, 33), vid(n, 30, 36), vid(n, 36, 12), vid(n, 20, 4)]
    return V, F, corners


def _points_inside(P, k, seed):
    rng = np.random.default_rng(seed)
    lo, hi = P.min(0), P.max(0)
    x = lo + (hi - lo) * rng.uniform(0, 1, (20 * k, 2))
    return x[inside_polygon(P, x)][:k]


@pytest.mark.parametrize("sheet", ["jittered", "sheared"])
@pytest.mark.parametrize("tangent,exact", [("project", False), ("flatten", False), ("project", True)])
def test_reconstruction_at_non_vertex_points_on_the_plane(sheet, tangent, exact):
    """500 random points (not vertices) inside a pentagon on a flat sheet: their planar mean value
    weights reconstruct them. On a plane exp_x^{-1}(u_i) = u_i - x is linear in x, so the linearly
    interpolated field is exact and its zero is the point up to rounding (1e-9 of the size; ~1e-14
    is seen)."""
    V, F, corners = _sheet(sheet)
    P = V[corners, :2]
    x = _points_inside(P, 500, seed=1)
    assert len(x) == 500
    w = core.mean_value(P[None] - x[:, None])
    pol = core.SurfacePolygon(V, F, corners, tangent=tangent, exact=exact)
    pts = pol.center_of_mass(w)
    err = np.linalg.norm(pts.xyz[:, :2] - x, axis=1)
    assert err.max() < 1e-9, f"{(err > 1e-9).sum()} of 500 points off, up to {err.max():.3g}"
    assert pts.bracketed.all() and pts.inside.all()
    np.testing.assert_allclose(pts.xyz[:, 2], 0.0, atol=1e-15)
    np.testing.assert_allclose(np.einsum("rk,rkd->rd", pts.barycentric, V[F[pts.face]]), pts.xyz, atol=1e-12)


@pytest.fixture(scope="module")
def sphere():
    return shapes.icosphere(5)  # 10,242 vertices, edge ~0.035


def _sphere_pentagon(V, polar=0.5):
    a = 2 * np.pi * np.arange(5) / 5
    pts = np.stack([np.sin(polar) * np.cos(a), np.sin(polar) * np.sin(a), np.full(5, np.cos(polar))], 1)
    return [int(np.argmin(((V - p) ** 2).sum(1))) for p in pts]


def test_reconstruction_at_non_vertex_points_on_the_sphere(sphere):
    """Random points of the unit sphere inside a geodesic pentagon, with mean value weights of
    their closed-form gradient polygons: the centre of mass is the point itself. What remains is
    the mesh's: the icosphere's chords sit up to h^2/8 ~ 1.5e-4 inside the sphere and its
    distances and first segments differ from the sphere's by O(h^2); measured 6e-3 of the edge
    at the median, 2e-2 at most."""
    V, F = sphere
    corners = _sphere_pentagon(V)
    C = V[corners]
    rng = np.random.default_rng(2)
    # points of the spherical cap, kept when the closed-form gradient polygon winds around them
    z = rng.uniform(np.cos(0.5), 1.0, 20000)
    t = rng.uniform(0, 2 * np.pi, 20000)
    p = np.stack([np.sqrt(1 - z**2) * np.cos(t), np.sqrt(1 - z**2) * np.sin(t), z], 1)
    g = sphere_log_map(p, C)
    wn = core.inside.winding.winding_number(g)
    p, g = p[np.abs(wn) > 0.5], g[np.abs(wn) > 0.5]  # ~15,000 points
    w = core.mean_value(g)
    pts = core.SurfacePolygon(V, F, corners).center_of_mass(w)
    h = np.median(np.linalg.norm(V[F[:, 1]] - V[F[:, 0]], axis=1))
    err = np.linalg.norm(pts.xyz / np.linalg.norm(pts.xyz, axis=1)[:, None] - p, axis=1) / h
    # every zero is bracketed; about 1 in 2,500 walks ends in a cycle between triangles whose
    # planes disagree on the field's zero near their shared edge (accepted: 0.008 h there)
    assert pts.bracketed.all() and pts.inside.all()
    assert np.median(err) < 1e-2 and err.max() < 4e-2, (np.median(err), err.max())


@pytest.mark.parametrize("tangent", core.TANGENT_MODES)
@pytest.mark.parametrize("exact", [False, True])
def test_reconstruction_uses_the_settings_the_weights_came_from(tangent, exact):
    """core.center_of_mass with the weights' own settings (same arguments, or the result object)
    gives back the vertices the weights were computed at: the residual there is zero in that mode
    only (the other modes differ by up to ~2 edges on a cone). 1e-9 of the size: rounding of the
    2 x 2 solve at a vertex whose own field vanishes."""
    V, F = _cone(n_rings=24, n_around=48)
    # a pentagon on the cone's side: one around the apex (total angle pi) is not injective, its
    # corners' cut loci cross it (refused: the vertices near the apex see the corners out of turn)
    corners = [int(x) for x in _cone_corners(V, 24, 48, [8, 8, 14, 20, 20], [0, 12, 16, 12, 0])]
    res = core.surface_coordinates(V, F, corners, tangent=tangent, exact=exact)
    rows = np.random.default_rng(0).choice(len(res.vertices), 60, replace=False)
    by_args = core.center_of_mass(V, F, corners, res.weights[rows], tangent=tangent, exact=exact)
    np.testing.assert_allclose(by_args, V[res.vertices[rows]], atol=1e-9)
    by_result = core.center_of_mass(V, F, corners, res)
    np.testing.assert_allclose(by_result, V[res.vertices], atol=1e-9)
    other = "flatten" if tangent == "project" else "project"
    with pytest.raises(ValueError, match="contradicts"):
        core.center_of_mass(V, F, corners, res, tangent=other)
    with pytest.raises(ValueError, match="contradicts"):
        core.center_of_mass(V, F, corners, res, exact=not exact)


def _cone(n_rings, n_around):
    return cone(n_rings, n_around)[:2]


def _cone_corners(V, n_rings, n_around, rings, around):
    """Vertices (ring k, azimuth step j) of :func:`references.cone`."""
    return 1 + (np.asarray(rings) - 1) * n_around + np.asarray(around) % n_around


# --------------------------------------------------------------------------- correspondence
def _pinned_sheet(seed, corners_xy, n=41, jitter=0.3):
    """A jittered sheet whose vertices nearest to ``corners_xy`` sit exactly there."""
    V, F = shapes.grid(n, size=2.0, jitter=jitter, seed=seed)
    c = [int(np.argmin(((V[:, :2] - q) ** 2).sum(1))) for q in corners_xy]
    V[c, :2] = corners_xy
    return V, F, c


def test_correspondence_maps_to_the_affine_image_and_reports_points_outside():
    """Flat square -> flat concave quad, remeshed. On a plane the centre of mass is sum_i b_i u_i,
    so every source vertex has a closed-form image; near the concave corner these images leave the
    target polygon (into its notch). They must come back at their exact place, marked outside, and
    the others exact and inside: the search brackets the zero across triangles and beyond the
    polygon (a margin of rings around it), instead of clamping onto the best vertex."""
    src_xy = np.array([[-0.6, -0.6], [0.6, -0.6], [0.6, 0.6], [-0.6, 0.6]])
    dst_xy = np.array([[-0.6, -0.6], [0.6, -0.6], [-0.3, -0.3], [-0.6, 0.6]])  # corner 2 pushed in (a dart)
    Vs, Fs, cs = _pinned_sheet(4, src_xy)
    Vt, Ft, ct = _pinned_sheet(5, dst_xy)
    m = core.correspond(Vs, Fs, cs, Vt, Ft, ct)
    expect = m.weights @ dst_xy
    out = ~inside_polygon(dst_xy, expect)
    # on the polygon's sides the planar test is ambiguous: keep the points clearly on one side
    clear = _distance_to_polygon(dst_xy, expect) > 1e-6
    assert out[clear].sum() >= 10, "the test needs source points mapping into the notch"
    err = np.linalg.norm(m.target_points[:, :2] - expect, axis=1)
    assert err.max() < 1e-9, f"{(err > 1e-9).sum()} points off, up to {err.max():.3g}"
    np.testing.assert_array_equal(m.target_inside[clear], ~out[clear])


def _distance_to_polygon(P, x):
    d = np.full(len(x), np.inf)
    for i in range(len(P)):
        a, b = P[i], P[(i + 1) % len(P)]
        t = np.clip(((x - a) @ (b - a)) / ((b - a) @ (b - a)), 0, 1)
        d = np.minimum(d, np.linalg.norm(a + t[:, None] * (b - a) - x, axis=1))
    return d


def test_correspondence_recovers_a_bend_between_different_meshings():
    """A flat jittered sheet -> another jittered meshing of it rolled onto a cylinder (isometric up
    to the meshes' chords). Every source vertex maps to the image of its own position, within
    what the fast exp^{-1} estimate achieves (measured 0.018 of an edge at most, 0.006 at the median), and
    inside."""
    xy = np.array([[-0.5, -0.45], [0.55, -0.5], [0.5, 0.5], [-0.1, 0.6], [-0.55, 0.2]])
    Vs, Fs, cs = _pinned_sheet(6, xy)
    Vt, Ft, ct = _pinned_sheet(7, xy)
    R = 0.7
    m = core.correspond(Vs, Fs, cs, shapes.roll_onto_cylinder(Vt, R), Ft, ct)
    image = shapes.roll_onto_cylinder(Vs[m.source_vertices], R)
    h = 2.0 / 40
    err = np.linalg.norm(m.target_points - image, axis=1) / h
    assert len(err) > 300
    assert err.max() < 0.05, err.max()
    assert m.target_inside.all()


def test_reconstruction_in_chunks_is_the_same():
    """The solver works through many points in chunks (bounded memory): any chunking gives the
    same points."""
    V, F, corners = _sheet("sheared")
    P = V[corners, :2]
    w = core.mean_value(P[None] - _points_inside(P, 300, seed=5)[:, None])
    pol = core.SurfacePolygon(V, F, corners)
    com = pol.center_of_mass_solver()
    a = com.solve(w)  # both in the region's own indices
    b = com.solve(w, chunk=37)
    for k in ("face", "barycentric", "xyz", "vertex", "residual", "bracketed", "inside"):
        np.testing.assert_array_equal(getattr(b, k), getattr(a, k))
