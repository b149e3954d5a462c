"""The inside of a surface polygon: which mesh vertices it holds, and the refusals when its sides
bound no disc.

A vertex is inside when its gradient polygon (exp_p^{-1} of the corners) winds around the origin
(Rustamov 2010, section 4) *and* the polygon's traced geodesic sides enclose it
(:mod:`core.inside.sides`). The second construction selects the polygon's own piece among the vertices
that wind (beyond a thin part, far vertices can wind too) and checks the first: an enclosed vertex
whose gradient polygon does not wind, away from the sides, is refused, never returned.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import MeshError, PolygonError, format_vertices
from ..exp_map.frames import TangentFrames
from ..exp_map.log_map import exp_map_inverse, first_segments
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
) -> InsideSet | None:
    """exp^-1 and the inside test on a region's distances: the vertices whose gradient polygon
    winds around the origin (or lies on it), connected through such vertices to a corner or (with
    ``trace``) to a vertex the polygon's traced sides enclose; with ``trace``, what the sides
    enclose is also checked against the winding (``disagree``).

    Returns None when the interior reaches where the distances stop (the region must grow).
    Injectivity is checked once the distances are certified (:func:`refuse_non_injective`).
    """
    ct, dist, corners = local.ct, local.dist, local.corners
    total, bound, reached, cand = _candidates(local, prefilter)
    frames = TangentFrames(ct, tangent)
    fs = first_segments(ct, dist, cand)
    g = exp_map_inverse(ct, frames, dist, cand, fs)
    onb = on_boundary(g, dist[cand])
    w = np.rint(winding_number(g))
    k0, o = _orientation(dist[cand], w)
    m = len(local.region.vertices)
    flag = index_mask(m, np.r_[cand[onb | (w == o)], corners])
    known, pos = index_mask(m, cand), np.full(m, -1)
    pos[cand] = np.arange(len(cand))
    ee = face_edges(local.region.faces)
    enc = sides = traced = None
    if trace:
        traced = _traced or _traced_enclosure(local, ee, total, reached, bound)
        if traced is None or (traced[1].inside & ~reached).any():
            return None
        sides, enc = traced
        if prefilter and ((enc.inside | enc.cut_off) & reached & ~known).any():
            return classify_inside(local, tangent, prefilter=False, trace=True, _traced=traced)
    # the polygon's own winding vertices: those connected, through winding vertices, to a corner or
    # to a vertex the traced sides enclose or pass through (beyond a thin part, far ones wind too)
    lab = connected_components(m, ee[flag[ee[:, 0]] & flag[ee[:, 1]]])
    anchor = corners
    if enc is not None:
        anchor = np.r_[corners, np.flatnonzero(flag & (enc.inside | enc.on_curve | enc.cut_off))]
    inside_local = flag & np.isin(lab, lab[anchor])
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
        return classify_inside(local, tangent, prefilter=False, trace=trace, _traced=traced)
    # vertices seeing the corners the wrong way next to the inside proper (a corner alone does not
    # join them: a vertex beyond a thin part that touches a corner is not the polygon's)
    bad = index_mask(m, cand[~onb & (w != o) & (w != 0)])
    wrong = np.unique(ee[edge_out & ~index_mask(m, corners)[ee[:, 0]] & bad[ee[:, 1]], 1])
    cut, cut_corner = _cut_locus_rim(ee[edge_out & known[ee[:, 1]]], pos, g, dist[cand], local.h, corners)
    sign = w[rows]
    return InsideSet(
        vertices=np.flatnonzero(inside_local),
        gradient=g[rows],
        gradient3=frames.lift(cand[rows][:, None], g[rows]),
        segment_corner=fs.corner[rows],
        segment_phi=fs.phi[rows],
        frames=frames,
        orientation=o,
        winding=sign,
        wrong=wrong,
        wrong_winding=w[pos[wrong]],
        cut=cut,
        cut_corner=cut_corner,
        holes=holes,
        disagree=disagree,
        sides=sides,
        reference=int(cand[k0]),
        reference_gradient=g[k0],
    )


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
    local: LocalDistances, ee: np.ndarray, total: np.ndarray, reached: np.ndarray, bound: float
) -> tuple | None:
    """(traced sides, :class:`~core.inside.sides.Enclosure`) of the polygon on its region, or None when
    a side's length is not known there yet."""
    n = len(local.corners)
    L = local.corner_distances[(np.arange(n) + 1) % n, np.arange(n)]
    if not np.isfinite(L).all():
        return None
    sides = trace_sides(local.region, local.dist, local.corners, L)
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


