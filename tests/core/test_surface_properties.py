"""The properties the paper proves (Rustamov 2010, section 5), one test each, on procedural
surfaces (plane, sphere, hyperboloid, saddle, peaks, cylinder) and real meshes."""

import numpy as np
import pytest
from conftest import vid

import core
from core.mesh import shapes
from core.weights.planar import PLANAR_KINDS, planar_coordinates


@pytest.fixture(scope="module")
def flat():
    n = 41
    V, F = shapes.grid(n, size=2.0, jitter=0.3, seed=3)
    corners = [vid(n, 5, 6), vid(n, 8, 33), vid(n, 30, 36), vid(n, 36, 12), vid(n, 20, 4)]
    return V, F, corners


@pytest.fixture(scope="module")
def sphere():
    V, F = shapes.icosphere(5)  # 10,242 vertices
    return V, F


def _ngon_on_sphere(V, n=5, polar=0.5):
    a = 2 * np.pi * np.arange(n) / n
    pts = np.stack([np.sin(polar) * np.cos(a), np.sin(polar) * np.sin(a), np.full(n, np.cos(polar))], 1)
    return [int(np.argmin(((V - p) ** 2).sum(1))) for p in pts]


def _sphere_log(P, C):
    """Closed-form exp_p^{-1}(c) on the unit sphere, expressed in an arbitrary tangent frame."""
    cos = np.clip(np.einsum("rk,nk->rn", P, C), -1, 1)
    w = C[None] - cos[..., None] * P[:, None]
    ln = np.linalg.norm(w, axis=-1)
    g3 = np.where(ln[..., None] > 0, w / np.where(ln > 0, ln, 1)[..., None], 0) * np.arccos(cos)[..., None]
    u = np.cross(P, [0.3, 0.5, 0.7])
    u /= np.linalg.norm(u, axis=1)[:, None]
    v = np.cross(P, u)
    return np.stack([(g3 * u[:, None]).sum(-1), (g3 * v[:, None]).sum(-1)], -1)


# --------------------------------------------------------------------------- defining properties
@pytest.mark.parametrize("kind", PLANAR_KINDS)
def test_lagrange(flat, kind):
    V, F, corners = flat
    res = core.surface_coordinates(V, F, corners, planar=kind)
    rows = {int(v): k for k, v in enumerate(res.vertices)}
    for j, c in enumerate(corners):
        np.testing.assert_array_equal(res.weights[rows[c]], np.eye(len(corners))[j])


@pytest.mark.parametrize("surface", ["sphere", "hyperboloid", "saddle", "peaks"])
@pytest.mark.parametrize("kind", PLANAR_KINDS)
def test_partition_of_unity_and_center_of_mass_property(surface, kind, sphere):
    if surface == "sphere":
        V, F = sphere
        corners = _ngon_on_sphere(V)
    else:
        V, F = shapes.height_field(surface, n=61)
        corners = core.geodesic_polygon(V, F, int(np.argmin((V[:, :2] ** 2).sum(1))), 0.6, 6, snap=True)
    res = core.surface_coordinates(V, F, corners, planar=kind)
    assert len(res.vertices) > 50
    assert np.isfinite(res.weights).all()
    np.testing.assert_allclose(res.weights.sum(1), 1.0, atol=1e-12)
    # centre of mass: sum_i b_i exp_p^{-1}(v_i) = 0 (in units of the polygon's size)
    resid = np.einsum("rn,rnk->rk", res.weights, res.gradient)
    scale = np.abs(res.gradient).max()
    assert np.abs(resid).max() < 1e-9 * scale


# --------------------------------------------------------------------------- inherited properties
@pytest.mark.parametrize("kind", PLANAR_KINDS)
@pytest.mark.parametrize("tangent", core.TANGENT_MODES)
def test_planar_reproduction(flat, kind, tangent):
    V, F, corners = flat
    res = core.surface_coordinates(V, F, corners, planar=kind, tangent=tangent)
    ref = planar_coordinates(V[corners, :2][None] - V[res.vertices, None, :2], kind)
    tol = 1e-9 * np.maximum(1.0, np.abs(ref).max(1, keepdims=True))  # discrete harmonic can be large
    assert (np.abs(res.weights - ref) <= tol).all()


