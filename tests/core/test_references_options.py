"""Options checked against what they promise, not only "same result as the default": worker
processes really run the propagations elsewhere (a silent fall-back to serial fails), progress
reaches 1 monotonically, geodesic_polygon's radius / n / rotation against the tube's development,
and correspondence's settings reach both surfaces."""

import os

import numpy as np
import pytest
from references import development_log_map, tube

import core
import core.distances.pool as P
from core.mesh import shapes


def _cpu_ticks(pid: int) -> int:
    """User + system CPU time of a process, in clock ticks, as the kernel counts it."""
    with open(f"/proc/{pid}/stat") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return int(fields[11]) + int(fields[12])


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="reads worker CPU time from /proc (Linux)")
def test_workers_run_the_propagations_in_other_processes():
    """The pool's worker processes (spawned interpreters) do the propagations: the kernel's CPU
    count of those processes grows by most of the work that the serial run spends in this process
    (at least 40%: the propagations are about 70% of it; a silent serial fall-back leaves the
    workers only the sides' paths, about 20%). The workers are not forks, so nothing here is
    patched into them. Three rounds, for ticks of 10 ms to count."""
    V, F, *_ = tube(64, 31)
    corners = [5 * 64 + 3, 5 * 64 + 14, 20 * 64 + 12, 24 * 64 + 1, 15 * 64 + 60]
    pool = P.worker_pool(2)  # started (or reused) before the measured calls
    pids = pool.pids()
    assert os.getpid() not in pids and len(set(pids)) == 2
    serial = spent = 0
    for _ in range(3):
        here = _cpu_ticks(os.getpid())
        one = core.surface_coordinates(V, F, corners, workers=1)
        serial += _cpu_ticks(os.getpid()) - here
        before = {p: _cpu_ticks(p) for p in pids}
        two = core.surface_coordinates(V, F, corners, workers=2)
        assert P.worker_pool(2, start=False) is pool, "the pool was replaced: a worker failed"
        spent += sum(_cpu_ticks(p) - before[p] for p in pids)
        np.testing.assert_array_equal(one.vertices, two.vertices)
        np.testing.assert_array_equal(one.weights, two.weights)
    assert spent >= 0.4 * serial, (
        f"the worker processes spent {spent} ticks against {serial} for the serial runs: "
        "the propagations ran in the calling process"
    )


def test_progress_reaches_one_monotonically():
    V, F, *_ = tube(64, 31)
    seen = []
    corners = [5 * 64 + 3, 5 * 64 + 14, 20 * 64 + 12, 24 * 64 + 1, 15 * 64 + 60]
    core.surface_coordinates(V, F, corners, progress=seen.append, exact=True)
    assert seen and seen[-1] == 1.0
    assert all(0.0 <= a <= b <= 1.0 for a, b in zip(seen, seen[1:]))


@pytest.mark.parametrize("n,radius,rotation", [(8, 0.6, 0.0), (5, 0.5, 0.7), (6, 0.45, -1.2)])
def test_geodesic_polygon_places_corners_on_the_geodesic_circle(n, radius, rotation):
    """On the tube (flat development), corner k is the vertex nearest to exp_c(radius (cos a_k,
    sin a_k)), a_k = rotation + 2 pi k / n: each lies within half an edge diagonal of that point,
    at the stated distance, 2 pi / n apart, and turning the rotation turns them by as much."""
    V, F, th, y, dev, period = tube(96, 41)
    center = 20 * 96 + 10
    h = np.hypot(dev[1, 0] - dev[0, 0], y[96] - y[0])  # a cell's diagonal
    c = core.geodesic_polygon(V, F, center, radius, n, rotation=rotation, snap=True)
    c0 = core.geodesic_polygon(V, F, center, radius, n, rotation=0.0, snap=True)
    g = development_log_map(dev[[center]], dev[c], period)[0]
    g0 = development_log_map(dev[[center]], dev[c0], period)[0]
    assert np.abs(np.linalg.norm(g, axis=1) - radius).max() < h / 2
    ang = np.arctan2(g[:, 1], g[:, 0])
    step = np.angle(np.exp(1j * (np.roll(ang, -1) - ang)))
    assert np.abs(np.abs(step) - 2 * np.pi / n).max() < h / radius
    assert len({np.sign(s) for s in step}) == 1  # one way round
    turn = np.angle(np.exp(1j * (ang - np.arctan2(g0[:, 1], g0[:, 0]))))
    assert np.abs(np.abs(turn) - abs(np.angle(np.exp(1j * rotation)))).max() < h / radius + 1e-12