def crossing_sides(g: np.ndarray) -> np.ndarray:
    """(q, n, 2) planar polygons -> (q,) index of the first pair of non-adjacent sides that cross
    properly (into the pairs of :func:`side_pairs`), -1 where the polygon is simple."""
    g = np.asarray(g, dtype=np.float64)
    n = g.shape[1]
    if n < 4 or len(g) == 0:
        return np.full(len(g), -1)
    i, j = side_pairs(n)
    a, b, c, d = g[:, i], g[:, (i + 1) % n], g[:, j], g[:, (j + 1) % n]

    def cr(o, p, q):
        return (p[..., 0] - o[..., 0]) * (q[..., 1] - o[..., 1]) - (p[..., 1] - o[..., 1]) * (
            q[..., 0] - o[..., 0]
        )

    tol = (1e-9 * (g**2).sum(-1).max(1)) ** 2
    hit = (cr(a, b, c) * cr(a, b, d) < -tol[:, None]) & (cr(c, d, a) * cr(c, d, b) < -tol[:, None])
    return np.where(hit.any(1), np.argmax(hit, axis=1), -1)


def side_pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    """The (i, j) pairs of non-adjacent sides of an n-gon (side i: vertex i to i+1)."""
    i, j = np.triu_indices(n, 2)
    keep = (j - i) % n != n - 1  # sides n-1 and 0 are adjacent
    return i[keep], j[keep]


#: a polygon whose isoperimetric quotient 4 pi A / P^2 is below this has no area to speak of (a
#: 1 x 1000 rectangle has 3e-3): its corners are (nearly) on one geodesic
DEGENERATE_QUOTIENT = 1e-3


def refuse_degenerate(local: LocalDistances, inside: InsideSet) -> None:
    """Raise :class:`PolygonError` when the corners are (nearly) collinear: the polygon as its
    centre sees it (the gradient polygon at the vertex minimising sum_i d_i^2, which preserves the
    distances to the corners) has next to no area for its perimeter. Its coordinates would be
    erratic (the sides overlap, the inside is a strip of rounding)."""
    g = inside.reference_gradient
    if g is None:
        return
    g1 = np.roll(g, -1, axis=0)
    area = 0.5 * abs(float((g[:, 0] * g1[:, 1] - g[:, 1] * g1[:, 0]).sum()))
    perimeter = float(np.sqrt(((g1 - g) ** 2).sum(1)).sum())
    if not 4 * np.pi * area >= DEGENERATE_QUOTIENT * perimeter**2:
        names = local.region.to_global[local.corners]
        raise PolygonError(
            f"the corners are (nearly) collinear: the polygon on corners {format_vertices(names, limit=12)} "
            "has an area of "
            f"{area:.3g} for a perimeter of {perimeter:.3g} (it would need at least "
            f"{DEGENERATE_QUOTIENT * perimeter**2 / (4 * np.pi):.3g}); pick corners that span an area, not "
            "a line"
        )


