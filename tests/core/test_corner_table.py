"""CornerTable's shortcuts against the constructions they stand in for, bit for bit:
``after_split`` (the table of a mesh after points were inserted, from the table before) against a
new table of the split mesh, for points inside faces, on interior and boundary edges, at vertices,
and several at once; ``normal_at`` against ``normals``; ``twins`` (and the Shooter's) against half-edge
twins found by sorting, written in the test."""

from __future__ import annotations

import numpy as np
import pytest

from core.corners.surface_point import SurfacePoint, insert_points
from core.mesh import shapes
from core.mesh.tables import CornerTable

ARRAYS = ("p", "a", "b", "la", "lb", "e1", "e2", "angle", "succ", "by_vertex", "vertex_start", "valence")


def _assert_same_table(got: CornerTable, want: CornerTable) -> None:
    assert got.n_vertices == want.n_vertices
    for name in ARRAYS + ("boundary_vertex",):
        g, w = getattr(got, name), getattr(want, name)
        assert g.shape == w.shape and g.dtype == w.dtype, name
        assert np.array_equal(g, w), name
    for g, w in zip(got.ring_angles(), want.ring_angles()):
        assert np.array_equal(g, w)


def _points(F: np.ndarray, rng, kinds: list[str]) -> list:
    pts = []
    for kind in kinds:
        t = int(rng.integers(len(F)))
        if kind == "face":
            b = rng.dirichlet([4.0, 4.0, 4.0])
        elif kind == "edge":
            w = rng.uniform(0.3, 0.7)
            b = np.array([w, 1 - w, 0.0])
        else:  # at a vertex
            b = np.array([1.0, 0.0, 0.0])
        pts.append(SurfacePoint(t, b))
    return pts


@pytest.mark.parametrize("kinds", [["face"], ["edge"], ["vertex"], ["face", "edge", "face"], ["face"] * 6])
def test_a_split_table_equals_a_new_table_of_the_split_mesh(kinds):
    V, F = shapes.height_field("paraboloid", 31)
    rng = np.random.default_rng(len(kinds) * 7 + len(kinds[0]))
    for _ in range(5):
        ins = insert_points(V, F, _points(F, rng, kinds))
        got = CornerTable.after_split(CornerTable(V, F), ins.vertices, ins.faces)
        _assert_same_table(got, CornerTable(ins.vertices, ins.faces))


def test_a_split_on_the_boundary_keeps_the_boundary_corners():
    """A point on a boundary edge of the sheet: the new vertex is a boundary vertex, its two
    corners' successors end there (-1), as a new table says."""
    V, F = shapes.height_field("paraboloid", 11)
    ct = CornerTable(V, F)
    c = int(np.flatnonzero(ct.succ < 0)[0])  # corner whose edge p->b is on the boundary
    t, k = divmod(c, 3)
    b = np.zeros(3)
    b[k], b[(k + 2) % 3] = 0.4, 0.6  # on the edge p -> b of that corner
    ins = insert_points(V, F, [SurfacePoint(t, b)])
    new = int(ins.index[0])
    assert new == len(V)  # a new vertex, not an existing one
    got = CornerTable.after_split(ct, ins.vertices, ins.faces)
    _assert_same_table(got, CornerTable(ins.vertices, ins.faces))
    assert got.boundary_vertex[new]


def test_a_split_of_a_real_mesh_region_equals_a_new_table(shared_mesh):
    from core.mesh.triangulation import triangulate

    V, polys = shared_mesh("spot.obj")
    F = triangulate(polys, V)[0]
    rng = np.random.default_rng(3)
    ins = insert_points(V, F, _points(F, rng, ["face", "edge", "face"]))
    got = CornerTable.after_split(CornerTable(V, F), ins.vertices, ins.faces)
    _assert_same_table(got, CornerTable(ins.vertices, ins.faces))


def test_a_mesh_that_is_not_a_split_of_the_table_is_refused():
    V, F = shapes.height_field("paraboloid", 11)
    with pytest.raises(ValueError, match="split mesh"):
        CornerTable.after_split(CornerTable(V, F), V, F[:-1])


@pytest.mark.parametrize("kind", ["paraboloid", "saddle"])
def test_the_normal_at_a_vertex_is_the_normals_row(kind):
    V, F = shapes.height_field(kind, 15)
    ct = CornerTable(V, F)
    N = ct.normals()
    got = np.array([ct.normal_at(v) for v in range(len(V))])
    assert np.array_equal(got, N)


def _sorted_twins(F: np.ndarray, m: int) -> np.ndarray:
    """(3T,) the twin of half-edge 3 t + k (F[t, k] -> F[t, k+1]) found by sorting the half-edges'
    (from, to) keys and looking up (to, from), -1 where none: written here, apart from core."""
    he = np.stack([F, np.roll(F, -1, axis=1)], -1).reshape(-1, 2)
    key = he[:, 0] * m + he[:, 1]
    order = np.argsort(key)
    want = he[:, 1] * m + he[:, 0]
    pos = np.clip(np.searchsorted(key[order], want), 0, len(key) - 1)
    return np.where(key[order][pos] == want, order[pos], -1)


def test_twins_from_the_corner_table_are_the_sorted_half_edges_twins(shared_mesh):
    from core.exp_map.shooter import Shooter
    from core.mesh.triangulation import triangulate

    V, F = shapes.height_field("peaks", 21)
    Vs, polys = shared_mesh("spot.obj")
    for VV, FF in ((V, F), (Vs, triangulate(polys, Vs)[0])):
        ct = CornerTable(VV, FF)
        want = _sorted_twins(FF, len(VV))
        assert (want < 0).any() or VV is Vs  # the sheet has a boundary
        assert np.array_equal(ct.twins(), want)
        assert np.array_equal(Shooter(VV, FF, ct).twin, want)
        assert np.array_equal(Shooter(VV, FF).twin, want)