@pytest.mark.parametrize("planar", ["wachspress", "maximum_entropy"])
@pytest.mark.parametrize("tangent,exact", [("flatten", False), ("project", True)])
def test_correspondence_settings_reach_both_surfaces(planar, tangent, exact):
    """correspond(planar=, tangent=, exact=): the source weights are that kind in that mode, and the
    target is reconstructed in the same mode: on a flat pair (a sheet and a moved, remeshed copy)
    every source vertex lands on its image to 1e-9."""
    from test_references_reconstruction import _pinned_sheet

    xy = np.array([[-0.5, -0.45], [0.55, -0.5], [0.5, 0.5], [-0.1, 0.6], [-0.55, 0.2]])
    Vs, Fs, cs = _pinned_sheet(6, xy)
    Vt, Ft, ct = _pinned_sheet(9, xy)
    rot = np.array([[np.cos(0.3), -np.sin(0.3), 0], [np.sin(0.3), np.cos(0.3), 0], [0, 0, 1.0]])
    m = core.correspond(
        Vs, Fs, cs, Vt @ rot.T + [2.0, -1.0, 0.5], Ft, ct, planar=planar, tangent=tangent, exact=exact
    )
    ref = core.surface_coordinates(Vs, Fs, cs, planar=planar, tangent=tangent, exact=exact)
    np.testing.assert_array_equal(m.source_vertices, ref.vertices)
    np.testing.assert_allclose(m.weights, ref.weights, rtol=0, atol=0)
    image = Vs[m.source_vertices] @ rot.T + [2.0, -1.0, 0.5]
    assert np.abs(m.target_points - image).max() < 1e-9
    assert m.target_inside.all()


def test_correspondence_reconstructs_in_the_target_in_the_chosen_mode():
    """A rolled grid of planar rectangles is intrinsically flat; its development (columns a chord
    apart) is the source. With tangent="flatten" both gradient fields are exact, so every source
    vertex lands on its own image to 1e-9; the target's projection (the default mode) would move
    the points by ~1e-4 of an edge."""
    from core.mesh import shapes

    n, R = 31, 0.8
    V, F = shapes.grid(n, size=2.0)
    target = shapes.roll_onto_cylinder(V, R)
    dx = 2.0 / (n - 1)
    chord = 2 * R * np.sin(dx / (2 * R))
    source = V.copy()
    source[:, 0] = np.round((V[:, 0] + 1.0) / dx) * chord  # the target's development
    corners = [5 * n + 5, 5 * n + 25, 25 * n + 24, 25 * n + 6]
    m = core.correspond(source, F, corners, target, F, corners, tangent="flatten")
    err = np.linalg.norm(m.target_points - target[m.source_vertices], axis=1)
    assert len(err) > 300 and err.max() < 1e-9, err.max()


@pytest.mark.parametrize("tangent", ["project", "flatten"])
def test_coordinates_at_point_match_the_tubes_development(tangent):
    """The second scenario (one propagation from the point, its log map carried outwards) against
    the tube's development: lengths exact (1e-12); directions exact with flattening (2e-15
    measured), within 2e-4 rad when projecting (the tangent plane's distortion, as in the first
    scenario); inside exactly for the polygons around the point; the weights those of the
    closed-form gradient polygon."""
    from references import lengths_and_angles

    V, F, th, y, dev, period = tube(96, 41)
    tv = lambda j, k: k * 96 + j % 96  # noqa: E731
    p = tv(2, 20)
    polys = [
        [tv(-16, 12), tv(16, 10), tv(18, 28), tv(-16, 26)],
        [tv(-6, 14), tv(8, 15), tv(7, 27), tv(-5, 26)],
        [tv(10, 5), tv(20, 5), tv(20, 12), tv(10, 12)],
    ]
    pc = core.coordinates_at_point(V, F, p, polys, tangent=tangent)
    assert pc.inside.tolist() == [True, True, False]
    for k, poly in enumerate(polys):
        ref = development_log_map(dev[[p]], dev[poly], period)
        l1, a1 = lengths_and_angles(pc.gradient[k][None])
        l2, a2 = lengths_and_angles(ref)
        assert np.abs(l1 - l2).max() < 1e-12
        assert np.abs(np.angle(np.exp(1j * (a1 - a2)))).max() < (1e-11 if tangent == "flatten" else 5e-4)
        if pc.inside[k]:
            w = core.mean_value(ref)[0]
            assert np.abs(pc.weights[k] - w).max() < (1e-12 if tangent == "flatten" else 5e-5)


def test_coordinates_at_point_on_a_jittered_plane():
    """The second scenario's log map carries each vertex's angle outwards by interpolating along
    the edge its geodesic crosses (linear in the crossing point): exact on the tube's regular grid,
    an approximation on irregular triangles, growing with the distance. Against the plane's exact
    log map v - p: lengths to 1e-12; directions within 1.7e-7 rad measured for corners ~8 edges
    away (1e-5 asked), 4e-3 for corners ~16 edges away (1e-2 asked)."""
    from references import lengths_and_angles

    n = 41
    V, F = shapes.grid(n, 2.0, jitter=0.35, seed=12)
    vid = lambda i, j: i * n + j  # noqa: E731
    p = vid(20, 21)
    near = [vid(12, 14), vid(13, 30), vid(28, 28), vid(27, 13)]
    far = [vid(5, 6), vid(8, 33), vid(30, 36), vid(36, 12)]
    for tangent in ("project", "flatten"):
        pc = core.coordinates_at_point(V, F, p, [near, far], tangent=tangent)
        assert pc.inside.all()
        for k, (poly, tol) in enumerate(((near, 1e-5), (far, 1e-2))):
            ref = (V[poly, :2] - V[p, :2])[None]
            l1, a1 = lengths_and_angles(pc.gradient[k][None])
            l2, a2 = lengths_and_angles(ref)
            assert np.abs(l1 - l2).max() < 1e-12
            assert np.abs(np.angle(np.exp(1j * (a1 - a2)))).max() < tol