def test_planar_reproduction_inside_set_is_the_planar_one(flat):
    V, F, corners = flat
    res = core.surface_coordinates(V, F, corners)
    P = V[corners, :2]
    from test_planar_coordinates import _inside

    strict = _inside(P, V[:, :2])
    assert set(np.flatnonzero(strict)) <= set(res.vertices.tolist())
    extra = set(res.vertices.tolist()) - set(np.flatnonzero(strict))
    assert extra <= set(corners) | set(np.flatnonzero(_on_polygon(P, V[:, :2])))


def _on_polygon(P, x, tol=1e-9):
    out = np.zeros(len(x), dtype=bool)
    for i in range(len(P)):
        a, b = P[i], P[(i + 1) % len(P)]
        t = np.clip(((x - a) @ (b - a)) / ((b - a) @ (b - a)), 0, 1)
        out |= np.linalg.norm(a + t[:, None] * (b - a) - x, axis=1) < tol
    return out


def test_uniqueness_on_triangles(sphere):
    V, F = sphere
    corners = _ngon_on_sphere(V, 3, 0.45)
    ref = core.surface_coordinates(V, F, corners, planar="mean_value").weights
    for kind in PLANAR_KINDS:
        np.testing.assert_allclose(
            core.surface_coordinates(V, F, corners, planar=kind).weights, ref, atol=1e-9
        )


@pytest.mark.parametrize("radius", [None, 1.5])
def test_edge_linearity(radius):
    """Sides along grid lines (straight on the plane, rulings on the cylinder) pass through
    vertices: there b_k = 0 for k not i, j and b_i = 1 - d(p, v_i) / d(v_i, v_j)."""
    n = 41
    V, F = shapes.grid(n, size=2.0)
    if radius:
        V = shapes.roll_onto_cylinder(V, radius)
    corners = [vid(n, 5, 10), vid(n, 5, 30), vid(n, 35, 30), vid(n, 35, 10)]
    res = core.surface_coordinates(V, F, corners)
    rows = {int(v): k for k, v in enumerate(res.vertices)}
    side = [vid(n, i, 10) for i in range(6, 35)]  # corner 3 -> corner 0, a ruling
    for v in side:
        b = res.weights[rows[v]]
        d3, d0 = res.distances[rows[v], 3], res.distances[rows[v], 0]
        L = d3 + d0
        # on a side the gradient polygon passes through the origin: the planar hat functions,
        # exact up to rounding (1e-15 measured)
        np.testing.assert_allclose(b[[1, 2]], 0, atol=1e-12)
        np.testing.assert_allclose(b[3], 1 - d3 / L, atol=1e-12)
        np.testing.assert_allclose(b[0], 1 - d0 / L, atol=1e-12)


@pytest.mark.parametrize("scale", [1e-3, 37.0])
def test_similarity_invariance(sphere, scale):
    V, F = sphere
    corners = _ngon_on_sphere(V)
    a = core.surface_coordinates(V, F, corners)
    rot = np.linalg.qr(np.random.default_rng(0).normal(size=(3, 3)))[0]
    b = core.surface_coordinates(scale * V @ rot.T + 5.0, F, corners)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    # only rounding differs: at scale 1e-3 about an offset of 5 the coordinates keep ~13 digits of
    # the sphere's features (1.7e-12 measured)
    np.testing.assert_allclose(a.weights, b.weights, atol=1e-11)


