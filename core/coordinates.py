"""Surface barycentric coordinates (Rustamov 2010): the public entry points.

:class:`SurfacePolygon` keeps the validated local region, its exact distance fields and geodesic
solver, so that coordinates of every kind, reconstructions and sides are computed from one
preprocessing (the paper's first scenario: fixed polygon, many points).
:func:`coordinates_at_point` is the second scenario: one propagation from a point, then O(n) per
polygon.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from .center_of_mass import CenterOfMassSolver, SurfacePoints
from .errors import MeshError, PolygonError, SurfaceCoordsError, UndefinedCoordinatesError
from .exp_map import (TANGENT_MODES, Shooter, TangentFrames, exp_map_inverse, first_segments, log_map,
                      refine_by_shooting)
from .geodesic import GeodesicSolver
from .inputs import _as_array, as_angle, as_choice, as_corner_list, as_count, as_index, as_length, as_vertices
from .mesh import _fmt, connected_components, extract_region, face_edges, faces_near, index_mask
from .triangulation import triangulate
from .planar import PLANAR_KINDS, planar_coordinates
from .polygon import on_boundary, winding_number
from .region import LocalDistances, RegionGrowth, edge_scale, region_around
from .placement import geodesic_rectangle, shoot_corners
from .surface_point import SurfacePoint, insert_points, is_surface_point_list

Progress = Callable[[float], None] | None


@dataclass
class SurfaceCoordinates:
    """Coordinates of the mesh vertices inside or on a surface polygon.

    ``vertices`` (r,) input vertex indices; ``weights`` (r, n) coordinates (row k for vertex
    ``vertices[k]``; rows sum to 1); ``gradient`` (r, n, 2) the gradient polygons exp_p^{-1}(v_i)
    in tangent coordinates (length unit of the mesh); ``distances`` (r, n) geodesic distances to
    the corners; ``corners`` (n,); ``planar`` and ``tangent`` the kinds used. ``sides`` (lazy): n
    polylines (k_i, 3), the geodesic from corner i to corner i+1.
    """

    vertices: np.ndarray
    weights: np.ndarray
    gradient: np.ndarray
    distances: np.ndarray
    corners: np.ndarray
    planar: str
    tangent: str
    polygon: "SurfacePolygon" = field(repr=False)
    exact: bool = False
    #: the coordinates on the ring of vertices just outside (``outer_ring=True``), else None
    ring: "RingCoordinates | None" = None

    @property
    def sides(self) -> list[np.ndarray]:
        return self.polygon.sides

    def mask(self) -> np.ndarray:
        """(M,) bool over all input vertices: inside or on the polygon."""
        m = np.zeros(self.polygon.n_input_vertices, dtype=bool)
        m[self.vertices] = True
        return m

    def with_ring(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The inside rows followed by the outer ring's: (vertices (r+k,), weights (r+k, n), inside
        (r+k,) bool, False on the ring). Needs ``outer_ring=True``."""
        if self.ring is None:
            raise SurfaceCoordsError("these coordinates were computed without the outer ring; pass outer_ring=True")
        inside = np.r_[np.ones(len(self.vertices), bool), np.zeros(len(self.ring.vertices), bool)]
        return (np.r_[self.vertices, self.ring.vertices], np.concatenate([self.weights, self.ring.weights]), inside)


@dataclass
class RingCoordinates:
    """Coordinates of the vertices just outside a polygon: every outside neighbour of an inside
    vertex (so every face with a vertex inside has coordinates at all its vertices, and texture
    coordinates continue across the sides inside those faces).

    They come from the same formula as inside: the planar coordinates of the origin with respect
    to the gradient polygon, which for these points lies outside it (mean value: the signed angles
    of Hormann & Floater, defined off the polygon's boundary; Wachspress and discrete harmonic:
    the same rational functions, continued). A row is returned only where it is a true set of
    barycentric coordinates: finite, summing to 1 and with sum_i b_i g_i = 0 (the centre of mass
    property, to 1e-9 of the polygon's size). The others are listed in ``undefined``: maximum
    entropy coordinates do not exist outside the gradient polygon's convex hull (no b >= 0 has
    sum b_i g_i = 0), the three-point kinds have poles, and a vertex on the region's cut rim has no
    complete one-ring to take exp^-1 from.

    ``vertices`` (k,) input indices; ``weights`` (k, n), rows sum to 1; ``gradient`` (k, n, 2);
    ``distances`` (k, n); ``undefined`` (j,) input indices of outside neighbours left out.
    """

    vertices: np.ndarray
    weights: np.ndarray
    gradient: np.ndarray
    distances: np.ndarray
    undefined: np.ndarray


@dataclass
class InsideSet:
    """The vertices inside or on the polygon, with their gradient polygons.

    ``vertices`` (r,) region-local indices; ``candidates`` (q,) every vertex whose gradient polygon
    was built (what the construction read, with their one-rings); ``gradient`` (r, n, 2) tangent
    coordinates and ``gradient3`` (r, n, 3) the same vectors in space; ``segment_corner``,
    ``segment_phi`` (r, n) the first segment of each geodesic (corner of the corner table it leaves
    through, angle in it); ``frames`` the tangent frames; ``orientation`` +1 or -1 (the winding
    sign of the majority); ``winding`` (r,) each vertex's winding sign.
    """

    vertices: np.ndarray
    candidates: np.ndarray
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
    #: the polygon's centre (region-local vertex minimising sum_i d_i^2) and its gradient polygon (n, 2)
    reference: int = -1
    reference_gradient: np.ndarray | None = None


