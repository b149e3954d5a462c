"""``Shooter.shoot``'s two paths: the scalar one (a few rays per call, as exact placement shoots
them) and the vectorised one (many rays) give the same bits, on curved, closed and open meshes and
for rays through vertices; and both follow closed forms that owe nothing to the code: straight
lines on a flat grid (to the point where they leave it, through vertices too), great circles on
the unit icosphere (to its discretisation), and the development of a polyhedral cone and saddle
through their apex (Polthier and Schmies' straightest geodesics)."""

import numpy as np
import pytest

from core.exp_map.scalar_ray import ScalarRays
from core.exp_map.shooter import Shooter
from core.mesh import shapes
from core.mesh.tables import CornerTable, extract_region, faces_near
from core.mesh.triangulation import triangulate


def _wavy(n=41, jitter=0.3):
    V, F = shapes.grid(n, 2.0, jitter=jitter, seed=3)
    V[:, 2] = 0.12 * np.sin(5 * V[:, 0]) * np.cos(4 * V[:, 1])
    return V, F


def _mesh(name, shared_mesh):
    """(vertices, faces, rays' largest length) of the surfaces the two paths are compared on."""
    if name in ("spot", "spot patch"):
        V, faces = shared_mesh("spot.obj")
        F = triangulate(faces)[0]
        diag = float(np.linalg.norm(V.max(0) - V.min(0)))
        if name == "spot":
            return V, F, 0.6 * diag
        # an open patch: many rays reach its rim
        R = extract_region(V, F, faces_near(V, F, V[[100]], np.array([0.25 * diag])))
        return R.vertices, R.faces, 0.4 * diag
    if name == "sphere":
        return (*shapes.icosphere(3), 4.0)
    if name == "flat grid":  # rays along the grid lines pass exactly through vertices
        return (*shapes.grid(21, 2.0), 2.5)
    return (*_wavy(), 2.5)


