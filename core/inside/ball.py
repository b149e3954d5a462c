"""The area a polygon's regular geodesic ball needs, against the area its piece of surface has: a
refusal of polygons too large to be injective, before any geodesic is propagated."""

from __future__ import annotations

import numpy as np

from ..errors import BeyondSurfaceError, PolygonError
from ..mesh.tables import connected_components, face_edges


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


def refuse_too_large(
    V: np.ndarray, F: np.ndarray, corners: np.ndarray, D: float | None = None, what: str | None = None
) -> None:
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

    ``D``: a known lower bound on the polygon's geodesic diameter instead (a placed rectangle's side
    lengths), ``what`` naming the polygon in the message.
    """
    P = V[corners]
    given = D is not None
    if not given:
        D = float(np.sqrt(((P[:, None] - P[None]) ** 2).sum(-1)).max())
    need = 0.75 * np.pi * D**2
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
        raise PolygonError(
            f"corners {corners[~same].tolist()} are on a different connected part of the mesh than "
            f"corner {int(corners[0])}; pick all corners on one piece"
        )
    mine = lab[F[:, 0]] == lab[corners[0]]
    A = float(area[mine].sum())
    if not need > A:
        return
    caps = _boundary_caps(V, F[mine])
    if caps > 0.1 * A:
        return
    if need > A + caps:
        _raise_too_large(P, corners, D, A, caps, what, given)


def _boundary_caps(V: np.ndarray, F: np.ndarray) -> float:
    """The area that caps the boundary loops of the piece ``F`` (T, 3): a loop of perimeter P is
    capped by at most P^2 / (4 pi); 0 on a closed piece."""
    und = np.sort(face_edges(F), axis=1)
    m = len(V)
    key = und[:, 0] * m + und[:, 1]
    _, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
    bnd = und[cnt[inv] == 1]
    if not len(bnd):
        return 0.0
    loop = connected_components(m, bnd)[bnd[:, 0]]
    ln = np.sqrt(((V[bnd[:, 0]] - V[bnd[:, 1]]) ** 2).sum(1))
    per = np.bincount(np.unique(loop, return_inverse=True)[1], weights=ln)
    return float((per**2).sum() / (4 * np.pi))


def _raise_too_large(
    P: np.ndarray, corners: np.ndarray, D: float, A: float, caps: float, what: str | None, given: bool
) -> None:
    """Raise the refusal of a polygon of diameter at least ``D`` on a piece of area ``A`` whose small
    holes are capped by ``caps``: for a ``given`` diameter (a placed polygon named ``what``)
    :class:`BeyondSurfaceError` with the longest side that fits, else :class:`PolygonError` naming
    its two farthest corners ``P`` (n, 3)."""
    if given:
        most = float(np.sqrt((A + caps) / (0.75 * np.pi)))
        raise BeyondSurfaceError(
            f"{what} cannot be injective on this piece of surface: two of its corners are {D:.4g} apart "
            "along "
            f"it, and no geodesic ball that large fits here (area {A:.4g}; it needs a regular geodesic ball "
            "of "
            f"area at least 0.79 pi D^2 = {0.79 * np.pi * D**2:.4g}); make every side shorter than "
            f"{most:.4g}",
            most,
        )
    i, j = np.unravel_index(np.argmax(((P[:, None] - P[None]) ** 2).sum(-1)), (len(P), len(P)))
    raise PolygonError(
        f"the polygon is too large to be injective: corners {int(corners[i])} and {int(corners[j])} are "
        f"{D:.4g} "
        f"apart, and no geodesic ball that large fits on this piece of surface (area {A:.4g}; a polygon "
        "needs "
        f"a regular geodesic ball of area at least 0.79 pi D^2 = {0.79 * np.pi * D**2:.4g}); pick "
        "corners closer "
        "together"
    )