@pytest.mark.parametrize("tangent", core.TANGENT_MODES)
def test_isometry_invariance(tangent):
    """A flat sheet and the same sheet rolled onto a cylinder (same connectivity)."""
    n = 61
    V, F = shapes.grid(n, size=2.0, jitter=0.25, seed=1)
    C = shapes.roll_onto_cylinder(V, 0.6)
    corners = core.geodesic_polygon(V, F, vid(n, 30, 30), 0.7, 8, snap=True)
    a = core.surface_coordinates(V, F, corners, tangent=tangent)
    b = core.surface_coordinates(C, F, corners, tangent=tangent)
    common, ia, ib = np.intersect1d(a.vertices, b.vertices, return_indices=True)
    assert len(common) == len(a.vertices) == len(b.vertices)
    # the rolled jittered sheet is isometric up to its chords (shorter than the arcs by ~h^2/24R^2):
    # 1.4e-4 (project) and 7e-5 (flatten) measured
    assert np.abs(a.weights[ia] - b.weights[ib]).max() < 3e-4


# --------------------------------------------------------------------------- accuracy of exp^{-1}
@pytest.mark.parametrize("tangent", core.TANGENT_MODES)
def test_sphere_matches_closed_form_exp_map(sphere, tangent):
    V, F = sphere
    corners = _ngon_on_sphere(V)
    res = core.surface_coordinates(V, F, corners, tangent=tangent)
    ref = core.mean_value(_sphere_log(V[res.vertices], V[corners]))
    # the icosphere's polyhedral geodesics against the sphere's: 8.1e-4 measured in either mode
    assert np.abs(res.weights - ref).max() < 1e-3


def _traced_reference(pol, rows, kind="mean_value"):
    """The slow construction: trace every exact geodesic path (pygeodesic) from each corner to
    the point, take its first segment at the point, project, rescale."""
    import pygeodesic.geodesic as geo

    R = pol.region
    alg = geo.PyGeodesicAlgorithmExact(R.vertices, R.faces.astype(np.int32))
    out = []
    for k in rows:
        p = pol.inside_local[k]
        g = []
        for c in pol.local_corners:
            if c == p:
                g.append([0.0, 0.0])
                continue
            L, path = alg.geodesicDistance(int(c), int(p))  # path runs from p to c
            d3 = path[1] - path[0]
            if pol.tangent == "project":
                v = np.array([d3 @ pol.frames.u[p], d3 @ pol.frames.v[p]])
            else:
                raise NotImplementedError
            g.append(v / np.linalg.norm(v) * L)
        out.append(planar_coordinates(np.array(g)[None], kind)[0])
    return np.array(out)


@pytest.mark.parametrize("name,center,radius", [("spot.obj", 100, 0.1), ("cheburashka.obj", 100, 0.06)])
def test_real_mesh_matches_traced_geodesics(shared_mesh, name, center, radius):
    V, faces = shared_mesh(name)
    corners = core.geodesic_polygon(V, faces, center, radius, 8, snap=True)
    pol = core.SurfacePolygon(V, faces, corners)
    res = pol.coordinates()
    rows = np.random.default_rng(0).choice(len(res.vertices), min(25, len(res.vertices)), replace=False)
    err = np.abs(_traced_reference(pol, rows) - res.weights[rows]).max(1)
    # exact polyhedral geodesics branch behind convex vertices (two paths of equal length), where
    # the traced path and the distance field may pick different branches: hold the median
    assert np.median(err) < 2e-3
    assert np.percentile(err, 90) < 1e-2


