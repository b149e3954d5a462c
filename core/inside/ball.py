"""The area a polygon's regular geodesic ball needs, against the area its piece of surface has: a
refusal of polygons too large to be injective, before any geodesic is propagated."""

from __future__ import annotations

import numpy as np

from ..errors import BeyondSurfaceError, PolygonError
from ..mesh.tables import connected_components, face_edges, index_mask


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


class MeshPieces:
    """What :func:`refuse_too_large` needs of a whole mesh, computed on first need and kept for
    the next polygon on the same mesh (a redo step, a drag): the mesh's area estimate and area,
    its vertices' connected pieces with each piece's area and the caps of its boundary loops, and
    which vertices have a face. Kept for the arrays it was computed on: every use compares the
    mesh it is given with a copy of those, and a changed mesh is computed again."""

    def __init__(self) -> None:
        self._mesh: tuple | None = None
        self._kept: dict = {}

    def of(self, V: np.ndarray, F: np.ndarray) -> MeshPieces:
        """This object, holding what it computes for the mesh (V (M, 3), F (T, 3)) from now on."""
        if self._mesh is None or not _same_mesh(self._mesh, V, F):
            self._mesh = (np.array(V, dtype=np.float64), np.array(F, dtype=np.int64))
            self._kept = {}
        return self

    def _get(self, name: str, compute):
        if name not in self._kept:
            self._kept[name] = compute()
        return self._kept[name]

    @property
    def area_estimate(self) -> float:
        """The mesh's area from every s-th face (s = T // 4096): no O(mesh) pass before it is needed."""
        V, F = self._mesh
        s = max(1, len(F) // 4096)
        return self._get("estimate", lambda: s * float(_face_areas(V, F[::s]).sum()))

    @property
    def face_areas(self) -> np.ndarray:
        """(T,) the triangles' areas (0 where not finite)."""
        return self._get("areas", lambda: _face_areas(*self._mesh))

    @property
    def labels(self) -> np.ndarray:
        """(M,) the connected piece of every vertex (the smallest vertex index in it)."""
        V, F = self._mesh
        return self._get("labels", lambda: connected_components(len(V), face_edges(F)))

    @property
    def used(self) -> np.ndarray:
        """(M,) bool: the vertex belongs to a face."""
        V, F = self._mesh
        return self._get("used", lambda: index_mask(len(V), F.ravel()))

    def piece_area(self, label: int) -> float:
        """The area of the piece ``label``."""
        V, F = self._mesh
        return self._get(
            ("area", int(label)), lambda: float(self.face_areas[self.labels[F[:, 0]] == label].sum())
        )

    def piece_caps(self, label: int) -> float:
        """The area capping the boundary loops of the piece ``label`` (:func:`_boundary_caps`)."""
        V, F = self._mesh
        return self._get(("caps", int(label)), lambda: _boundary_caps(V, F[self.labels[F[:, 0]] == label]))

    def refuse_too_large(
        self, corners: np.ndarray, D: float | None = None, what: str | None = None, points=None
    ) -> None:
        """:func:`refuse_too_large` on the mesh this holds (after :meth:`of`)."""
        P = self._mesh[0][corners] if points is None else np.asarray(points, dtype=np.float64)
        given = D is not None
        if not given:
            D = float(np.sqrt(((P[:, None] - P[None]) ** 2).sum(-1)).max())
        need = 0.75 * np.pi * D**2
        # small against the whole mesh: skip, on an estimate of the mesh's area from sampled faces
        # (no O(mesh) pass for the usual small polygon; a wrong skip only costs time: the
        # injectivity tests after the propagations refuse such a polygon too)
        if not need > self.area_estimate / 50:
            return
        if not need > self.face_areas.sum() / 50:
            return
        lab = self.labels
        same = lab[corners] == lab[corners[0]]
        if not same.all():
            raise PolygonError(
                f"corners {corners[~same].tolist()} are on a different connected part of the mesh "
                f"than corner {int(corners[0])}; pick all corners on one piece"
            )
        A = self.piece_area(lab[corners[0]])
        if not need > A:
            return
        caps = self.piece_caps(lab[corners[0]])
        if caps > 0.1 * A:
            return
        if need > A + caps:
            _raise_too_large(P, corners, D, A, caps, what, given)

    @classmethod
    def once(cls, V: np.ndarray, F: np.ndarray) -> MeshPieces:
        """For one use on (V, F): the arrays are not copied (nothing is kept to compare with)."""
        out = cls()
        out._mesh = (V, F)
        return out


def _same_mesh(kept: tuple, V: np.ndarray, F: np.ndarray) -> bool:
    """Whether (V, F) holds the same numbers as ``kept`` (NaN equal to NaN)."""
    V0, F0 = kept
    V, F = np.asarray(V), np.asarray(F)
    return (
        V.shape == V0.shape
        and F.shape == F0.shape
        and np.array_equal(F, F0)
        and np.array_equal(V, V0, equal_nan=True)
    )


def refuse_too_large(
    V: np.ndarray,
    F: np.ndarray,
    corners: np.ndarray,
    D: float | None = None,
    what: str | None = None,
    *,
    pieces: MeshPieces | None = None,
    points: np.ndarray | None = None,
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
    lengths), ``what`` naming the polygon in the message. ``pieces``: a :class:`MeshPieces` kept
    across polygons on this mesh (what depends on the mesh alone is then computed once).
    ``points`` (n, 3): where the corners are, when not at the vertices ``corners`` (corners on
    faces: ``corners`` are then vertices of their faces, on the same piece).
    """
    mesh = pieces.of(V, F) if pieces is not None else MeshPieces.once(V, F)
    mesh.refuse_too_large(corners, D, what, points)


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