def refuse_non_injective(local: LocalDistances, inside: InsideSet) -> None:
    """Raise :class:`PolygonError` when the corner order crosses itself (most inside vertices see
    two sides of their gradient polygon cross, or vertices next to the inside wind twice), or when
    vertices next to the polygon's own inside see the corners in reverse order (its sides do not
    bound a unique region). Only meaningful on certified distances."""
    to_global = local.region.to_global
    names = to_global[local.corners]
    n = len(names)
    # a crossing order is seen as crossing chords by (nearly) every inside vertex; a strongly curved
    # part (a tip the polygon surrounds) bends the sides so that some vertices see chords cross too,
    # so the majority decides
    pair = crossing_sides(inside.gradient)
    crossed = pair >= 0
    twice = inside.wrong[np.abs(inside.wrong_winding) >= 2]
    if crossed.mean() > 0.5 or len(twice):
        if crossed.any():
            i, j = side_pairs(n)
            k = int(np.bincount(pair[crossed]).argmax())
            i, j = int(i[k]), int(j[k])
            where = (
                f"the side from corner {int(names[i])} to {int(names[(i + 1) % n])} crosses the side from "
                f"corner {int(names[j])} to {int(names[(j + 1) % n])}"
            )
        else:
            where = f"vertices {format_vertices(to_global[twice])} lie inside it twice"
        raise PolygonError(
            f"the corner order crosses itself: {where} (corners in the order given: "
            f"{format_vertices(names, limit=12)}); "
            "list the corners in order around the polygon, each next to its neighbours"
        )
    if len(inside.holes):
        _refuse_hole(local, inside)
    if len(inside.cut):
        raise PolygonError(
            "the polygon is too large to be injective: the shortest geodesics from corner "
            f"{int(names[inside.cut_corner])} switch to another way around (a bump, a tube-like part such "
            "as a "
            f"limb, or a hole) next to vertices {format_vertices(to_global[inside.cut])} inside it, away "
            "from every side: "
            "that corner's cut locus crosses the polygon (its sides may wind around the part), so they bound "
            "no disc; pick corners closer together, all on one side of that part"
        )
    if len(inside.wrong):
        # name the corner next to the wrong-way vertices (their nearest corner, the most common one)
        near = np.argmin(local.dist[inside.wrong], axis=1)
        c = int(np.bincount(near, minlength=n).argmax())
        raise PolygonError(
            "the polygon is too large to be injective: its geodesic sides do not bound a unique "
            "region (it wraps around the surface, or around a thin or sharp part: "
            f"{len(inside.wrong)} vertices next to its inside, near corner {int(names[c])} (vertices "
            f"{format_vertices(to_global[inside.wrong[near == c]])}), see the corners in reverse order), so "
            "no unique centre "
            "of mass exists; pick corners closer together or away from that part"
        )
    if len(inside.disagree):
        raise PolygonError(
            f"the polygon is too large to be injective: its geodesic sides enclose {len(inside.disagree)} "
            "vertices "
            f"(e.g. {format_vertices(to_global[inside.disagree])}) from which the directions to the corners "
            "do not go around "
            "it (its sides wind around a part of the surface, or the mesh folds there); pick corners closer "
            "together, away from thin parts and folds"
        )


def _refuse_hole(local: LocalDistances, inside: InsideSet) -> None:
    """Vertices enclosed by the inside but not in it: a face folded over next to them (the mesh's
    defect: name it and its fix) or a corner's cut locus inside the polygon (too large)."""
    F, V, g = local.region.faces, local.region.vertices, local.region.to_global
    hole = inside.holes
    near = np.isin(F, hole).any(1)
    near = np.isin(F, np.unique(F[near])).any(1)  # the hole's faces and their neighbours
    nrm = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    turned = ((nrm[:, None, :] * inside.frames.normal[F]).sum(-1) <= 0).any(1)
    fold = np.flatnonzero(near & turned)
    where = format_vertices(g[hole])
    if len(fold):
        f = int(fold[0])
        P = V[F[f]]
        a, b = P - np.roll(P, 1, axis=0), np.roll(P, -1, axis=0) - P
        ang = np.degrees(
            np.arccos(np.clip((-a * b).sum(1) / np.sqrt((a * a).sum(1) * (b * b).sum(1)), -1, 1))
        )
        # the sliver's thickness: Degenerate Dissolve removes it at a Merge Distance above that
        thick = np.linalg.norm(nrm[f]) / np.sqrt((b * b).sum(1)).max()
        raise MeshError(
            f"a face inside the polygon is folded over onto its neighbours (the triangle on vertices "
            f"{format_vertices(g[F[f]])}, angles {', '.join(f'{x:.1f}' for x in ang)} degrees, {thick:.2g} "
            "thick): the "
            f"directions to the corners at vertices {where} next to it are not defined, so the polygon would "
            "have a hole there; select those vertices and run Mesh > Clean Up > Degenerate Dissolve with a "
            f"Merge Distance of about {2 * thick:.2g}, or move the polygon off the fold"
        )
    raise PolygonError(
        f"the polygon is too large to be injective: vertices {where} inside it see the corners in another "
        "order than the rest (a corner's cut locus crosses the polygon), so its sides bound no disc; pick "
        "corners closer together"
    )
