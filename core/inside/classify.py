"""The inside of a surface polygon: which mesh vertices it holds (the refusals when its sides bound
no disc are in :mod:`core.inside.injectivity`).

A vertex is inside when its gradient polygon (exp_p^{-1} of the corners) winds around the origin
(Rustamov 2010, section 4) *and* the polygon's traced geodesic sides enclose it
(:mod:`core.inside.sides`). The second construction selects the polygon's own piece among the vertices
that wind (beyond a thin part, far vertices can wind too) and checks the first: an enclosed vertex
whose gradient polygon does not wind, away from the sides, is refused, never returned.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..exp_map.frames import TangentFrames
from ..exp_map.log_map import Candidates, exp_map_inverse, first_segments
from ..mesh.tables import connected_components, face_edges, index_mask
from ..region.local import LocalDistances
from .sides import distance_to_sides, enclosed, trace_sides
from .winding import on_boundary, winding_number


@dataclass
class InsideSet:
    """The vertices inside or on the polygon, with their gradient polygons.

    ``vertices`` (r,) region-local indices; ``gradient`` (r, n, 2) tangent
    coordinates and ``gradient3`` (r, n, 3) the same vectors in space; ``segment_corner``,
    ``segment_phi`` (r, n) the first segment of each geodesic (corner of the corner table it leaves
    through, angle in it); ``frames`` the tangent frames; ``orientation`` +1 or -1 (the winding
    sign of the majority); ``winding`` (r,) each vertex's winding sign.
    """

    vertices: np.ndarray
    gradient: np.ndarray
    gradient3: np.ndarray
    segment_corner: np.ndarray
    segment_phi: np.ndarray
    frames: TangentFrames
    orientation: int
    winding: np.ndarray
    #: region-local vertices that see the corners the wrong way (winding -orientation, or |winding| >= 2)
    #: next to the polygon's own inside (not only through a corner), and their windings
    wrong: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    wrong_winding: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: region-local inside vertices next to which a corner's shortest geodesic switches sides (its cut
    #: locus meets the inside's rim: the sides wind around a tube-like part), and that corner (local)
    cut: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    cut_corner: int = -1
    #: region-local vertices enclosed by the inside set but not in it (a hole: the inside of a
    #: polygon is a disc, so their gradient polygons are wrong)
    holes: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    #: region-local vertices the traced sides enclose, away from them, that the winding does not
    #: put inside (the two constructions disagree: refused)
    disagree: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    #: the traced sides (:class:`~core.inside.sides.TracedSide`), when the classification traced them
    sides: list | None = None
    #: the polygon's centre (region-local vertex minimising sum_i d_i^2) and its gradient polygon (n, 2)
    reference: int = -1
    reference_gradient: np.ndarray | None = None


def classify_inside(
    local: LocalDistances,
    tangent: str,
    prefilter: bool = True,
    trace: bool = True,
    _traced: tuple | None = None,
    *,
    log_maps: dict | None = None,
    workers: int | None = 1,
) -> InsideSet | None:
    """exp^-1 and the inside test on a region's distances: the vertices whose gradient polygon
    winds around the origin (or lies on it), connected through such vertices to a corner or (with
    ``trace``) to a vertex the polygon's traced sides enclose; with ``trace``, what the sides
    enclose is also checked against the winding (``disagree``).

    ``log_maps``: a dict kept by the caller for calls on the same ``local`` (an untraced pass,
    then the traced one): the gradient polygons are computed once in it, per tangent mode and
    prefilter. ``workers``: the sides' paths run on the worker pool when it runs (not 1).

    Returns None when the interior reaches where the distances stop (the region must grow).
    Injectivity is checked once the distances are certified (:func:`refuse_non_injective`).
    """
    corners = local.corners
    if log_maps is None:
        log_maps = {}
    key = (tangent, bool(prefilter))
    if key not in log_maps:
        log_maps[key] = _log_map(local, tangent, prefilter)
    total, bound, reached, cand, frames, fs, g, onb, w, k0, o = log_maps[key]
    m = len(local.region.vertices)
    flag = index_mask(m, np.r_[cand[onb | (w == o)], corners])
    known, pos = index_mask(m, cand), np.full(m, -1)
    pos[cand] = np.arange(len(cand))
    ee = face_edges(local.region.faces)
    enc = sides = traced = None
    if trace:
        traced = _traced or _traced_enclosure(local, ee, total, reached, bound, workers)
        if traced is None or (traced[1].inside & ~reached).any():
            return None
        sides, enc = traced
        if prefilter and ((enc.inside | enc.cut_off) & reached & ~known).any():
            return classify_inside(local, tangent, False, True, traced, log_maps=log_maps, workers=workers)
    inside_local = _own_component(ee, flag, corners, enc)
    holes, longest = _holes_off_the_sides(local, ee, inside_local, total, pos, g)
    disagree = _disagreement(local, enc, sides, inside_local, holes, longest)
    rows = pos[np.flatnonzero(inside_local)]
    if (rows < 0).any():
        return None
    # inside must not touch a vertex whose distances are unknown (reach further), nor one
    # the prefilter skipped (the bound was too tight there: classify them all)
    edge_out = inside_local[ee[:, 0]] & ~inside_local[ee[:, 1]]
    if (edge_out & ~reached[ee[:, 1]]).any():
        return None
    if prefilter and (edge_out & ~known[ee[:, 1]]).any():
        return classify_inside(local, tangent, False, trace, traced, log_maps=log_maps, workers=workers)
    gradients = _Gradients(cand, local.dist[cand], frames, fs, g, onb, w, k0, o, pos)
    return _inside_set(local, gradients, ee, inside_local, edge_out, known, holes, disagree, sides)


def _log_map(local: LocalDistances, tangent: str, prefilter: bool) -> tuple:
    """The candidates (:func:`_candidates`) and their gradient polygons: (total, bound, reached,
    cand, frames, first segments, g, on a side, rounded windings, the centre's row, orientation)."""
    ct, dist = local.ct, local.dist
    total, bound, reached, cand = _candidates(local, prefilter)
    frames = TangentFrames(ct, tangent)
    fs = first_segments(ct, dist, cand)
    g = exp_map_inverse(ct, frames, dist, cand, fs)
    onb = on_boundary(g, dist[cand])
    w = np.rint(winding_number(g))
    k0, o = _orientation(dist[cand], w)
    return total, bound, reached, cand, frames, fs, g, onb, w, k0, o


@dataclass
class _Gradients:
    """The candidates' gradient polygons: ``cand`` (k,) region-local vertices, ``d`` (k, n) their
    distances to the corners, ``frames`` the tangent frames, ``fs`` the first segments, ``g`` (k, n, 2),
    ``onb`` (k,) on a side, ``w`` (k,) rounded winding numbers, ``k0`` the centre's row, ``o`` the
    orientation, ``pos`` (m,) each region-local vertex's row or -1."""

    cand: np.ndarray
    d: np.ndarray
    frames: TangentFrames
    fs: Candidates
    g: np.ndarray
    onb: np.ndarray
    w: np.ndarray
    k0: int
    o: int
    pos: np.ndarray


def _inside_set(
    local, gr: _Gradients, ee, inside_local, edge_out, known, holes, disagree, sides
) -> InsideSet:
    """The :class:`InsideSet` of ``inside_local`` (m,) bool, with what its rim sees: the vertices
    next to it that wind the wrong way and the corner whose cut locus meets it."""
    m, corners = len(inside_local), local.corners
    rows = gr.pos[np.flatnonzero(inside_local)]
    # vertices seeing the corners the wrong way next to the inside proper (a corner alone does not
    # join them: a vertex beyond a thin part that touches a corner is not the polygon's)
    bad = index_mask(m, gr.cand[~gr.onb & (gr.w != gr.o) & (gr.w != 0)])
    wrong = np.unique(ee[edge_out & ~index_mask(m, corners)[ee[:, 0]] & bad[ee[:, 1]], 1])
    cut, cut_corner = _cut_locus_rim(ee[edge_out & known[ee[:, 1]]], gr.pos, gr.g, gr.d, local.h, corners)
    return InsideSet(
        vertices=np.flatnonzero(inside_local),
        gradient=gr.g[rows],
        gradient3=gr.frames.lift(gr.cand[rows][:, None], gr.g[rows]),
        segment_corner=gr.fs.corner[rows],
        segment_phi=gr.fs.phi[rows],
        frames=gr.frames,
        orientation=gr.o,
        winding=gr.w[rows],
        wrong=wrong,
        wrong_winding=gr.w[gr.pos[wrong]],
        cut=cut,
        cut_corner=cut_corner,
        holes=holes,
        disagree=disagree,
        sides=sides,
        reference=int(gr.cand[gr.k0]),
        reference_gradient=gr.g[gr.k0],
    )


def _own_component(ee: np.ndarray, flag: np.ndarray, corners: np.ndarray, enc) -> np.ndarray:
    """(m,) bool: the polygon's own winding vertices among ``flag`` (m,) bool, those connected through
    winding vertices to a corner or to a vertex the traced sides ``enc`` enclose or pass through
    (beyond a thin part, far vertices wind too)."""
    lab = connected_components(len(flag), ee[flag[ee[:, 0]] & flag[ee[:, 1]]])
    anchor = corners
    if enc is not None:
        anchor = np.r_[corners, np.flatnonzero(flag & (enc.inside | enc.on_curve | enc.cut_off))]
    return flag & np.isin(lab, lab[anchor])


def _orientation(d: np.ndarray, w: np.ndarray) -> tuple[int, int]:
    """(the candidate nearest the polygon's centre, the polygon's winding sign): the one the centre
    sees (the vertex minimising sum_i d_i^2 of its distances ``d`` (k, n), where the log map is best
    behaved), not a vote of the windings ``w`` (k,) that vertices beyond a thin part could swing."""
    k0 = int(np.argmin((d**2).sum(1)))
    return k0, int(w[k0]) if abs(w[k0]) == 1 else (1 if (w > 0).sum() >= (w < 0).sum() else -1)


def _candidates(local: LocalDistances, prefilter: bool):
    """(sum of distances to the corners (m,), its bound, reached (m,) bool, the candidate vertices):
    the sum is convex inside the polygon's regular ball, so it peaks at a corner; no vertex above
    that (plus a margin) can be inside, and ``prefilter`` skips them cheaply."""
    total = local.dist.sum(1)
    bound = 1.05 * local.corner_distances.sum(1).max() + 2 * len(local.corners) * local.h
    reached = np.isfinite(total) & (local.ct.valence > 0)
    cand = np.flatnonzero(reached & (total <= bound)) if prefilter else np.flatnonzero(reached)
    return total, bound, reached, cand


def _holes_off_the_sides(local: LocalDistances, ee, inside_local, total, pos, g):
    """(the holes of the inside (k,), each vertex's longest edge (m,)). A vertex the inside encloses
    that lies on a side (within SIDE_SNAP edges in its tangent plane: a side passing by a cone
    point, the discrete log map putting it just outside) is on the polygon, not a hole in it: it is
    added to ``inside_local``; the other holes are refused (refuse_non_injective)."""
    m = len(inside_local)
    holes = _enclosed(m, ee, inside_local, total, local.corners)
    RV = local.region.vertices
    longest = np.zeros(m)
    np.maximum.at(longest, ee[:, 0], np.sqrt(((RV[ee[:, 0]] - RV[ee[:, 1]]) ** 2).sum(1)))
    hp = pos[holes]
    near = np.zeros(len(holes), dtype=bool)
    ok = hp >= 0
    near[ok] = _distance_to_sides(g[hp[ok]]) <= SIDE_SNAP * longest[holes[ok]]
    inside_local[holes[near]] = True
    return holes[~near], longest


def _traced_enclosure(
    local: LocalDistances, ee: np.ndarray, total: np.ndarray, reached: np.ndarray, bound: float, workers
) -> tuple | None:
    """(traced sides, :class:`~core.inside.sides.Enclosure`) of the polygon on its region, or None when
    a side's length is not known there yet."""
    n = len(local.corners)
    L = local.corner_distances[(np.arange(n) + 1) % n, np.arange(n)]
    if not np.isfinite(L).all():
        return None
    sides = trace_sides(local.region, local.dist, local.corners, L, workers)
    m = len(local.region.vertices)
    enc = enclosed(local.region, sides, _outside_seeds(m, ee, total, reached, bound))
    enc.inside &= local.ct.valence > 0
    return sides, enc


def _disagreement(
    local: LocalDistances, enc, sides: list, inside: np.ndarray, holes: np.ndarray, longest: np.ndarray
) -> np.ndarray:
    """Region-local vertices the traced sides enclose that the winding leaves out (not holes, which
    are refused on their own), away from the sides (SIDE_SNAP of its longest edge) and from the
    corners (two edges: there the direction to a corner is the log map's least certain). Empty
    without traced sides (``enc`` None)."""
    if enc is None:
        return np.zeros(0, np.int64)
    apart = np.flatnonzero(enc.inside & ~inside)
    apart = apart[~np.isin(apart, holes)]
    far = local.dist[apart].min(1) > 2 * longest[apart] if len(apart) else np.zeros(0, bool)
    off = distance_to_sides(local.region.vertices[apart], sides) > SIDE_SNAP * longest[apart]
    return apart[far & off]


#: a vertex enclosed by the inside whose origin lies this many of its longest edges (or less) from
#: a side of its gradient polygon is on the polygon's side (the discrete log map's tolerance), not
#: a hole
SIDE_SNAP = 0.5


def _distance_to_sides(g: np.ndarray) -> np.ndarray:
    """(q, n, 2) gradient polygons -> (q,) distance from the origin to their nearest side."""
    a, b = g, np.roll(g, -1, axis=1)
    ab = b - a
    t = np.clip(-(a * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300), 0.0, 1.0)
    return np.sqrt(((a + t[..., None] * ab) ** 2).sum(-1)).min(1, initial=np.inf)


def _enclosed(
    m: int, ee: np.ndarray, inside: np.ndarray, total: np.ndarray, corners: np.ndarray
) -> np.ndarray:
    """Vertices not in ``inside`` (m,) bool that cannot reach the exterior without crossing it:
    holes in the inside set. The exterior is what reaches the region's rim (its boundary edges,
    mesh holes included) or, on a closed region (a whole closed surface), the vertex farthest from
    the corners (``total`` (m,) the sum of its distances to them). An enclosed piece next to a
    corner is the exterior wedge at that corner pinched off by the mesh (the inside is one vertex
    thin there, and the corner itself counts as inside), not a hole. ``ee`` (3t, 2) the region's
    directed face edges. Returns (k,) region-local indices."""
    und = np.sort(ee, axis=1)
    key = und[:, 0] * m + und[:, 1]
    _, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
    out = ~inside
    seed = np.zeros(m, dtype=bool)
    seed[und[cnt[inv] == 1].ravel()] = True
    far = np.where(out & np.isfinite(total), total, -np.inf)
    if np.isfinite(far.max()):
        seed[int(np.argmax(far))] = True
    is_corner = np.zeros(m, dtype=bool)
    is_corner[corners] = True
    seed[ee[is_corner[ee[:, 0]], 1]] = True
    lab = connected_components(m, ee[out[ee[:, 0]] & out[ee[:, 1]]])
    open_ = np.isin(lab, lab[seed & out])
    return np.flatnonzero(out & ~open_)


def _outside_seeds(
    m: int, ee: np.ndarray, total: np.ndarray, reached: np.ndarray, bound: float
) -> np.ndarray:
    """(m,) bool: region vertices certainly outside the polygon, from which its outside is found.

    The region's rim (boundary edges) where the sum of distances to the corners exceeds ``bound``
    (it peaks at a corner inside an injective polygon) or is unknown; the whole rim when no rim
    vertex is that far; on a closed region, the vertex farthest from the corners. Holes of the mesh
    within the polygon are so not taken for its outside."""
    und = np.sort(ee, axis=1)
    key, cnt = np.unique(und[:, 0] * m + und[:, 1], return_counts=True)
    rim = np.zeros(m, dtype=bool)
    rim[np.r_[key[cnt == 1] // m, key[cnt == 1] % m]] = True
    far = rim & (~reached | (total > bound))
    if far.any():
        return far
    if rim.any():
        return rim
    seed = np.zeros(m, dtype=bool)
    t = np.where(reached, total, -np.inf)
    if np.isfinite(t.max()):
        seed[int(np.argmax(t))] = True
    return seed


#: a frame-free angle between two gradient vectors that changes by more than this across one edge
#: is a jump (a cut locus), not the smooth change of the log map (at most ~2 h / d per edge; pairs
#: with a corner closer than CUT_MIN_EDGES edges are not read)
CUT_JUMP = np.pi / 2
CUT_MIN_EDGES = 4.0


def _cut_locus_rim(
    edges: np.ndarray, pos: np.ndarray, g: np.ndarray, d: np.ndarray, h: float, corners: np.ndarray
) -> tuple[np.ndarray, int]:
    """Where the inside set ends at a cut locus instead of at a side.

    The inside of an injective polygon is bounded by its sides: across every edge (u inside, v just
    outside) the log map changes smoothly, the origin crossing a side of the gradient polygon. Where
    a corner's shortest geodesic switches to the other way around a tube-like part, its gradient
    vector jumps instead: the winding there changes without any side being crossed, and the
    polygon's sides wind around the part and bound no disc. Detected by the signed angle between
    consecutive gradient vectors (frame-free, so u's and v's tangent frames need not agree).
    ``edges`` (e, 2) region-local (inside, outside) pairs, ``pos`` local -> row of ``g`` (q, n, 2)
    and ``d`` (q, n). Returns the inside vertices at such a jump and the corner (local) involved.
    """
    if len(edges) == 0:
        return np.zeros(0, np.int64), -1
    is_corner = np.zeros(len(pos), dtype=bool)
    is_corner[corners] = True
    edges = edges[~is_corner[edges[:, 0]] & ~is_corner[edges[:, 1]]]
    a, b = pos[edges[:, 0]], pos[edges[:, 1]]
    ga, gb = g[a], g[b]

    def pair_angle(x):
        y = np.roll(x, -1, axis=1)
        return np.arctan2(x[..., 0] * y[..., 1] - x[..., 1] * y[..., 0], (x * y).sum(-1))

    jump = np.abs(np.angle(np.exp(1j * (pair_angle(ga) - pair_angle(gb)))))  # wrapped to [0, pi]
    far = np.minimum(d[a], d[b]) >= CUT_MIN_EDGES * h
    far = far & np.roll(far, -1, axis=1)  # both corners of the pair far enough
    # a side crossing can coincide with a jump (a bump's cut locus reaching the rim): only a
    # vertex whose origin lies well inside its gradient polygon, far from every side, ends the
    # inside without a side there
    p, q = ga, np.roll(ga, -1, axis=1)
    t = np.clip(-(p * (q - p)).sum(-1) / np.maximum(((q - p) ** 2).sum(-1), 1e-300), 0.0, 1.0)
    off_sides = np.linalg.norm(p + t[..., None] * (q - p), axis=-1).min(1) > CUT_MIN_EDGES * h
    hit = (jump > CUT_JUMP) & far & off_sides[:, None]
    rows = hit.any(1)
    if not rows.any():
        return np.zeros(0, np.int64), -1
    # the corner the jumping pairs share most: pair (i, i+1) jumps when corner i or i+1 switches
    k = np.flatnonzero(hit) % hit.shape[1]
    votes = np.bincount(np.r_[k, (k + 1) % hit.shape[1]], minlength=hit.shape[1])
    return np.unique(edges[rows, 0]), int(np.argmax(votes))
