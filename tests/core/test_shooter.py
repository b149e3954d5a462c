"""``Shooter.shoot``'s two paths: the scalar one (a few rays per call, as exact placement shoots
them) and the vectorised one (many rays) give the same bits, on curved, closed and open meshes; and
both follow closed forms that owe nothing to the code: straight lines on a flat grid (to the point
where they leave it), great circles on the unit icosphere (to its discretisation)."""
import numpy as np
import pytest

from core import shapes
from core.exp_map import Shooter
from core.mesh import CornerTable, extract_region, faces_near, triangulate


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
    if name == "flat grid":          # rays along the grid lines pass exactly through vertices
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
        phi[:n // 10] = 0.0
        phi[n // 10:n // 5] = ct.angle[c[n // 10:n // 5]]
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


@pytest.mark.parametrize("name", ["spot", "spot patch", "sphere", "flat grid", "wavy sheet"])
def test_scalar_and_vectorised_paths_agree_bit_for_bit(name, shared_mesh):
    V, F, longest = _mesh(name, shared_mesh)
    ct = CornerTable(V, F)
    c, phi, L = _rays(ct, 300, seed=1, max_length=longest)
    sh = Shooter(V, F)
    vec, sca = _shoot_both(sh, c, phi, L, ct)
    _assert_same_bits(vec, sca)
    ok = vec[1]
    if name in ("spot patch", "flat grid", "wavy sheet"):   # open: both outcomes are compared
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


def _exit_distance(x, d, half):
    """Distance along the lines x + s d (k, 2) to the boundary of the square [-half, half]^2."""
    with np.errstate(divide="ignore"):
        s = np.where(d > 0, (half - x) / d, np.where(d < 0, (-half - x) / d, np.inf))
    return s.min(1)


@pytest.mark.parametrize("jitter", [0.0, 0.3])
def test_on_a_flat_grid_rays_are_straight_lines_to_the_boundary(jitter):
    """end = start + length * direction, the direction unchanged; a ray longer than its line's way
    out of the square stops where the line leaves it (ok False). Rays exactly along an edge are left
    out: there the exit through that edge is 0 / 0 up to rounding, and on the regular grid a ray
    along a diagonal can end ~3e-4 off its length (both paths alike; compared bit for bit above)."""
    n = 31
    V, F = shapes.grid(n, 2.0, jitter=jitter, seed=9)
    ct = CornerTable(V, F)
    inner = np.flatnonzero((np.abs(V[:, :2]) < 1 - 1e-9).all(1))
    c, phi, L = _rays(ct, 300, seed=4, max_length=2.5, starts=inner, along_edges=False)
    d0 = np.cos(phi)[:, None] * ct.e1[c] + np.sin(phi)[:, None] * ct.e2[c]
    x0 = V[ct.p[c]]
    s_out = _exit_distance(x0[:, :2], d0[:, :2], 1.0)
    clear = np.abs(L - s_out) > 1e-9              # not ending on the boundary itself
    leaves = L > s_out
    want = x0 + np.minimum(L, s_out)[:, None] * d0
    for end, ok, d, nrm, _ in _shoot_both(Shooter(V, F), c, phi, L, ct):
        np.testing.assert_array_equal(~ok[clear], leaves[clear])
        np.testing.assert_allclose(end[clear], want[clear], rtol=0, atol=1e-12)
        np.testing.assert_allclose(d[ok], d0[ok], rtol=0, atol=1e-12)
        np.testing.assert_allclose(nrm, np.tile([0.0, 0.0, 1.0], (len(c), 1)), rtol=0, atol=1e-15)
    assert 50 <= leaves[clear].sum() <= 250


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
    scalar = Shooter._shoot_scalar
    monkeypatch.setattr(Shooter, "_shoot_scalar", lambda self, *a: calls.append(len(a[0])) or scalar(self, *a))
    sh = Shooter(V, F)
    for k in (1, 4, 8, Shooter.SCALAR_RAYS, Shooter.SCALAR_RAYS + 1):
        c, phi, L = _rays(ct, k + 5, seed=k, max_length=1.0)
        sh.shoot(c[:k], phi[:k], L[:k] + 0.1, ct)
    assert calls == [1, 4, 8, Shooter.SCALAR_RAYS]
