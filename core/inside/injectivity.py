"""The refusals of a surface polygon whose sides bound no disc: collinear corners, a corner order
that crosses itself, holes in the inside, a corner's cut locus across it, vertices seeing the corners
in reverse order, and a disagreement between the winding and the traced sides. Each reads the
:class:`~core.inside.classify.InsideSet` of certified distances.
"""

from __future__ import annotations

import numpy as np

from ..errors import MeshError, PolygonError, format_vertices
from ..region.local import LocalDistances
from .classify import InsideSet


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
    _refuse_crossing_order(local, inside)
    to_global = local.region.to_global
    names = to_global[local.corners]
    n = len(names)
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


def _refuse_crossing_order(local: LocalDistances, inside: InsideSet) -> None:
    """Raise :class:`PolygonError` naming two sides that cross when the corner order crosses itself
    (most inside vertices see two sides of their gradient polygon cross), or the vertices next to
    the inside that wind twice."""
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