def classify_inside(local: LocalDistances, tangent: str, prefilter: bool = True) -> InsideSet | None:
    """exp^-1 and the inside test on a region's distances: the vertices whose gradient polygon
    winds around the origin (or lies on it), connected to the corners through such vertices.

    Returns None when the interior reaches where the distances stop (the region must grow).
    Injectivity is checked once the distances are certified (:func:`refuse_non_injective`).
    """
    ct, dist, corners = local.ct, local.dist, local.corners
    n = len(corners)
    # the sum of distances to the corners is convex inside the polygon's regular ball, so it
    # peaks at a corner: no vertex above that (plus a margin) can be inside; skip them cheaply
    total = dist.sum(1)
    bound = 1.05 * local.corner_distances.sum(1).max() + 2 * n * local.h
    if not prefilter:
        bound = np.inf
    reached = np.isfinite(total) & (ct.valence > 0)
    cand = np.flatnonzero(reached & (total <= bound))
    frames = TangentFrames(ct, tangent)
    fs = first_segments(ct, dist, cand)
    g = exp_map_inverse(ct, frames, dist, cand, fs)
    wn = winding_number(g)
    onb = on_boundary(g, dist[cand])
    w = np.rint(wn)
    # the orientation is the one the polygon's centre sees (the vertex minimising sum_i d_i^2, where
    # the log map is best behaved), not a vote that vertices beyond a thin part could swing
    k0 = int(np.argmin((dist[cand] ** 2).sum(1)))
    o = int(w[k0]) if abs(w[k0]) == 1 else (1 if (w > 0).sum() >= (w < 0).sum() else -1)
    # the polygon's own inside: vertices that see the corners in its order (or lie on it), connected
    # to the corners through such vertices
    m = len(local.region.vertices)
    flag = np.zeros(m, dtype=bool)
    flag[cand[onb | (w == o)]] = True
    flag[corners] = True
    ee = face_edges(local.region.faces)
    e = ee[flag[ee[:, 0]] & flag[ee[:, 1]]]
    lab = connected_components(m, e)
    inside_local = flag & np.isin(lab, lab[corners])
    pos = np.full(m, -1)
    pos[cand] = np.arange(len(cand))
    # a vertex the inside encloses that lies on a side (within SIDE_SNAP edges in its tangent plane:
    # a side passing by a cone point, the discrete log map putting it just outside) is on the
    # polygon, not a hole in it; the other holes are refused (refuse_non_injective)
    holes = _enclosed(m, ee, inside_local, total, corners)
    hp = pos[holes]
    near = np.zeros(len(holes), dtype=bool)
    if len(holes):
        # each hole vertex's own scale: its longest edge
        RV = local.region.vertices
        el = np.sqrt(((RV[ee[:, 0]] - RV[ee[:, 1]]) ** 2).sum(1))
        longest = np.zeros(m)
        np.maximum.at(longest, ee[:, 0], el)
        ok = hp >= 0
        near[ok] = _distance_to_sides(g[hp[ok]]) <= SIDE_SNAP * longest[holes[ok]]
    inside_local[holes[near]] = True
    holes = holes[~near]
    rows = pos[np.flatnonzero(inside_local)]
    if (rows < 0).any():
        return None
    # inside must not touch a vertex whose distances are unknown (reach further), nor one
    # the prefilter skipped (the bound was too tight there: classify them all)
    edge_out = inside_local[ee[:, 0]] & ~inside_local[ee[:, 1]]
    if (edge_out & ~reached[ee[:, 1]]).any():
        return None
    known = np.zeros(m, dtype=bool)
    known[cand] = True
    if prefilter and (edge_out & ~known[ee[:, 1]]).any():
        return classify_inside(local, tangent, prefilter=False)
    # vertices seeing the corners the wrong way next to the inside proper (a corner alone does not
    # join them: a vertex beyond a thin part that touches a corner is not the polygon's)
    is_corner = np.zeros(m, dtype=bool)
    is_corner[corners] = True
    bad = np.zeros(m, dtype=bool)
    bad[cand[~onb & (w != o) & (w != 0)]] = True
    touch = edge_out & ~is_corner[ee[:, 0]] & bad[ee[:, 1]]
    wrong = np.unique(ee[touch, 1])
    cut, cut_corner = _cut_locus_rim(ee[edge_out & known[ee[:, 1]]], pos, g, dist[cand], local.h, corners)
    sign = w[rows]
    return InsideSet(vertices=np.flatnonzero(inside_local), candidates=cand, gradient=g[rows],
                     gradient3=frames.lift(cand[rows][:, None], g[rows]),
                     segment_corner=fs.corner[rows], segment_phi=fs.phi[rows], frames=frames,
                     orientation=o, winding=sign, wrong=wrong, wrong_winding=w[pos[wrong]], cut=cut,
                     cut_corner=cut_corner, holes=holes,
                     reference=int(cand[k0]), reference_gradient=g[k0])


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


def _enclosed(m: int, ee: np.ndarray, inside: np.ndarray, total: np.ndarray, corners: np.ndarray) -> np.ndarray:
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


#: a frame-free angle between two gradient vectors that changes by more than this across one edge
#: is a jump (a cut locus), not the smooth change of the log map (at most ~2 h / d per edge; pairs
#: with a corner closer than CUT_MIN_EDGES edges are not read)
CUT_JUMP = np.pi / 2
CUT_MIN_EDGES = 4.0


def _cut_locus_rim(edges: np.ndarray, pos: np.ndarray, g: np.ndarray, d: np.ndarray, h: float,
                   corners: np.ndarray) -> tuple[np.ndarray, int]:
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
    jump = np.abs(np.angle(np.exp(1j * (pair_angle(ga) - pair_angle(gb)))))      # wrapped to [0, pi]
    far = np.minimum(d[a], d[b]) >= CUT_MIN_EDGES * h
    far = far & np.roll(far, -1, axis=1)                   # both corners of the pair far enough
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
        return (p[..., 0] - o[..., 0]) * (q[..., 1] - o[..., 1]) - (p[..., 1] - o[..., 1]) * (q[..., 0] - o[..., 0])
    tol = (1e-9 * (g ** 2).sum(-1).max(1)) ** 2
    hit = (cr(a, b, c) * cr(a, b, d) < -tol[:, None]) & (cr(c, d, a) * cr(c, d, b) < -tol[:, None])
    return np.where(hit.any(1), np.argmax(hit, axis=1), -1)


