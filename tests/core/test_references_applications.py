"""Applications and building blocks against answers written independently of the code: decal
placement (rotation, flip, scale) at known corner positions, interpolation in corner order, Max's
vertex normals (exact on a sphere), and the polygon's orientation not mattering."""

import numpy as np
import pytest
from conftest import vid
from references import tube

import core
from core.mesh import shapes
from core.mesh.tables import CornerTable

SQUARE = [0 + 0j, 1 + 0j, 1 + 1j, 0 + 1j]  # the decal target of a quad, as complex numbers


def _placed(z, rotation=0.0, flip=False, scale=1.0):
    """Where the decal puts UV z: about the centre c = (0.5, 0.5) mirror u (flip), turn
    counter-clockwise by ``rotation``, shrink by ``scale`` (a larger decal on the surface)."""
    c = 0.5 + 0.5j
    w = np.asarray(z) - c
    if flip:
        w = -np.conj(w)
    return c + np.exp(1j * rotation) * w / scale


@pytest.mark.parametrize(
    "rotation,flip,scale",
    [
        (np.pi / 2, False, 1.0),
        (-np.pi / 2, False, 1.0),
        (np.pi / 6, False, 1.0),
        (0.0, True, 1.0),
        (np.pi / 2, True, 1.0),
        (0.4, True, 2.5),
        (0.0, False, 0.5),
    ],
)
def test_decal_corners_land_where_rotation_flip_and_scale_put_them(rotation, flip, scale):
    """At the corners (Lagrange) the UVs are the target square's corners placed by hand: a quarter
    turn sends corner i to where corner i+1 was; a flip swaps corners 0 <-> 1 and 2 <-> 3."""
    uv = core.decal_uv(np.eye(4), rotation=rotation, flip=flip, scale=scale)
    want = _placed(SQUARE, rotation, flip, scale)
    np.testing.assert_allclose(uv[:, 0] + 1j * uv[:, 1], want, atol=1e-12)


def test_decal_quarter_turn_and_flip_permute_the_corners():
    t = core.regular_polygon(4)
    np.testing.assert_allclose(core.decal_uv(np.eye(4), rotation=np.pi / 2), t[[1, 2, 3, 0]], atol=1e-12)
    np.testing.assert_allclose(core.decal_uv(np.eye(4), flip=True), t[[1, 0, 3, 2]], atol=1e-12)


def test_regular_ngon_decal_target_has_its_first_side_at_the_bottom():
    """n-gon targets: vertices on the circle of radius 0.5 about (0.5, 0.5), counter-clockwise,
    side 0 horizontal at the bottom (vertex k at angle -pi/2 - pi/n + 2 pi k / n)."""
    for n in (3, 5, 6, 8):
        t = core.regular_polygon(n)
        ang = -np.pi / 2 - np.pi / n + 2 * np.pi * np.arange(n) / n
        np.testing.assert_allclose(t, 0.5 + 0.5 * np.c_[np.cos(ang), np.sin(ang)], atol=1e-12)
        assert abs(t[0, 1] - t[1, 1]) < 1e-12 and t[0, 1] < 0.5


def test_decal_on_a_surface_places_the_polygon_corners():
    """End to end on a sheet: the UV of each corner vertex is its rotated, flipped, scaled target."""
    n = 31
    V, F = shapes.grid(n, size=2.0, jitter=0.2, seed=11)
    corners = [vid(n, 5, 5), vid(n, 5, 25), vid(n, 25, 25), vid(n, 25, 5)]
    res = core.surface_coordinates(V, F, corners)
    rows = [int(np.flatnonzero(res.vertices == c)[0]) for c in corners]
    uv = core.decal_uv(res.weights, rotation=0.7, flip=True, scale=1.5)[rows]
    np.testing.assert_allclose(uv[:, 0] + 1j * uv[:, 1], _placed(SQUARE, 0.7, True, 1.5), atol=1e-12)


def test_interpolation_keeps_the_corner_order():
    """f(p) = sum_i b_i f_i: value i belongs to corner i (at corner j the result is f_j), and in
    between it is the weighted sum written out."""
    rng = np.random.default_rng(0)
    f = rng.uniform(size=(5, 4))
    np.testing.assert_allclose(core.interpolate(np.eye(5), f), f, atol=0)
    w = rng.dirichlet(np.ones(5), 20)
    want = sum(w[:, [i]] * f[i] for i in range(5))
    np.testing.assert_allclose(core.interpolate(w, f), want, atol=1e-15)
    np.testing.assert_allclose(core.interpolate(w, f[:, 0]), want[:, 0], atol=1e-15)


def test_max_normals_are_exact_on_a_sphere():
    """Max (1999): sum over the one-ring of (e_i x e_{i+1}) / (|e_i|^2 |e_{i+1}|^2) is exactly the
    normal when the one-ring lies on a sphere, however irregular. An irregular icosphere (vertices
    moved along the sphere) checks it to rounding; area or angle weights miss by ~1e-3."""
    V, F = shapes.icosphere(3)
    rng = np.random.default_rng(1)
    V = V + 0.3 * 0.1 * rng.uniform(-1, 1, V.shape)  # ~30% of an edge, then back on the sphere
    V /= np.linalg.norm(V, axis=1)[:, None]
    n = CornerTable(V, F).normals()
    np.testing.assert_allclose(n, V, rtol=0, atol=1e-12)


def test_reversing_the_corner_order_reverses_the_coordinates():
    """The polygon's orientation carries no information: corners in the opposite order give the
    same inside set and the same coordinate per corner (each kind is symmetric under reversal)."""
    V, F, *_ = tube(96, 41)
    tv = lambda j, k: k * 96 + j % 96  # noqa: E731
    corners = [tv(-16, 12), tv(16, 10), tv(18, 28), tv(0, 33), tv(-16, 26)]
    a = core.SurfacePolygon(V, F, corners)
    b = core.SurfacePolygon(V, F, corners[::-1])
    np.testing.assert_array_equal(a.inside, b.inside)
    for kind in core.PLANAR_KINDS:
        np.testing.assert_allclose(
            a.coordinates(kind).weights, b.coordinates(kind).weights[:, ::-1], rtol=0, atol=1e-12
        )