def _rays(ct, n, seed, max_length, starts=None, along_edges=True):
    """n rays (corner, phi, length): random corners (of the vertices ``starts`` if given), a tenth
    along each of the corner's two edges (through vertices on regular meshes) unless
    ``along_edges`` is False, a few of length 0."""
    rng = np.random.default_rng(seed)
    if starts is None:
        c = rng.integers(0, len(ct.p), n)
    else:
        pool = np.flatnonzero(np.isin(ct.p, starts))
        c = pool[rng.integers(0, len(pool), n)]
    phi = rng.uniform(0, 1, n) * ct.angle[c]
    if along_edges:
        phi[: n // 10] = 0.0
        phi[n // 10 : n // 5] = ct.angle[c[n // 10 : n // 5]]
    L = rng.uniform(0, max_length, n)
    L[-5:] = 0.0
    return c, phi, L


def _shoot_both(sh, c, phi, L, ct, max_steps=10000, chunk=4):
    """The vectorised path on all rays in one call, and the rays again ``chunk`` per call (the
    scalar path, by ray count): two tuples (ends, ok, directions, normals, last faces)."""
    assert chunk <= Shooter.SCALAR_RAYS < len(c)
    vec = sh.shoot(c, phi, L, ct, max_steps=max_steps) + (sh.last_faces.copy(),)
    parts = []
    for i in range(0, len(c), chunk):
        s = slice(i, i + chunk)
        parts.append(sh.shoot(c[s], phi[s], L[s], ct, max_steps=max_steps) + (sh.last_faces.copy(),))
    sca = tuple(np.concatenate(p) for p in zip(*parts))
    return vec, sca


def _assert_same_bits(vec, sca):
    for name, a, b in zip(("ends", "ok", "directions", "normals", "last_faces"), vec, sca):
        assert a.shape == b.shape and a.dtype == b.dtype, name
        # the bit patterns, not just ==: the sign of a zero counts too
        same = a.view(np.int64) == b.view(np.int64) if a.dtype == np.float64 else a == b
        assert same.all(), f"{name} differ for rays {np.flatnonzero(~same.reshape(len(a), -1).all(1))[:10]}"


def _assert_both_end_at(vec, sca, want, wdir):
    """Both paths agree bit for bit, and every ray is ok and ends at ``want`` (k, 3) going
    ``wdir`` (k, 3), to 1e-12."""
    _assert_same_bits(vec, sca)
    for end, ok, d, _, _ in (vec, sca):
        assert ok.all()
        np.testing.assert_allclose(end, want, rtol=0, atol=1e-12)
        np.testing.assert_allclose(d, wdir, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["spot", "spot patch", "sphere", "flat grid", "wavy sheet"])
def test_scalar_and_vectorised_paths_agree_bit_for_bit(name, shared_mesh):
    V, F, longest = _mesh(name, shared_mesh)
    ct = CornerTable(V, F)
    c, phi, L = _rays(ct, 300, seed=1, max_length=longest)
    sh = Shooter(V, F)
    vec, sca = _shoot_both(sh, c, phi, L, ct)
    _assert_same_bits(vec, sca)
    ok = vec[1]
    if name in ("spot patch", "flat grid", "wavy sheet"):  # open: both outcomes are compared
        assert 30 <= (~ok).sum() <= 270
    else:
        assert ok.all()


@pytest.mark.parametrize("max_steps", [1, 2, 7])
def test_both_paths_stop_alike_after_max_steps(max_steps, shared_mesh):
    V, F, longest = _mesh("wavy sheet", shared_mesh)
    ct = CornerTable(V, F)
    c, phi, L = _rays(ct, 120, seed=2, max_length=longest)
    vec, sca = _shoot_both(Shooter(V, F), c, phi, L, ct, max_steps=max_steps)
    _assert_same_bits(vec, sca)


def test_a_ray_of_length_zero_or_less_stays_at_its_start_in_both_paths():
    V, F = _wavy(21)
    ct = CornerTable(V, F)
    c = np.arange(0, len(ct.p), 37)[:80]
    phi = 0.3 * ct.angle[c]
    d0 = np.cos(phi)[:, None] * ct.e1[c] + np.sin(phi)[:, None] * ct.e2[c]
    L = np.where(np.arange(len(c)) % 2, 0.0, -0.3)
    sh = Shooter(V, F)
    for out in _shoot_both(sh, c, phi, L, ct):
        end, ok, d, n, faces = out
        assert ok.all()
        np.testing.assert_array_equal(end, V[ct.p[c]])
        np.testing.assert_array_equal(d, d0)
        np.testing.assert_array_equal(faces, c // 3)
        np.testing.assert_array_equal(n, sh.normal[c // 3])


def test_a_ray_with_no_way_out_of_its_triangle_is_reported_lost_in_both_paths():
    """A direction outside the start corner (phi beyond its angle) meets the opposite edge nowhere:
    the ray is lost (ok False, at its start, in its start face), not moved to a vertex."""
    V, F = _wavy(21)
    ct = CornerTable(V, F)
    c = np.arange(0, len(ct.p), 37)[:80]
    phi = ct.angle[c] + 0.5 * (2 * np.pi - ct.angle[c])  # pointing away from the opposite edge
    for end, ok, _d, _n, faces in _shoot_both(Shooter(V, F), c, phi, np.full(len(c), 0.3), ct):
        assert not ok.any()
        np.testing.assert_array_equal(end, V[ct.p[c]])
        np.testing.assert_array_equal(faces, c // 3)


def _exit_distance(x, d, half):
    """Distance along the lines x + s d (k, 2) to the boundary of the square [-half, half]^2."""
    with np.errstate(divide="ignore"):
        s = np.where(d > 0, (half - x) / d, np.where(d < 0, (-half - x) / d, np.inf))
    return s.min(1)


@pytest.mark.parametrize("jitter", [0.0, 0.3])
def test_on_a_flat_grid_rays_are_straight_lines_to_the_boundary(jitter):
    """end = start + length * direction, the direction unchanged; a ray longer than its line's way
    out of the square stops where the line leaves it (ok False). A fifth of the rays run exactly
    along an edge: on the regular grid along its lines and diagonals, through vertex after vertex
    (each crossed straight on: the grid is flat there)."""
    n = 31
    V, F = shapes.grid(n, 2.0, jitter=jitter, seed=9)
    ct = CornerTable(V, F)
    inner = np.flatnonzero((np.abs(V[:, :2]) < 1 - 1e-9).all(1))
    c, phi, L = _rays(ct, 300, seed=4, max_length=2.5, starts=inner)
    d0 = np.cos(phi)[:, None] * ct.e1[c] + np.sin(phi)[:, None] * ct.e2[c]
    x0 = V[ct.p[c]]
    s_out = _exit_distance(x0[:, :2], d0[:, :2], 1.0)
    clear = np.abs(L - s_out) > 1e-9  # not ending on the boundary itself
    leaves = L > s_out
    want = x0 + np.minimum(L, s_out)[:, None] * d0
    for end, ok, d, nrm, _ in _shoot_both(Shooter(V, F), c, phi, L, ct):
        np.testing.assert_array_equal(~ok[clear], leaves[clear])
        np.testing.assert_allclose(end[clear], want[clear], rtol=0, atol=1e-12)
        np.testing.assert_allclose(d[ok], d0[ok], rtol=0, atol=1e-12)
        np.testing.assert_allclose(nrm, np.tile([0.0, 0.0, 1.0], (len(c), 1)), rtol=0, atol=1e-15)
    assert 50 <= leaves[clear].sum() <= 250


def _aim(ct, s, direction):
    """(corner, phi) at vertex s of the direction (3,) in the plane of its faces: the corner whose
    wedge holds it (the first, on a wedge's edge)."""
    ring = ct.by_vertex[ct.vertex_start[s] : ct.vertex_start[s + 1]]
    u = direction / np.linalg.norm(direction)
    for c in ring:
        phi = np.arctan2(u @ ct.e2[c], u @ ct.e1[c])
        off = abs(u @ np.cross(ct.e1[c], ct.e2[c]))
        if off < 1e-12 and -1e-15 <= phi <= ct.angle[c] + 1e-15:
            return c, min(max(phi, 0.0), ct.angle[c])
    raise AssertionError(f"no wedge at vertex {s} holds {direction}")


def test_on_a_flat_grid_rays_through_vertices_are_straight_lines():
    """On the regular grid, from points inside triangles (inserted into the mesh) aimed exactly at
    a grid vertex: along the anti-diagonal and along (2, 1)-type slopes the line passes through
    vertex after vertex between the triangles' edges, other slopes through that vertex only; and
    from vertices along lines, diagonals and (1, 2) slopes. end = start + length * direction
    (closed form), in both paths, never off the sheet (every line stays inside it)."""
    n = 21
    V, F = shapes.grid(n, 2.0)
    h = 2.0 / (n - 1)
    rng = np.random.default_rng(7)
    slopes = np.array([[1, -1], [-1, 1], [2, 1], [1, 2], [-2, 1], [1, -2], [-1, -2], [3, 1]], dtype=float)
    a = rng.uniform(0.1, np.pi / 4 - 0.1, 16) + np.pi / 4 * np.arange(16)  # clear of the edges' slopes
    slopes = np.r_[slopes, np.c_[np.cos(a), np.sin(a)]]
    from core.corners.surface_point import closest_points, insert_points

    pts, dirs, lengths = [], [], []
    for sl in np.tile(slopes, (4, 1)):
        u = sl / np.linalg.norm(sl)
        q = h * rng.integers(-3, 4, 2)  # the vertex aimed at
        while True:  # a start well inside a triangle
            back = h * rng.uniform(0.2, 1.8)
            p = closest_points(V, F, [np.r_[q - back * u, 0.0]]).points()[0]
            if min(p.barycentric) > 0.02:
                break
        pts.append(p)
        dirs.append(u)
        lengths.append(back + rng.uniform(0.2, 0.5))  # past q, inside the sheet
    ins = insert_points(V, F, pts)
    V2, F2 = ins.vertices, ins.faces
    ct = CornerTable(V2, F2)
    cs, phis = zip(*[_aim(ct, s, np.r_[u, 0.0]) for s, u in zip(ins.index, dirs)])
    # and from grid vertices: along edges (lines, diagonals) and the (1, 2) slopes between them
    for k in range(40):
        v = int(np.flatnonzero((np.abs(V[:, :2] - h * rng.integers(-4, 5, 2)) < 1e-9).all(1))[0])
        sl = [[1, 0], [0, 1], [-1, 0], [0, -1], [1, 1], [-1, -1], [1, -1], [1, 2], [-2, -1], [2, -1]][k % 10]
        u = np.array(sl, dtype=float) / np.hypot(*sl)
        c, phi = _aim(ct, v, np.r_[u, 0.0])
        cs, phis = cs + (c,), phis + (phi,)
        dirs.append(u)
        lengths.append(rng.uniform(0.3, 0.55))
    c, phi, L = np.array(cs), np.array(phis), np.array(lengths)
    d0 = np.c_[dirs, np.zeros(len(dirs))]
    want = V2[ct.p[c]] + L[:, None] * d0
    vec, sca = _shoot_both(Shooter(V2, F2), c, phi, L, ct)
    _assert_both_end_at(vec, sca, want, d0)
    end, faces = vec[0], vec[4]  # the same bits in both paths
    b = np.linalg.solve(
        np.c_[V2[F2[faces]][:, :, :2], np.ones((len(c), 3, 1))].transpose(0, 2, 1),
        np.c_[end[:, :2], np.ones(len(c))][..., None],
    )
    assert (b >= -1e-9).all()  # the end face holds the endpoint


def test_rays_a_hair_beside_a_vertex_agree_bit_for_bit_and_stay_straight():
    """Rays from grid vertices aimed 1e-10 to 1e-8 of an edge beside another vertex: too far to pass
    through it (see exp_map._VERTEX_T), near enough that the triangle they enter there is left at
    s ~ 0 (a touching exit, taken only when nothing else is). Both paths alike, bit for bit, and
    straight lines (a touching exit is taken as a step of 0: up to 1e-9 of the remaining length
    each, two or three beside a vertex)."""
    n = 41
    V, F = shapes.grid(n, 2.0)
    ct = CornerTable(V, F)
    h = 2.0 / (n - 1)
    rng = np.random.default_rng(11)
    cs, phis, dirs = [], [], []
    for k in range(240):
        v = int(np.flatnonzero((np.abs(V[:, :2] - h * rng.integers(-4, 5, 2)) < 1e-9).all(1))[0])
        ab = np.array([[3, 1], [1, 3], [2, 1], [1, 2], [3, 2], [2, 3]][k % 6]) * rng.choice([-1, 1], 2)
        off = rng.choice([-1, 1]) * 10 ** rng.uniform(-10, -8) * h / np.linalg.norm(ab * h)
        a = np.arctan2(ab[1], ab[0]) + off
        u = np.array([np.cos(a), np.sin(a), 0.0])
        c, phi = _aim(ct, v, u)
        cs.append(c), phis.append(phi), dirs.append(u)
    c, phi = np.array(cs), np.array(phis)
    L = rng.uniform(0.5, 0.75, len(c))  # inside the sheet
    d0 = np.cos(phi)[:, None] * ct.e1[c] + np.sin(phi)[:, None] * ct.e2[c]
    vec, sca = _shoot_both(Shooter(V, F), c, phi, L, ct)
    _assert_same_bits(vec, sca)
    assert vec[1].all()
    np.testing.assert_allclose(vec[0], V[ct.p[c]] + L[:, None] * d0, rtol=0, atol=3e-9)


def _polyhedral_cone(base_z, apex_z=0.0, m=8, radius=1.0):
    """A pyramid's lateral faces, each split into m^2 triangles: the apex (vertex 0) is the only
    curved vertex (every other one lies inside a planar face or on a straight ridge: angle 2 pi, or
    on the rim). ``base_z`` (N,) the heights of the N base corners (equal: a cone, total angle
    below 2 pi; alternating: a saddle above it). Returns V, F, unfold(x (3,)) ->
    (rho, psi) polar coordinates of the development (distance from the apex, angle around it from
    ridge 0), fold(rho, psi) -> (point (3,), unit direction (3,) away from the apex) and the apex's total
    angle Theta."""
    N = len(base_z)
    A = np.array([0.0, 0.0, apex_z])
    t = 2 * np.pi * np.arange(N) / N
    B = np.c_[radius * np.cos(t), radius * np.sin(t), base_z]
    ids, P = {}, [A]

    def vid(j, i, k):  # point i/m down face j, k/m across it
        if i == 0:
            return 0
        key = ("r", j % N, i) if k == 0 else ("r", (j + 1) % N, i) if k == i else ("f", j, i, k)
        if key not in ids:
            ids[key] = len(P)
            P.append(A + i / m * (B[j] - A) + k / m * (B[(j + 1) % N] - B[j]))
        return ids[key]

    F = []
    for j in range(N):
        for i in range(m):
            for k in range(i + 1):
                F.append((vid(j, i, k), vid(j, i + 1, k), vid(j, i + 1, k + 1)))
                if k < i:
                    F.append((vid(j, i, k), vid(j, i + 1, k + 1), vid(j, i, k + 1)))
    u = (B - A) / np.linalg.norm(B - A, axis=1)[:, None]
    un = np.roll(u, -1, axis=0)
    alpha = np.arccos(np.clip((u * un).sum(1), -1, 1))  # the faces' angles at the apex
    w = un - (u * un).sum(1)[:, None] * u
    w /= np.linalg.norm(w, axis=1)[:, None]
    Psi = np.r_[0.0, np.cumsum(alpha)]
    Theta = Psi[-1]

    def unfold(x):
        r = x - A
        for j in range(N):  # the face holding x (either, on a ridge)
            a = np.arctan2(w[j] @ r, u[j] @ r)
            if abs(np.cross(u[j], w[j]) @ r) < 1e-12 and -1e-12 <= a <= alpha[j] + 1e-12:
                return np.linalg.norm(r), Psi[j] + a
        raise AssertionError(f"{x} is on no face")

    def fold(rho, psi):
        psi = np.mod(psi, Theta)
        j = min(int(np.searchsorted(Psi, psi, "right")) - 1, N - 1)
        a = psi - Psi[j]
        e = np.cos(a) * u[j] + np.sin(a) * w[j]
        return A + rho * e, e

    return np.array(P), np.array(F, dtype=np.int64), unfold, fold, Theta


@pytest.mark.parametrize("kind", ["cone", "saddle"])
def test_straightest_geodesics_through_a_curved_vertex_leave_it_at_half_its_angle(kind):
    """Polthier and Schmies' straightest geodesic through a vertex of total angle Theta leaves it at
    Theta / 2 from the way it came, on both sides. On a polyhedral cone (Theta < 2 pi) and saddle
    (Theta > 2 pi) apex, rays from vertices (inside the faces, between them, or on ridges) aimed
    at the apex end, in the development, at (length - rho0, psi0 + Theta / 2) (closed form)."""
    N = 6
    base = np.zeros(N) if kind == "cone" else 0.8 * (-1.0) ** np.arange(N)
    V, F, unfold, fold, Theta = _polyhedral_cone(base, apex_z=0.7 if kind == "cone" else 0.0)
    assert (Theta < 2 * np.pi - 0.5) if kind == "cone" else (Theta > 2 * np.pi + 0.5)
    ct = CornerTable(V, F)
    rho = np.linalg.norm(V - V[0], axis=1)
    rng = np.random.default_rng(3)
    s = rng.choice(np.flatnonzero((rho > 0) & (rho < 0.6 * rho.max())), 70, replace=False)
    cs, phis, L, want, wdir = [], [], [], [], []
    for v in s:
        c, phi = _aim(ct, int(v), V[0] - V[v])
        rho0, psi0 = unfold(V[v])
        beyond = rng.uniform(0.05, 0.3)  # the rim is > 0.8 away from the apex
        x, e = fold(beyond, psi0 + Theta / 2)
        cs.append(c), phis.append(phi), L.append(rho0 + beyond), want.append(x), wdir.append(e)
    c, phi, L = np.array(cs), np.array(phis), np.array(L)
    vec, sca = _shoot_both(Shooter(V, F), c, phi, L, ct)
    _assert_both_end_at(vec, sca, want, wdir)


def test_on_the_unit_icosphere_rays_follow_great_circles():
    """A ray leaving p along d stays on the great circle through p in the direction d: off its
    plane (normal p x d) by at most 0.25 h per unit length (measured: 0.09-0.15 h on icospheres 3-5,
    a drift that halves with h), at the mesh's radius (the faces lie up to ~h^2 / 5 inside the
    sphere), and the arc it covers is its length to 0.5 h^2 (measured 0.36 h^2; h the mean edge)."""
    V, F = shapes.icosphere(4)
    ct = CornerTable(V, F)
    h = float(np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1).mean())
    c, phi, L = _rays(ct, 200, seed=5, max_length=3.0)
    p = V[ct.p[c]]
    d0 = np.cos(phi)[:, None] * ct.e1[c] + np.sin(phi)[:, None] * ct.e2[c]
    pn = np.cross(p, d0)
    pn /= np.linalg.norm(pn, axis=1)[:, None]
    for end, ok, d, nrm, _ in _shoot_both(Shooter(V, F), c, phi, L, ct):
        assert ok.all()
        assert (np.abs((end * pn).sum(1)) <= 0.25 * h * L + 1e-12).all()
        r = np.linalg.norm(end, axis=1)
        assert (r <= 1 + 1e-12).all() and (r >= 1 - 0.25 * h * h).all()
        arc = np.arctan2((end * np.cross(pn, p)).sum(1), (end * p).sum(1))
        np.testing.assert_allclose(arc, L, rtol=0, atol=0.5 * h * h)
        # the final direction: along the circle to the faces' tilt (measured <= 0.3 h), in the end face
        assert (np.abs((d * pn).sum(1)) <= 0.5 * h).all()
        np.testing.assert_allclose((d * nrm).sum(1), 0.0, atol=1e-12)


def test_few_rays_take_the_scalar_path_and_many_the_vectorised_one(monkeypatch):
    V, F = _wavy(21)
    ct = CornerTable(V, F)
    calls = []
    scalar = ScalarRays.shoot
    monkeypatch.setattr(ScalarRays, "shoot", lambda self, *a: calls.append(len(a[0])) or scalar(self, *a))
    sh = Shooter(V, F)
    for k in (1, 4, 8, Shooter.SCALAR_RAYS, Shooter.SCALAR_RAYS + 1):
        c, phi, L = _rays(ct, k + 5, seed=k, max_length=1.0)
        sh.shoot(c[:k], phi[:k], L[:k] + 0.1, ct)
    assert calls == [1, 4, 8, Shooter.SCALAR_RAYS]
