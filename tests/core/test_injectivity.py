"""Injectivity on a tapered tube (a truncated cone: intrinsically flat, with a closed-form development).

A polygon whose geodesic sides wind once around the tube bounds no disc: no point has a unique
gradient polygon "inside" it, and the construction must refuse it, at every resolution of the same
body (nearly identical inputs get the same verdict). A polygon spanning less than
half a turn is an ordinary flat polygon in the development and must be accepted, with the planar
mean value coordinates of the developed corners.
"""

from __future__ import annotations

import numpy as np
import pytest

import core

L, R0, K = 1.5, 0.12, 0.35  # z in [0, L], radius R0 + K z


def tapered_tube(nu: int, nv: int):
    u = np.arange(nu) / nu
    z = np.linspace(0.0, L, nv)
    U, Z = np.meshgrid(u, z)
    r = R0 + K * Z
    V = np.c_[(r * np.cos(2 * np.pi * U)).ravel(), (r * np.sin(2 * np.pi * U)).ravel(), Z.ravel()]
    idx = np.arange(nu * nv).reshape(nv, nu)
    nx = np.roll(idx, -1, 1)
    a, b, c, d = idx[:-1].ravel(), nx[:-1].ravel(), nx[1:].ravel(), idx[1:].ravel()
    return V, np.r_[np.c_[a, b, c], np.c_[a, c, d]], idx


def corner_ids(idx, nu, nv, turns_z):
    return [int(idx[round(z / L * (nv - 1)), round(t * nu) % nu]) for t, z in turns_z]


def develop(V):
    """Closed-form development of the cone: apex at z = -R0/K, slant distance s, angle theta sin(a)."""
    sin_a = K / np.sqrt(1 + K * K)
    r = np.hypot(V[:, 0], V[:, 1])
    s = r / sin_a
    phi = np.arctan2(V[:, 1], V[:, 0]) * sin_a
    return np.c_[s * np.cos(phi), s * np.sin(phi)]