# --------------------------------------------------------------------------- reconstruction
@pytest.mark.parametrize("surface", ["sphere", "peaks", "spot"])
def test_unique_reconstruction(surface, sphere, shared_mesh):
    if surface == "sphere":
        V, F = sphere
        corners = _ngon_on_sphere(V)
    elif surface == "peaks":
        V, F = shapes.height_field("peaks", n=61)
        corners = core.geodesic_polygon(V, F, int(np.argmin((V[:, :2] ** 2).sum(1))), 0.6, 6, snap=True)
    else:
        V, F = shared_mesh("spot.obj")
        corners = core.geodesic_polygon(V, F, 100, 0.12, 8, snap=True)
        F = core.mesh.triangulation.triangulate(F)[0]
    pol = core.SurfacePolygon(V, F, corners)
    res = pol.coordinates()
    pts = pol.center_of_mass(res.weights)
    h = np.median(np.linalg.norm(V[F[:, 1]] - V[F[:, 0]], axis=1))
    err = np.linalg.norm(pts.xyz - V[res.vertices], axis=1)
    # each vertex's own weights: its field vanishes there, so it comes back to rounding (1e-13 h
    # measured) where it is the minimiser of U; non-vertex points are tested in
    # test_references_reconstruction.py
    own = np.ones(len(err), bool)
    if surface == "peaks":
        # this hexagon is larger than Karcher's theorem allows on peaks' bumps: at about a third
        # of the vertices U (exact distances over the whole mesh) is lower elsewhere (some are
        # saddles of U, also with exactly shot geodesics). There the centre of mass is that
        # minimiser, a verified local minimum with a lower U (some in the margin, outside).
        U = res.weights @ (_whole_mesh_distances(V, F, corners) ** 2).T
        own = np.argmin(U, axis=1) == res.vertices
        assert 0.5 < own.mean() < 0.9
        r = np.flatnonzero(~own)
        assert (U[r, pts.vertex[r]] < U[r, res.vertices[r]]).all() and pts.minimum.all()
    assert err[own].max() < 1e-9 * h
    assert (pts.vertex[own] == res.vertices[own]).all() and pts.inside[own].all()
    # points lie on the surface: xyz is the barycentric combination of their triangle
    np.testing.assert_allclose(np.einsum("rk,rkd->rd", pts.barycentric, V[F[pts.face]]), pts.xyz, atol=1e-12)


def _whole_mesh_distances(V, F, sources):
    """(M, s) exact distances from each of ``sources``, by pygeodesic over the whole mesh."""
    from pygeodesic import geodesic

    alg = geodesic.PyGeodesicAlgorithmExact(np.ascontiguousarray(V, float), np.ascontiguousarray(F, np.int32))
    return np.stack(
        [np.asarray(alg.geodesicDistances(np.array([int(s)], np.int32), None)[0], float) for s in sources], 1
    )


def test_center_of_mass_function_shapes(sphere):
    V, F = sphere
    corners = _ngon_on_sphere(V)
    one = core.center_of_mass(V, F, corners, np.full(5, 0.2))
    assert one.shape == (3,)
    np.testing.assert_allclose(one / np.linalg.norm(one), [0, 0, 1], atol=2e-2)
    many = core.center_of_mass(V, F, corners, np.eye(5))
    assert many.shape == (5, 3)
    np.testing.assert_allclose(many, V[corners], atol=1e-9)


@pytest.mark.parametrize("name,center,radius", [("spot.obj", 100, 0.1), ("cheburashka.obj", 100, 0.06)])
def test_exact_mode_matches_traced_geodesics(shared_mesh, name, center, radius):
    """exact=True shoots each first segment onto its corner: the traced construction is then
    reproduced to rounding wherever the shortest geodesic is unique."""
    V, faces = shared_mesh(name)
    corners = core.geodesic_polygon(V, faces, center, radius, 8, snap=True)
    pol = core.SurfacePolygon(V, faces, corners, exact=True)
    res = pol.coordinates()
    rows = np.random.default_rng(0).choice(len(res.vertices), min(25, len(res.vertices)), replace=False)
    err = np.abs(_traced_reference(pol, rows) - res.weights[rows]).max(1)
    assert np.median(err) < 1e-9
    assert np.percentile(err, 90) < 2e-3
    assert pol.exact_converged > 0.97