def side_pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    """The (i, j) pairs of non-adjacent sides of an n-gon (side i: vertex i to i+1)."""
    i, j = np.triu_indices(n, 2)
    keep = (j - i) % n != n - 1                             # sides n-1 and 0 are adjacent
    return i[keep], j[keep]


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
            where = (f"the side from corner {int(names[i])} to {int(names[(i + 1) % n])} crosses the side from "
                     f"corner {int(names[j])} to {int(names[(j + 1) % n])}")
        else:
            where = f"vertices {_fmt(to_global[twice])} lie inside it twice"
        raise PolygonError(
            f"the corner order crosses itself: {where} (corners in the order given: {_fmt(names, limit=12)}); "
            "list the corners in order around the polygon, each next to its neighbours")
    if len(inside.holes):
        _refuse_hole(local, inside)
    if len(inside.cut):
        raise PolygonError(
            "the polygon is too large to be injective: the shortest geodesics from corner "
            f"{int(names[inside.cut_corner])} switch to another way around (a bump, a tube-like part such as a "
            f"limb, or a hole) next to vertices {_fmt(to_global[inside.cut])} inside it, away from every side: "
            "that corner's cut locus crosses the polygon (its sides may wind around the part), so they bound "
            "no disc; pick corners closer together, all on one side of that part")
    if len(inside.wrong):
        # name the corner next to the wrong-way vertices (their nearest corner, the most common one)
        near = np.argmin(local.dist[inside.wrong], axis=1)
        c = int(np.bincount(near, minlength=n).argmax())
        raise PolygonError(
            "the polygon is too large to be injective: its geodesic sides do not bound a unique "
            "region (it wraps around the surface, or around a thin or sharp part: "
            f"{len(inside.wrong)} vertices next to its inside, near corner {int(names[c])} (vertices "
            f"{_fmt(to_global[inside.wrong[near == c]])}), see the corners in reverse order), so no unique centre "
            "of mass exists; pick corners closer together or away from that part")


def _refuse_hole(local: LocalDistances, inside: InsideSet) -> None:
    """Vertices enclosed by the inside but not in it: a face folded over next to them (the mesh's
    defect: name it and its fix) or a corner's cut locus inside the polygon (too large)."""
    F, V, g = local.region.faces, local.region.vertices, local.region.to_global
    hole = inside.holes
    near = np.isin(F, hole).any(1)
    near = np.isin(F, np.unique(F[near])).any(1)               # the hole's faces and their neighbours
    nrm = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    turned = ((nrm[:, None, :] * inside.frames.normal[F]).sum(-1) <= 0).any(1)
    fold = np.flatnonzero(near & turned)
    where = _fmt(g[hole])
    if len(fold):
        f = int(fold[0])
        P = V[F[f]]
        a, b = P - np.roll(P, 1, axis=0), np.roll(P, -1, axis=0) - P
        ang = np.degrees(np.arccos(np.clip((-a * b).sum(1) / np.sqrt((a * a).sum(1) * (b * b).sum(1)), -1, 1)))
        # the sliver's thickness: Degenerate Dissolve removes it at a Merge Distance above that
        thick = np.linalg.norm(nrm[f]) / np.sqrt((b * b).sum(1)).max()
        raise MeshError(
            f"a face inside the polygon is folded over onto its neighbours (the triangle on vertices "
            f"{_fmt(g[F[f]])}, angles {', '.join(f'{x:.1f}' for x in ang)} degrees, {thick:.2g} thick): the "
            f"directions to the corners at vertices {where} next to it are not defined, so the polygon would "
            "have a hole there; select those vertices and run Mesh > Clean Up > Degenerate Dissolve with a "
            f"Merge Distance of about {2 * thick:.2g}, or move the polygon off the fold")
    raise PolygonError(
        f"the polygon is too large to be injective: vertices {where} inside it see the corners in another "
        "order than the rest (a corner's cut locus crosses the polygon), so its sides bound no disc; pick "
        "corners closer together")


#: the most corners a polygon may have (one exact propagation each, and the planar coordinates are
#: O(n) per point): refused above, before any work
MAX_CORNERS = 64