def mean_value_closed_form(p, P):
    """tan(alpha/2) mean value coordinates of points p (m, 2) in the planar polygon P (n, 2)."""
    d = P[None] - p[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        return _mean_value(d)


def _mean_value(d):
    r = np.linalg.norm(d, axis=-1)
    dn = np.roll(d, -1, axis=1)
    ang = np.arctan2(d[..., 0] * dn[..., 1] - d[..., 1] * dn[..., 0], (d * dn).sum(-1))
    t = np.tan(ang / 2)
    w = (np.roll(t, 1, axis=1) + t) / r
    return w / w.sum(1, keepdims=True)


# sides 0 -> .3 -> .5 -> .58 -> 0 turn: each shortest side goes the same way round (every angular gap
# is under half a turn), so together they wind once around the tube
WINDING = [(0.0, 0.25), (0.3, 0.5), (0.5, 1.3), (0.58, 0.5)]


@pytest.mark.parametrize("nu, nv", [(64, 60), (96, 90), (128, 120)])
def test_sides_winding_around_a_tube_are_refused_at_every_resolution(nu, nv):
    V, F, idx = tapered_tube(nu, nv)
    # the message says why: a corner's shortest geodesics switch to the other way around the tube
    # (the traced sides, which bound no disc there, would refuse it too, saying less)
    with pytest.raises(core.PolygonError, match="too large to be injective.*switch to another way around"):
        core.surface_coordinates(V, F, corner_ids(idx, nu, nv, WINDING), workers=1)


@pytest.mark.parametrize("nu, nv", [(64, 60), (128, 120)])
def test_polygon_under_half_a_turn_is_accepted_with_its_developed_coordinates(nu, nv):
    V, F, idx = tapered_tube(nu, nv)
    corners = corner_ids(idx, nu, nv, [(0.0, 0.5), (0.2, 0.6), (0.25, 1.1), (0.05, 1.2)])
    res = core.surface_coordinates(V, F, corners, workers=1)
    D = develop(V)
    want = mean_value_closed_form(D[res.vertices], D[corners])
    # the faces are chords of the cone: the mesh's own development differs by ~ (h / r)^2
    h = 2 * np.pi * R0 / nu
    assert len(res.vertices) > 100
    # the closed form is 0/0 at the corners and on the sides (tan(pi/2)): Lagrange there instead
    at_corner = np.isin(res.vertices, corners)
    np.testing.assert_allclose(
        res.weights[at_corner], np.eye(4)[[corners.index(v) for v in res.vertices[at_corner]]], atol=1e-12
    )
    ok = np.isfinite(want).all(1)
    assert ok.mean() > 0.9
    assert np.abs(res.weights[ok] - want[ok]).max() < 30 * (h / R0) ** 2 + 1e-3


# ---- a face folded over onto its neighbours (a sliver turned back, as scans and decimation leave) ----


def folded_grid(eps: float):
    """A flat 31 x 31 unit grid whose vertex q = (15, 15) is pushed just across the edge
    (15, 14)-(16, 15) of one of its triangles: that triangle turns over (angle near 180 degrees at q),
    the surface folds back on itself there by ``eps`` sqrt(2). Returns V, F, q, square corners."""
    N = 31
    i, j = np.meshgrid(np.arange(N), np.arange(N), indexing="ij")
    V = np.c_[i.ravel(), j.ravel(), np.zeros(N * N)].astype(float)
    a, b = np.meshgrid(np.arange(N - 1), np.arange(N - 1), indexing="ij")
    v00, v10, v11, v01 = (
        (a * N + b).ravel(),
        ((a + 1) * N + b).ravel(),
        ((a + 1) * N + b + 1).ravel(),
        (a * N + b + 1).ravel(),
    )
    F = np.r_[np.c_[v00, v10, v11], np.c_[v00, v11, v01]]
    q = 15 * N + 15
    V[q, :2] = [15.5 + eps, 14.5 - eps]
    return V, F, q, [9 * N + 9, 22 * N + 9, 22 * N + 22, 9 * N + 22]


def test_a_thin_fold_inside_the_polygon_leaves_no_hole():
    # the default tangent mode projects each one-ring onto the vertex's tangent plane; a folded face
    # lands on the wrong side there and the fold's vertex used to drop out of the inside (a hole in
    # the decal, nothing said). Its ring is flattened intrinsically instead: the vertex is inside,
    # its coordinates close to the plane's (the fold perturbs the metric by ~eps)
    V, F, q, corners = folded_grid(0.02)
    res = core.surface_coordinates(V, F, corners, workers=1)
    assert q in res.vertices
    inside = np.zeros(len(V), dtype=bool)
    inside[res.vertices] = True
    f_in = F[inside[F].all(1)]
    edges = np.unique(np.sort(np.r_[f_in[:, [0, 1]], f_in[:, [1, 2]], f_in[:, [2, 0]]], axis=1), axis=0)
    assert len(np.unique(f_in)) - len(edges) + len(f_in) == 1  # Euler characteristic of a disc
    P = V[corners, :2]
    with np.errstate(divide="ignore", invalid="ignore"):
        want = mean_value_closed_form(V[res.vertices, :2], P)
    ok = np.isfinite(want).all(1)
    err = np.abs(res.weights - want).max(1)
    far = np.linalg.norm(V[res.vertices, :2] - V[q, :2], axis=1) > 6
    assert err[res.vertices == q][0] < 0.03
    assert err[ok & far].max() < 2e-3 and err[ok].max() < 0.03
    np.testing.assert_allclose(res.weights.sum(1), 1.0, atol=1e-12)


@pytest.mark.parametrize("eps", [0.1, 0.3])
def test_a_fold_that_would_leave_a_hole_is_refused_naming_the_face(eps):
    V, F, q, corners = folded_grid(eps)
    with pytest.raises(core.MeshError, match="folded over") as err:
        core.surface_coordinates(V, F, corners, workers=1)
    msg = str(err.value)
    assert f"vertices {q} next to it" in msg and "Degenerate Dissolve" in msg
    named = [int(x) for x in msg.split("triangle on vertices ")[1].split(",")[:3] if x.strip().isdigit()]
    assert q in named


def test_cheburashka_fold_is_named_instead_of_a_hole(shared_mesh):
    # cheburashka.obj has a folded sliver (vertices 165, 164, 2531: angles 172.6, 3.9, 3.6 degrees);
    # this quad (make demo's until now) was accepted with vertex 165 missing from its inside
    V, F = shared_mesh("cheburashka.obj")
    with pytest.raises(core.MeshError, match=r"triangle on vertices 165, 164, 2531"):
        core.surface_coordinates(V, F, [75, 2872, 1674, 1290], workers=1)


def uv_sphere(segments: int, rings: int):
    """Blender's UV sphere layout: two poles and rings - 1 latitude rings of ``segments`` vertices."""
    lat = np.pi * np.arange(1, rings) / rings
    lon = 2 * np.pi * np.arange(segments) / segments
    La, Lo = np.meshgrid(lat, lon, indexing="ij")
    V = np.r_[
        [[0, 0, 1.0]],
        np.c_[(np.sin(La) * np.cos(Lo)).ravel(), (np.sin(La) * np.sin(Lo)).ravel(), np.cos(La).ravel()],
        [[0, 0, -1.0]],
    ]

    def ring(r):
        return 1 + r * segments + np.arange(segments)

    def nxt(r):
        return 1 + r * segments + (np.arange(segments) + 1) % segments

    F = [np.c_[np.zeros(segments, int), nxt(0), ring(0)]]
    for r in range(rings - 2):
        F += [np.c_[ring(r), nxt(r), nxt(r + 1)], np.c_[ring(r), nxt(r + 1), ring(r + 1)]]
    south = len(V) - 1
    F.append(np.c_[ring(rings - 2), nxt(rings - 2), np.full(segments, south)])
    return V, np.concatenate(F)


def test_a_cap_on_a_closed_sphere_has_no_hole_and_its_whole_inside():
    # on a closed surface the region has no rim: the exterior is the far side, not a hole
    V, F = uv_sphere(16, 8)
    z = V[:, 2]
    ring = np.flatnonzero(np.abs(z - np.cos(3 * np.pi / 8)) < 1e-9)  # the ring just above the equator
    ring = ring[np.argsort(np.arctan2(V[ring, 1], V[ring, 0]))]
    res = core.surface_coordinates(V, F, ring.tolist(), workers=1)
    assert sorted(res.vertices.tolist()) == np.flatnonzero(z > np.cos(3 * np.pi / 8) - 1e-9).tolist()
    np.testing.assert_allclose(res.weights.sum(1), 1.0, atol=1e-12)


def test_the_exterior_wedge_at_a_corner_is_not_a_hole(shared_mesh):
    # a 3-ring quad around a hoof tip of the camel: at corner 4278 the inside is one vertex thin and,
    # with the corner itself, pinches off three outside vertices (4256, 4257, 4276) of the exterior
    # wedge; they are outside the polygon, not a hole in it
    V, F = shared_mesh("camel-gallop-01.off")
    res = core.surface_coordinates(V, F, [4349, 4227, 4341, 4278], workers=1)
    assert 4221 in res.vertices and not np.isin([4256, 4257, 4276], res.vertices).any()
    np.testing.assert_allclose(res.weights.sum(1), 1.0, atol=1e-12)


@pytest.mark.parametrize("corners", [[4392, 6199, 5192, 4787, 3759, 2734], [3392, 3999, 3075, 5617]])
def test_the_injectivity_refusal_names_the_corner_next_to_the_wrong_way_vertices(shared_mesh, corners):
    # polygons on Cheburashka that reach over the rim of a thin part: a few vertices next to the
    # inside see the corners in reverse order. The message names them and the corner next to them,
    # whichever corner is listed first and in either direction; "next to" checked against a
    # propagation over the whole mesh from every corner (a solver the construction never sees)
    from core.distances.geodesic import GeodesicSolver
    from core.mesh.triangulation import triangulate

    V, faces = shared_mesh("cheburashka.obj")
    V = np.asarray(V, float)
    F = triangulate(faces, V)[0]
    said = set()
    for order in [corners[k:] + corners[:k] for k in range(len(corners))] + [corners[::-1]]:
        with pytest.raises(core.PolygonError, match="see the corners in reverse order") as err:
            core.surface_coordinates(V, F, order, workers=1)
        msg = str(err.value)
        named = int(msg.split("near corner ")[1].split(" ")[0])
        verts = tuple(int(x) for x in msg.split("(vertices ")[1].split(")")[0].split(", "))
        said.add((named, verts))
    assert len(said) == 1
    ((named, verts),) = said
    solver = GeodesicSolver(V, F)  # cheburashka is one closed piece, every vertex used
    d = np.array([solver.distances(c)[list(verts)] for c in corners])  # (n, k)
    assert (np.argmin(d, axis=0) == corners.index(named)).all()
    assert named != corners[0]


def test_a_polygon_around_a_sharp_cone_apex_is_refused():
    # the cone of half-angle 30 degrees has total angle pi at its apex: seen from a point near the
    # apex, every corner of a pentagon around it lies within half a turn, so no gradient polygon
    # there winds around the origin (main used to return the pentagon's inside without its 221
    # vertices nearest the apex, nothing said)
    from references import cone

    V, F = cone(24, 48)[:2]
    corners = (1 + 15 * 48 + (np.arange(5) * 48) // 5).tolist()
    with pytest.raises(core.PolygonError, match="too large to be injective.*another order"):
        core.surface_coordinates(V, F, corners, workers=1)


def test_a_vertex_on_a_side_that_the_inside_encloses_is_inside(shared_mesh):
    # ogre, a 3% x 2% rectangle (scripts/placement_sweep.py's point 1): side 3 passes 0.4 edges from
    # vertex 43227 (a cone point, 4 degrees of angle deficit), whose discrete log map puts it just
    # outside while all its neighbours are inside. It is on the polygon, not a hole: inside, the
    # inside a disc (it was refused as a cut locus; before the hole test, silently left out)
    from core.mesh.triangulation import triangulate

    V, faces = shared_mesh("ogre.obj")
    V = np.asarray(V, float)
    F = triangulate(faces, V)[0]
    diag = float(np.linalg.norm(np.nanmax(V, 0) - np.nanmin(V, 0)))
    rng = np.random.default_rng(0)
    A = np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    A = np.where(np.isfinite(A), A, 0.0)
    for _ in range(2):
        f, b, rot = (
            int(rng.choice(len(F), p=A / A.sum())),
            rng.dirichlet([1, 1, 1]),
            float(rng.uniform(0, np.pi)),
        )
    assert f == 117906
    corners = core.geodesic_polygon(
        V, F, core.SurfacePoint(f, b), width=0.03 * diag, height=0.02 * diag, rotation=rot
    )
    pol = core.SurfacePolygon(V, F, corners, workers=1)
    ring = np.unique(F[(F == 43227).any(1)])
    h = np.linalg.norm(V[ring] - V[43227], axis=1).max()  # its longest edge
    assert min(np.linalg.norm(s - V[43227], axis=1).min() for s in pol.sides) < 0.5 * h
    res = pol.coordinates()
    assert 43227 in res.vertices
    np.testing.assert_allclose(res.weights.sum(1), 1.0, atol=1e-12)
    inside = np.zeros(len(V), dtype=bool)
    inside[res.vertices] = True
    f_in = F[inside[F].all(1)]
    edges = np.unique(np.sort(np.r_[f_in[:, [0, 1]], f_in[:, [1, 2]], f_in[:, [2, 0]]], axis=1), axis=0)
    assert len(np.unique(f_in)) - len(edges) + len(f_in) == 1  # a disc