def test_exp_map_inverse_shoots_onto_the_corners(shared_mesh):
    """exp_p(exp_p^{-1}(v_i)) = v_i: a straightest geodesic shot from p along g_i for |g_i| = d(p, v_i)
    ends on v_i (fast estimate: within a fraction of an edge; exact mode: to rounding)."""
    from core.exp_map.shooter import Shooter

    V, faces = shared_mesh("spot.obj")
    corners = core.geodesic_polygon(V, faces, 100, 0.12, 8, snap=True)
    for exact, med_tol in ((False, 0.1), (True, 1e-9)):
        pol = core.SurfacePolygon(V, faces, corners, exact=exact)
        n = len(corners)
        pts = pol.inside_local
        P = np.repeat(pts, n)
        I = np.tile(np.arange(n), len(pts))
        L = pol.dist[P, I]
        keep = L > 0
        best_c = pol.segment_corner.reshape(-1)[keep]
        best_phi = pol.segment_phi.reshape(-1)[keep]
        ct = pol.ct
        end, ok, _, _ = Shooter(pol.region.vertices, pol.region.faces).shoot(best_c, best_phi, L[keep], ct)
        miss = np.linalg.norm(end - pol.region.vertices[pol.local_corners[I[keep]]], axis=1) / pol.h
        assert ok.all()
        assert np.median(miss) < med_tol


def test_shooter_draws_straight_lines_on_the_plane():
    from core.exp_map.shooter import Shooter
    from core.mesh.tables import CornerTable

    V, F = shapes.grid(31, size=2.0, jitter=0.3, seed=9)
    ct = CornerTable(V, F)
    p = 15 * 31 + 15
    cs = ct.by_vertex[ct.vertex_start[p] : ct.vertex_start[p + 1]]
    phi = 0.5 * ct.angle[cs]
    end, ok, d, _ = Shooter(V, F).shoot(cs, phi, np.full(len(cs), 0.7), ct)
    d0 = np.cos(phi)[:, None] * ct.e1[cs] + np.sin(phi)[:, None] * ct.e2[cs]
    assert ok.all()
    np.testing.assert_allclose(end, V[p] + 0.7 * d0, atol=1e-12)
    np.testing.assert_allclose(d, d0, atol=1e-12)


@pytest.mark.parametrize("surface", ["peaks", "spot", "bunny"])
def test_local_region_distances_equal_whole_mesh_distances(surface, shared_mesh):
    """The local region (checked ball intersection, or the lens) loses no shortest path: the
    distances of the inside vertices equal a full propagation over the whole connected mesh."""
    from core.distances.geodesic import GeodesicSolver
    from core.mesh.tables import connected_components, extract_region, face_edges, index_mask

    if surface == "peaks":
        V, F = shapes.height_field("peaks", n=61)
        corners = core.geodesic_polygon(V, F, int(np.argmin((V[:, :2] ** 2).sum(1))), 0.6, 6, snap=True)
    else:
        V, faces = shared_mesh("spot.obj" if surface == "spot" else "stanford-bunny.obj")
        F = core.mesh.triangulation.triangulate(faces)[0]
        used = np.unique(F)
        c = 100 if surface == "spot" else int(used[5000])
        corners = core.geodesic_polygon(V, F, c, 0.15 if surface == "spot" else 0.015, 7, snap=True)
    pol = core.SurfacePolygon(V, F, corners)
    lab = connected_components(len(V), face_edges(F))
    whole = extract_region(V, F, index_mask(len(F), np.flatnonzero(lab[F[:, 0]] == lab[corners[0]])))
    solver = GeodesicSolver(whole.vertices, whole.faces)
    rows = whole.local(pol.inside)
    for i, c in list(enumerate(whole.local(corners)))[:3]:  # three corners keep it quick
        ref = solver.distances(c)[rows]
        np.testing.assert_allclose(pol.dist[pol.inside_local, i], ref, rtol=1e-12, atol=1e-12)


def test_parallel_workers_give_the_same_coordinates(sphere):
    """Bit-identical coordinates from two worker processes, and they really ran there (a silent
    fallback to this process would not show in the numbers)."""
    import os

    from core.distances import geodesic

    V, F = sphere
    corners = _ngon_on_sphere(V, 6)
    one = core.surface_coordinates(V, F, corners, workers=1)
    two = core.surface_coordinates(V, F, corners, workers=2)
    assert geodesic.LAST_RUN["mode"] == "pool" and os.getpid() not in geodesic.LAST_RUN["pids"]
    np.testing.assert_array_equal(one.vertices, two.vertices)
    np.testing.assert_array_equal(one.weights, two.weights)