def _face_areas(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(T,) triangle areas, 0 where not finite (NaN/Inf vertices: validation names them)."""
    # written out: np.cross is 3x slower on (T, 3) arrays
    p0 = V[F[:, 0]]
    with np.errstate(invalid="ignore", over="ignore"):
        u, v = V[F[:, 1]] - p0, V[F[:, 2]] - p0
        cx = u[:, 1] * v[:, 2] - u[:, 2] * v[:, 1]
        cy = u[:, 2] * v[:, 0] - u[:, 0] * v[:, 2]
        cz = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
        area = 0.5 * np.sqrt(cx * cx + cy * cy + cz * cz)
    return np.where(np.isfinite(area), area, 0.0)


def refuse_too_large(V: np.ndarray, F: np.ndarray, corners: np.ndarray) -> None:
    """Refuse, before any propagation, a polygon that cannot be injective because no regular
    geodesic ball of its size fits on its piece of surface.

    An injective polygon lies in a ball B(y, r) with B(y, 2r) geodesic and regular (Karcher); its
    corners are at most D <= 2r apart. Inside a regular ball 2r sqrt(K) < pi/2, so by the
    Bishop–Günther comparison area(B(y, 2r)) >= 2 pi (1 - cos(2r sqrt K)) / K >= 0.79 pi (2r)^2.
    Hence 0.79 pi D^2 <= area of the piece: refused when 0.75 pi D_euclid^2 exceeds it (D_euclid
    <= D). Exact for closed pieces. A geodesic ball cannot hold a hole (two paths around it would
    meet behind it), only be cut by one at its rim, losing at most the hole's cap: a piece with
    small holes (a loop of perimeter P capped by at most P^2 / (4 pi), all caps under a tenth of
    the area) counts them as filled. Pieces with large boundaries (sheets) are not tested.
    """
    P = V[corners]
    D = float(np.sqrt(((P[:, None] - P[None]) ** 2).sum(-1)).max())
    need = 0.75 * np.pi * D ** 2
    # small against the whole mesh: skip, on an estimate of the mesh's area from every s-th face
    # (no O(mesh) pass for the usual small polygon; a wrong skip only costs time: the injectivity
    # tests after the propagations refuse such a polygon too)
    s = max(1, len(F) // 4096)
    if not need > s * _face_areas(V, F[::s]).sum() / 50:
        return
    area = _face_areas(V, F)
    if not need > area.sum() / 50:
        return
    lab = connected_components(len(V), face_edges(F))
    same = lab[corners] == lab[corners[0]]
    if not same.all():
        raise PolygonError(f"corners {corners[~same].tolist()} are on a different connected part of the mesh than "
                           f"corner {int(corners[0])}; pick all corners on one piece")
    mine = lab[F[:, 0]] == lab[corners[0]]
    A = float(area[mine].sum())
    if not need > A:
        return
    Fc = F[mine]
    he = face_edges(Fc)
    und = np.sort(he, axis=1)
    m = len(V)
    key = und[:, 0] * m + und[:, 1]
    _, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
    bnd = und[cnt[inv] == 1]
    caps = 0.0
    if len(bnd):
        loop = connected_components(m, bnd)[bnd[:, 0]]
        ln = np.sqrt(((V[bnd[:, 0]] - V[bnd[:, 1]]) ** 2).sum(1))
        per = np.bincount(np.unique(loop, return_inverse=True)[1], weights=ln)
        caps = float((per ** 2).sum() / (4 * np.pi))
        if caps > 0.1 * A:
            return
    if need > A + caps:
        i, j = np.unravel_index(np.argmax(((P[:, None] - P[None]) ** 2).sum(-1)), (len(P), len(P)))
        raise PolygonError(
            f"the polygon is too large to be injective: corners {int(corners[i])} and {int(corners[j])} are {D:.4g} "
            f"apart, and no geodesic ball that large fits on this piece of surface (area {A:.4g}; a polygon needs "
            f"a regular geodesic ball of area at least 0.79 pi D^2 = {0.79 * np.pi * D ** 2:.4g}); pick corners closer "
            "together")


class SurfacePolygon:
    """A geodesic polygon on a triangle mesh, with everything its coordinates need.

    vertices (M, 3) float; faces (T, 3) int or a list of polygons (split into triangles by
    :func:`core.triangulation.triangulate`);
    corners: n >= 3 distinct vertex indices, in polygon order; tangent: ``"project"`` (vertex
    normals, Max's weights) or ``"flatten"`` (Welch–Witkin one-ring flattening); ``exact`` shoots
    every first segment onto its corner; ``workers``: the corners' propagations run in that many
    worker processes (spawned, on every platform; same results), ``None`` (default, "Automatic"):
    all cores when the work is worth a pool start, or whenever the process's pool already runs;
    1: in this process (:func:`~core.geodesic.distance_jobs`).

    Only a local region is used: the triangles a geodesic from a corner can reach within the
    polygon's needs (its geodesic extent from each corner, with a margin). That region is checked
    for every defect pygeodesic cannot take (:class:`MeshError`); defects elsewhere do not matter.

    Raises :class:`PolygonError` for corners that are too few, repeated, out of range, loose, on
    different components, or for a polygon too large to be injective.
    """

    def __init__(self, vertices, faces, corners: Sequence[int], tangent: str = "project",
                 progress: Progress = None, exact: bool = False, workers: int | None = None, *, _triangles=None,
                 _certified: bool = True, ring_depth: int = 1):
        as_choice(tangent, TANGENT_MODES, "tangent mode")
        V = as_vertices(vertices)
        F, origin = _triangles if _triangles is not None else triangulate(faces, V)
        if len(F) and (F.min() < 0 or F.max() >= len(V)):
            raise MeshError(f"faces refer to vertex indices outside 0..{len(V) - 1}")
        workers = None if workers is None else as_count(workers, "workers", 1, SurfaceCoordsError)
        self.n_input_vertices = len(V)
        self.input_vertices, self.triangles, self.triangle_origin = V, F, origin
        #: the mesh the pipeline runs on: the input, or a copy with surface-point corners inserted
        #: (``self.inserted``; results are mapped back to input vertices and triangles)
        self._V, self._F, self.inserted = V, F, None
        if is_surface_point_list(corners):
            self.corner_points = list(corners)
            if len(self.corner_points) < 3:
                raise PolygonError(f"a polygon needs at least 3 corners, got {len(self.corner_points)}")
            for k, q in enumerate(self.corner_points):
                if not isinstance(q, SurfacePoint):
                    # the same check as a vertex-only list: no silent truncation of 2.6 to 2
                    self.corner_points[k] = as_index(q, len(V), f"corner {k}")
            self.inserted = ins = insert_points(V, F, self.corner_points)
            self._V, self._F = ins.vertices, ins.faces
            c = ins.index
            #: (n,) the input vertex of every corner, -1 for a corner on a face or an edge
            self.corners = np.where(c < len(V), c, -1)
        else:
            c = as_corner_list(corners, len(V))
            self.corner_points = None
            self.corners = c
        self._work_corners = c
        self.tangent = tangent
        self.exact = bool(exact)
        self.workers = None if workers is None else int(workers)
        Vw = self._V
        used = np.zeros(len(Vw), dtype=bool)
        used[self._F.ravel()] = True
        if not used[c].all():
            raise PolygonError(f"corner vertices {c[~used[c]].tolist()} belong to no face; pick vertices of the surface")
        if not np.isfinite(Vw[c]).all():
            raise MeshError(f"corner vertices {c[~np.isfinite(Vw[c]).all(1)].tolist()} have NaN/infinite coordinates")
        if len(c) > MAX_CORNERS:
            raise PolygonError(f"{len(c)} corners: at most {MAX_CORNERS} are supported (each corner costs one exact "
                               "geodesic propagation); pick fewer corners, e.g. every k-th vertex of the loop")
        refuse_too_large(Vw, self._F, c)
        self._progress = progress or (lambda f: None)
        self._certified = _certified
        #: outer rings of vertices whose coordinates :meth:`outer_ring` may give (their distances,
        #: and their one-rings', are certified with the inside's)
        self.ring_depth = as_count(ring_depth, "ring_depth", 1, SurfaceCoordsError)
        #: seconds spent per stage: "region" (cut, validation, tables), "geodesics" (exact
        #: propagations), "exp_map" (first segments, gradient polygons, inside test)
        self.timings = {"region": 0.0, "geodesics": 0.0, "exp_map": 0.0}
        self._build()

    # ------------------------------------------------------------------ preprocessing
    def _build(self) -> None:
        """The paper's pipeline: region -> exact distances -> exp^-1 -> inside (the planar
        coordinates come per query, :meth:`coordinates`)."""
        growth = RegionGrowth(self._V, self._F, self._work_corners, workers=self.workers,
                              progress=self._progress, timings=self.timings, certified=self._certified,
                              read_rings=1 + self.ring_depth)
        while True:
            local = growth.distances()                      # region -> exact distances on it
            t0 = time.perf_counter()
            inside = classify_inside(local, self.tangent)   # exp^-1 -> inside
            self.timings["exp_map"] += time.perf_counter() - t0
            if inside is None:                               # the interior reaches where distances stop
                growth.grow()
            elif growth.certify(local, inside.vertices):
                break
        refuse_non_injective(local, inside)
        self._adopt(local, inside)
        if self.exact:
            t3 = time.perf_counter()
            self._shoot_exact()
            self.timings["exact"] = time.perf_counter() - t3
        self._progress(1.0)

    def _adopt(self, local: LocalDistances, inside: InsideSet) -> None:
        self.local = local
        self.region, self.ct, self.dist = local.region, local.ct, local.dist
        #: which region the distances came from: "core" (the corners' ball intersection, checked)
        #: or "lens" (provably holding every needed geodesic)
        self.region_kind = local.kind
        self.local_corners, self.h, self.corner_distances = local.corners, local.h, local.corner_distances
        self.inside_local = inside.vertices
        #: (r_all,) which inside vertices are input vertices (not inserted corners)
        self._is_input = local.region.to_global[inside.vertices] < self.n_input_vertices
        self._candidates = inside.candidates
        self.gradient, self.gradient3 = inside.gradient, inside.gradient3
        #: (r, n) the first segment of each geodesic: corner (of ``ct``) it leaves through, angle in it
        self.segment_corner, self.segment_phi = inside.segment_corner, inside.segment_phi
        self.frames = inside.frames
        self.orientation = inside.orientation

    def _shoot_exact(self) -> None:
        """Replace the local first-segment estimates of the inside vertices by shot geodesics
        that end on the corners (:func:`~core.exp_map.refine_by_shooting`)."""
        pts = self.inside_local
        g, sc, sp, conv = self._shoot(pts, self.segment_corner, self.segment_phi)
        self.segment_corner, self.segment_phi = sc, sp
        self.gradient = g
        self.gradient3 = self.frames.lift(pts[:, None], self.gradient)
        #: fraction of (point, corner) pairs whose shot geodesic reached the corner
        self.exact_converged = float(conv.mean()) if len(conv) else 1.0

    def _shoot(self, pts: np.ndarray, corner: np.ndarray, phi: np.ndarray):
        """Shot gradient polygons (k, n, 2) of local vertices ``pts`` (k,) from first guesses
        ``corner`` / ``phi`` (k, n); also the refined (corner, phi) (k, n) and converged flags."""
        ct, dist = self.ct, self.dist
        n = len(self.corners)
        P = np.repeat(pts, n)
        I = np.tile(np.arange(n), len(pts))
        L = dist[P, I]
        todo = np.flatnonzero(L > 0)
        c, ph, conv = refine_by_shooting(ct, Shooter(self.region.vertices, self.region.faces), P[todo], L[todo],
                                         corner.reshape(-1)[todo], phi.reshape(-1)[todo],
                                         self.region.vertices[self.local_corners[I[todo]]])
        u = self.frames.to_tangent(c, ph)
        sc, sp = corner.reshape(-1).copy(), phi.reshape(-1).copy()
        sc[todo], sp[todo] = c, ph
        g = np.zeros((len(P), 2))
        g[todo] = u * L[todo, None]
        return g.reshape(len(pts), n, 2), sc.reshape(len(pts), n), sp.reshape(len(pts), n), conv

    def _margin(self, rings: int) -> np.ndarray:
        """(k,) local vertices within ``rings`` edges of the inside whose gradient polygons can be
        computed (every corner reached, a complete one-ring: not on the region's cut rim)."""
        R, m = self.region, len(self.region.vertices)
        full = getattr(self, "_full_valence", None)
        if full is None:
            full = self._full_valence = np.bincount(self._F.ravel(), minlength=len(self._V))
        usable = np.isfinite(self.dist).all(1) & (self.ct.valence == full[R.to_global]) & (self.ct.valence > 0)
        flag = np.zeros(m, dtype=bool)
        flag[self.inside_local] = True
        ee = face_edges(R.faces)
        for _ in range(rings):
            grow = flag[ee[:, 0]] & ~flag[ee[:, 1]] & usable[ee[:, 1]]
            if not grow.any():
                break
            flag[ee[grow, 1]] = True
        flag[self.inside_local] = False
        return np.flatnonzero(flag)

    def _gradients_at(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Gradient polygons (k, n, 2) and their lifts (k, n, 3) at local vertices ``pts`` (k,),
        with this polygon's settings (tangent mode, exact)."""
        n = len(self.corners)
        if len(pts) == 0:
            return np.zeros((0, n, 2)), np.zeros((0, n, 3))
        fs = first_segments(self.ct, self.dist, pts)
        g = exp_map_inverse(self.ct, self.frames, self.dist, pts, fs)
        if self.exact:
            g = self._shoot(pts, fs.corner, fs.phi)[0]
        return g, self.frames.lift(pts[:, None], g)

    # ------------------------------------------------------------------ queries
    @property
    def inside(self) -> np.ndarray:
        """(r,) input indices of the vertices inside or on the polygon."""
        return self.region.to_global[self.inside_local[self._is_input]]

    def coordinates(self, planar: str = "mean_value", outer_ring: bool | int = False) -> SurfaceCoordinates:
        """Coordinates of every inside vertex with planar coordinates ``planar`` (one of
        :data:`~core.planar.PLANAR_KINDS`); with ``outer_ring``, also those of the ring of vertices
        just outside (:meth:`outer_ring`, in ``.ring``; an int: that many rings, at most
        :attr:`ring_depth`)."""
        as_choice(planar, PLANAR_KINDS, "planar coordinates")
        keep = self._is_input
        try:
            w = planar_coordinates(self.gradient[keep], planar)
        except UndefinedCoordinatesError as e:
            bad = self.inside[np.asarray(e.rows, dtype=np.int64)]
            raise UndefinedCoordinatesError(
                f"{planar} coordinates are undefined at {len(bad)} of the {len(self.inside)} vertices inside the "
                f"polygon (vertices {_fmt(bad)}): there the gradient polygon is not convex and its weights sum to "
                "zero; use mean_value (defined for any polygon) or corners that make a convex polygon", e.rows) from None
        return SurfaceCoordinates(vertices=self.inside, weights=w, gradient=self.gradient[keep],
                                  distances=self.dist[self.inside_local[keep]], corners=self.corners,
                                  planar=planar, tangent=self.tangent, polygon=self, exact=self.exact,
                                  ring=self.outer_ring(planar, int(outer_ring)) if outer_ring else None)

    #: relative residual |sum_i b_i g_i| / max_i |g_i| above which a ring row is not coordinates
    RING_TOLERANCE = 1e-9

    def outer_ring(self, planar: str = "mean_value", depth: int = 1) -> RingCoordinates:
        """Coordinates on the vertices just outside the polygon (:class:`RingCoordinates`): every
        outside vertex within ``depth`` edges of an inside vertex (1: its outside neighbours; 2 also
        reaches the faces near a corner on a face that hold no inside vertex). Their distances are
        certified with the inside's (the polygon was built with ``ring_depth >= depth``: the
        inside and depth + 1 rings are), so their gradient polygons are as exact as inside."""
        as_choice(planar, PLANAR_KINDS, "planar coordinates")
        depth = as_count(depth, "outer ring depth", 1, SurfaceCoordsError)
        if depth > self.ring_depth:
            raise SurfaceCoordsError(f"{depth} outer rings were asked for, but the polygon was built for "
                                     f"{self.ring_depth}: pass ring_depth={depth} to SurfacePolygon")
        R, m = self.region, len(self.region.vertices)
        flag = np.zeros(m, dtype=bool)
        flag[self.inside_local] = True
        ee = face_edges(R.faces)
        reach = flag.copy()
        for _ in range(depth):
            reach[ee[reach[ee[:, 0]], 1]] = True
        near = np.flatnonzero(reach & ~flag)
        near = near[R.to_global[near] < self.n_input_vertices]
        usable = set(self._margin(depth).tolist())
        ok = np.array([v in usable for v in near.tolist()], dtype=bool)
        pts = near[ok]
        n = len(self.corners)
        g, _ = self._gradients_at(pts)
        w = np.full((len(pts), n), np.nan)
        rows = np.arange(len(pts))
        while len(rows):                 # the kinds work row by row: drop the rows they refuse
            try:
                w[rows] = planar_coordinates(g[rows], planar)
                break
            except UndefinedCoordinatesError as e:
                bad = rows[np.asarray(e.rows, dtype=np.int64)]
                rows = np.setdiff1d(rows, bad)
        scale = np.sqrt((g ** 2).sum(-1)).max(1, initial=0.0) if len(pts) else np.zeros(0)
        res = np.sqrt((np.einsum("rn,rnk->rk", np.nan_to_num(w), g) ** 2).sum(1))
        good = (np.isfinite(w).all(1) & (np.abs(w.sum(1) - 1.0) <= 1e-9 * np.maximum(1.0, np.abs(w).max(1, initial=1)))
                & (res <= self.RING_TOLERANCE * np.maximum(scale, 1e-300)))
        keep = pts[good]
        undefined = np.r_[near[~ok], pts[~good]]
        return RingCoordinates(vertices=R.to_global[keep], weights=w[good], gradient=g[good],
                               distances=self.dist[keep], undefined=np.sort(R.to_global[undefined]))

    #: rings of vertices around the inside where :meth:`center_of_mass` also looks for the centre
    MARGIN_RINGS = 3

    def center_of_mass(self, weights: np.ndarray) -> SurfacePoints:
        """The Riemannian centre of mass of the corners with masses ``weights`` ((n,) or (r, n)),
        as points on the input mesh (triangle indices into the triangulated input, barycentric,
        xyz; ``vertex`` is the input vertex with the smallest U), computed with this polygon's
        settings.

        The centre is searched over the polygon and :attr:`MARGIN_RINGS` rings of vertices around
        it; ``inside`` is False where it lies outside the polygon; ``minimum`` says that the point
        was verified a local minimiser of U (see :mod:`core.center_of_mass`)."""
        w = np.asarray(weights, dtype=np.float64)
        single = w.ndim == 1
        w = np.atleast_2d(w)
        if w.ndim != 2 or w.shape[1] != len(self.corners):
            raise SurfaceCoordsError(f"weights need {len(self.corners)} columns (one per corner), got shape {w.shape}")
        total = w.sum(1)
        bad = np.flatnonzero(~np.isfinite(w).all(1) | ~(np.abs(total) > 1e-12 * np.abs(w).sum(1)))
        if len(bad):
            raise SurfaceCoordsError(f"weights rows {bad[:5].tolist()} are not finite or sum to 0: give masses "
                                     "that are finite and sum to non-zero (they are scaled to sum 1)")
        solver = getattr(self, "_com", None)
        if solver is None:
            margin = self._margin(self.MARGIN_RINGS)
            gm, gm3 = self._gradients_at(margin)
            allowed = np.r_[self.inside_local, margin]
            inside = np.r_[np.ones(len(self.inside_local), bool), np.zeros(len(margin), bool)]
            solver = self._com = CenterOfMassSolver(self.region.vertices, self.region.faces, allowed,
                                                    self.dist[allowed], np.concatenate([self.gradient, gm]),
                                                    np.concatenate([self.gradient3, gm3]), inside)
        sp = solver.solve(w)
        face, bary, vert = self.region.face_global[sp.face], sp.barycentric, self.region.to_global[sp.vertex]
        if self.inserted is not None:       # back from the copy with inserted corners to the input
            face, bary = self.inserted.to_input_point(face, sp.xyz, self.triangles, self.input_vertices)
            vert = np.where(vert < self.n_input_vertices, vert,
                            self.triangles[face, np.argmax(bary, axis=1)])
        out = SurfacePoints(face=face, barycentric=bary, xyz=sp.xyz,
                            vertex=vert, residual=sp.residual,
                            bracketed=sp.bracketed, inside=sp.inside, potential=sp.potential,
                            minimum=sp.minimum)
        return out.take(0) if single else out

    @property
    def sides(self) -> list[np.ndarray]:
        """n exact geodesic polylines (k_i, 3), from corner i to corner i+1 (xyz of the input).

        Each is traced by pygeodesic on the small region {x : d_i(x) + d_{i+1}(x) <= L_i + margin}
        that the geodesic cannot leave."""
        if getattr(self, "_sides", None) is None:
            R, d, loc = self.region, self.dist, self.local_corners
            out = []
            n = len(loc)
            for i in range(n):
                j = (i + 1) % n
                L = self.corner_distances[j, i]
                ok = d[:, i] + d[:, j] <= L + 4 * self.h
                fm = ok[R.faces].any(1)
                sub = extract_region(R.vertices, R.faces, fm)
                lab = connected_components(len(sub.vertices), face_edges(sub.faces))
                li = {int(g): k for k, g in enumerate(sub.to_global)}
                s, t = li[int(loc[i])], li[int(loc[j])]
                keep = lab[sub.faces[:, 0]] == lab[s]
                if not keep.all():
                    sub = extract_region(R.vertices, R.faces, index_mask(len(R.faces), sub.face_global[keep]))
                    li = {int(g): k for k, g in enumerate(sub.to_global)}
                    s, t = li[int(loc[i])], li[int(loc[j])]
                _, pts = GeodesicSolver(sub.vertices, sub.faces).path(s, t)
                out.append(pts)
            self._sides = out
        return self._sides


def surface_coordinates(vertices, faces, corners: Sequence[int], planar: str = "mean_value",
                        tangent: str = "project", progress: Progress = None,
                        exact: bool = False, workers: int | None = None,
                        outer_ring: bool | int = False) -> SurfaceCoordinates:
    """Surface barycentric coordinates of every mesh vertex inside or on the polygon.

    vertices (M, 3) float; faces (T, 3) int or a list of polygons; corners: n >= 3 vertex indices
    in polygon order. Returns :class:`SurfaceCoordinates` (``vertices`` (r,), ``weights`` (r, n)).
    ``exact=True`` makes every first segment exact by shooting geodesics onto the corners (slower:
    O(path length) per pair instead of O(1); see :func:`~core.exp_map.refine_by_shooting`).
    ``workers``: processes for the corners' propagations (None: all cores, when worth it; 1: here).
    ``outer_ring=True`` also gives the coordinates of the vertices just outside, in ``.ring``
    (:class:`RingCoordinates`; ``.with_ring()`` concatenates them with a separate inside mask);
    ``outer_ring=2`` the two rings outside (what a decal's edge needs where a corner lies on a face).
    """
    as_choice(planar, PLANAR_KINDS, "planar coordinates")
    depth = max(1, int(outer_ring)) if outer_ring is not False else 1
    return SurfacePolygon(vertices, faces, corners, tangent=tangent, progress=progress,
                          exact=exact, workers=workers, ring_depth=depth).coordinates(planar, outer_ring=outer_ring)


def center_of_mass(vertices, faces, corners: Sequence[int], weights, tangent: str | None = None,
                   exact: bool | None = None, workers: int | None = None) -> np.ndarray:
    """Riemannian centre of mass of the corners with masses ``weights``: (n,) -> (3,) xyz on the
    surface, (r, n) -> (r, 3). Use :meth:`SurfacePolygon.center_of_mass` for faces/barycentrics.

    The gradient polygons must be built as the weights' were: pass the same ``tangent`` and
    ``exact`` as to :func:`surface_coordinates` (defaults ``"project"``, False), or pass its
    :class:`SurfaceCoordinates` result as ``weights``: its settings are used (and its polygon
    reused when the mesh and corners are the same); explicit settings that contradict it raise."""
    if isinstance(weights, SurfaceCoordinates):
        res = weights
        for name, given, used in (("tangent", tangent, res.tangent), ("exact", exact, res.exact)):
            if given is not None and given != used:
                raise ValueError(f"{name}={given!r} contradicts the coordinates, which were computed with "
                                 f"{name}={used!r}; leave {name} unset to use theirs")
        pol = res.polygon
        V = as_vertices(vertices)
        if is_surface_point_list(corners) or pol.corner_points is not None:
            same_corners = pol.corner_points is not None and list(corners) == pol.corner_points
        else:
            same_corners = np.array_equal(as_corner_list(corners, len(V)), pol.corners)
        same = (V.shape == pol.input_vertices.shape and np.array_equal(V, pol.input_vertices)
                and same_corners)
        if same:
            F, _ = triangulate(faces)
            same = F.shape == pol.triangles.shape and np.array_equal(F, pol.triangles)
        if not same:
            pol = SurfacePolygon(V, faces, corners, tangent=res.tangent, exact=res.exact, workers=workers)
        return pol.center_of_mass(res.weights).xyz
    tangent = "project" if tangent is None else tangent
    exact = False if exact is None else bool(exact)
    return SurfacePolygon(vertices, faces, corners, tangent=tangent, exact=exact,
                          workers=workers).center_of_mass(weights).xyz


@dataclass
class PointCoordinates:
    """Coordinates of one point with respect to s polygons: ``weights`` (s, n) (rows sum to 1 where
    ``inside``, NaN elsewhere), ``inside`` (s,) bool, ``gradient`` (s, n, 2)."""

    weights: np.ndarray
    inside: np.ndarray
    gradient: np.ndarray


def coordinates_at_point(vertices, faces, point: int, polygons, planar: str = "mean_value",
                         tangent: str = "project", max_distance: float | None = None) -> PointCoordinates:
    """The paper's second scenario: coordinates of one vertex ``point`` with respect to many
    polygons ``polygons`` (s, n) (corner indices), from a single propagation out of the point.

    exp_p^{-1}(v) for every reachable v is obtained once (:func:`~core.exp_map.log_map`), so each
    polygon then costs O(n). ``max_distance`` bounds the propagation (default: 1.1 x the largest
    Euclidean distance from the point to a corner, grown until every corner is reached).
    """
    as_choice(planar, PLANAR_KINDS, "planar coordinates")
    as_choice(tangent, TANGENT_MODES, "tangent mode")
    V = as_vertices(vertices)
    F, _ = triangulate(faces, V)
    polys = _as_array(polygons, "polygons", PolygonError)
    if polys.ndim == 1 and polys.dtype != object:
        polys = polys[None]
    if polys.ndim != 2 or len(polys) == 0:
        raise PolygonError(f"polygons must be an (s, n) array of corner lists (s polygons of n corners), got "
                           f"shape {polys.shape}")
    polys = np.stack([as_corner_list(row, len(V)) for row in polys])
    pt = as_index(point, len(V), "point")
    if not np.isin(pt, F).any():
        raise PolygonError(f"point {pt} belongs to no face; pick a vertex of the surface")
    if max_distance is not None:
        max_distance = as_length(max_distance, "max_distance")
    allc = np.unique(polys)
    eu = np.sqrt(((V[allc] - V[pt]) ** 2).sum(1)).max()
    h = edge_scale(V, F[faces_near(V, F, V[[pt]], np.array([0.0]))])
    R = max_distance or (1.1 * eu + 2 * h)
    for _ in range(12):
        region, src, ct = region_around(V, F, pt, 1.2 * R)
        loc = region.local(allc)
        d = GeodesicSolver(region.vertices, region.faces).distances(src, R)
        if (loc >= 0).all() and np.isfinite(d[loc]).all():
            break
        R *= 2
    else:
        raise PolygonError("some corners cannot be reached from the point; pick polygons on its piece of surface")
    frames = TangentFrames(ct, tangent)
    lm = log_map(ct, frames, d, src)                                 # (m, 2)
    lut = dict(zip(allc.tolist(), loc.tolist()))
    li = np.vectorize(lut.get)(polys)
    g = lm[li]                                                       # (s, n, 2)
    g = np.where(np.isfinite(g), g, 0.0)
    wn = winding_number(g)
    inside = (np.abs(np.rint(wn)) == 1) | on_boundary(g, d[li])
    # only where the point is inside are the coordinates meaningful (and, for wachspress and
    # discrete harmonic, defined): NaN elsewhere
    w = np.full(polys.shape, np.nan)
    if inside.any():
        try:
            w[inside] = planar_coordinates(g[inside], planar)
        except UndefinedCoordinatesError as e:
            bad = np.flatnonzero(inside)[np.asarray(e.rows, dtype=np.int64)]
            raise UndefinedCoordinatesError(
                f"{planar} coordinates of vertex {pt} are undefined for polygons {_fmt(bad)} (their gradient "
                "polygons are not convex there and the weights sum to zero); use mean_value", bad) from None
    return PointCoordinates(weights=w, inside=inside, gradient=g)


def geodesic_polygon(vertices, faces, center, radius: float | None = None, n: int = 8, tangent: str = "project",
                     rotation: float = 0.0, *, snap: bool = False, width: float | None = None,
                     height: float | None = None, reference=None):
    """Corners of a geodesic polygon around ``center``.

    By default they are placed exactly, as surface points (list of :class:`SurfacePoint`): the
    geodesics shot from the centre (a vertex or a :class:`SurfacePoint`) at angles a_k = rotation +
    2 pi k / n and length ``radius`` (a regular n-gon), or, with ``width`` and ``height``, the 4
    corners of a rectangle whose geodesic sides have exactly those lengths, its width axis at
    ``rotation`` (:func:`~core.placement.geodesic_rectangle`). Angle 0 is ``reference`` (a
    direction in space, default +X) projected onto the tangent plane at the centre.

    ``snap=True`` (n-gons around a vertex only) returns (n,) the vertices nearest to
    exp_c(radius * (cos a_k, sin a_k)) instead (log map of one bounded propagation; angle 0 is the
    centre's first ring edge): a vertex polygon, as :func:`coordinates_at_point` needs.
    """
    if width is not None or height is not None:
        if width is None or height is None:
            raise PolygonError("give both width and height for a rectangle (or neither, with radius and n)")
        # a rectangle is always placed exactly
        return geodesic_rectangle(vertices, faces, center, as_length(width, "width"), as_length(height, "height"),
                                  as_angle(rotation, "rotation"), reference=reference)
    as_choice(tangent, TANGENT_MODES, "tangent mode")
    if not snap or isinstance(center, SurfacePoint):
        radius = as_length(radius, "radius")
        n = as_count(n, "n (the number of corners)", 3)
        rotation = as_angle(rotation, "rotation")
        if not isinstance(center, SurfacePoint):     # the same checks as a snapped centre (no 2.6 -> 2)
            center = as_index(center, len(as_vertices(vertices)), "center")
        a = rotation + 2 * np.pi * np.arange(n) / n
        return shoot_corners(vertices, faces, center, a, np.full(n, radius), reference=reference)
    V = as_vertices(vertices)
    F, _ = triangulate(faces, V)
    center = as_index(center, len(V), "center")
    radius = as_length(radius, "radius")
    n = as_count(n, "n (the number of corners)", 3)
    rotation = as_angle(rotation, "rotation")
    if not np.isin(center, F).any():
        raise PolygonError(f"center vertex {center} belongs to no face; pick a vertex of the surface")
    if not np.isfinite(V[center]).all():
        raise MeshError(f"center vertex {center} has NaN/infinite coordinates")
    region, src, ct = region_around(V, F, center, 1.3 * radius)
    d = GeodesicSolver(region.vertices, region.faces).distances(src, 1.2 * radius)
    lm = log_map(ct, TangentFrames(ct, tangent), d, src)
    a = rotation + 2 * np.pi * np.arange(n) / n
    target = radius * np.stack([np.cos(a), np.sin(a)], 1)
    ok = np.isfinite(lm).all(1)
    idx = np.flatnonzero(ok)
    err = ((lm[idx][None] - target[:, None]) ** 2).sum(-1)            # (n, k)
    best = np.argmin(err, axis=1)
    off = np.sqrt(err[np.arange(n), best])
    if (off > 0.35 * radius).any():          # a gross miss: the corner would not be near its place
        k = int(np.argmax(off))
        h = edge_scale(region.vertices, region.faces)
        if radius < 4 * h:
            # the target falls between vertices: the mesh is too coarse for so small a polygon
            raise PolygonError(f"radius {radius:g} is only {radius / h:.1f} edge lengths of the mesh around vertex "
                               f"{center} (edges ~{h:.3g}): no vertex lies near the corner at angle "
                               f"{np.degrees(a[k]):.0f} deg; pick a radius of at least {4 * h:.3g} (4 edges) or "
                               "a finer mesh")
        raise PolygonError(f"no vertex lies near the corner at angle {np.degrees(a[k]):.0f} deg, distance "
                           f"{radius:g} from vertex {center} (the surface ends or folds before); "
                           "pick a smaller radius or another centre")
    out = region.to_global[idx[best]]
    if len(np.unique(out)) < n:
        raise PolygonError(f"radius {radius:g} is too small for {n} distinct corners on this mesh")
    return out
