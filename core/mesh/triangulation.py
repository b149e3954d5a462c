"""Faces as given (a (T, k) array or a list of polygons) -> triangles, with the input checked.

Quads are split along their first diagonal (0-2, as Blender does for convex quads) unless that
split folds over (a concave quad), makes a needle the other split avoids, or duplicates a
triangle of another face (two folded quads sharing three vertices, as on beast.obj): then along
1-3. Polygons with 5..:data:`MAX_EAR_CLIP` vertices are ear-clipped in their best-fit plane,
always cutting the ear with the shortest diagonal; larger ones are fanned from their first vertex.
Vectorised over all faces of one size.
"""

from __future__ import annotations

import numpy as np

from ..inputs import parse_faces

# polygons up to this many vertices are ear-clipped (O(k^3) each, vectorised); larger: fanned
MAX_EAR_CLIP = 64
# sin of a triangle's smallest angle below which a quad split counts as a needle (the region
# validation refuses 1e-5 rad)
_NEEDLE = 1e-4


def triangulate(faces, vertices: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Faces as a (T, k) int array or a list of polygons -> ((T', 3) int64 triangles, (T',) origin).

    ``origin[t]`` is the index of the input face triangle t comes from. With ``vertices`` (M, 3)
    quads and n-gons are split as the module docstring says (valid input stays valid); without,
    they are fanned from their first vertex. Raises :class:`MeshError` for malformed faces.
    """
    V = None if vertices is None else np.asarray(vertices, dtype=np.float64)
    flat, sizes = parse_faces(faces, None if V is None else len(V))
    if len(sizes) and sizes[0] == 3 and len(flat) == 3 * len(sizes):
        # all triangles (sizes >= 3 each and 3 per face on average: every one is 3): nothing to split
        return flat.reshape(-1, 3).astype(np.int64, copy=False), np.arange(len(sizes), dtype=np.int64)
    start = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    tris, origin = [], []
    for k in np.unique(sizes):
        fid = np.flatnonzero(sizes == k)
        P = flat[start[fid][:, None] + np.arange(k)]  # (f, k)
        if k == 3:
            t, o = P, fid
        elif V is None or k > MAX_EAR_CLIP or not np.isfinite(V[P]).all():
            t, o = _fan(P, fid)
        elif k == 4:
            t, o = _split_quads(V, P, fid)
        else:
            t, o = _ear_clip(V, P, fid)
        tris.append(t)
        origin.append(o)
    if not tris:
        return np.zeros((0, 3), dtype=np.int64), np.zeros(0, dtype=np.int64)
    tris, origin = np.concatenate(tris), np.concatenate(origin)
    order = np.argsort(origin, kind="stable")  # input face order
    tris, origin = tris[order], origin[order]
    if V is not None and (sizes == 4).any():
        tris = _undo_duplicate_quad_splits(V, tris, origin, flat, start, sizes)
    return tris.astype(np.int64, copy=False), origin


def _fan(P, fid):
    k = P.shape[1]
    t = np.stack([np.repeat(P[:, :1], k - 2, 1), P[:, 1:-1], P[:, 2:]], axis=2).reshape(-1, 3)
    return t, np.repeat(fid, k - 2)


def _tri_quality(V, t):
    """(.., 3) triangles -> (normal (.., 3) unnormalised, sin of the smallest angle (..,))."""
    a, b, c = V[t[..., 0]], V[t[..., 1]], V[t[..., 2]]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        n = np.cross(b - a, c - a)
        ln = np.sort(
            np.stack(
                [
                    np.linalg.norm(b - a, axis=-1),
                    np.linalg.norm(c - b, axis=-1),
                    np.linalg.norm(a - c, axis=-1),
                ],
                -1,
            ),
            axis=-1,
        )
        q = np.linalg.norm(n, axis=-1) / (ln[..., 1] * ln[..., 2])
    return n, np.nan_to_num(q)


def _quad_splits(P):
    a, b, c, d = P.T
    return np.stack([np.c_[a, b, c], np.c_[a, c, d]], 1), np.stack([np.c_[b, c, d], np.c_[b, d, a]], 1)


def _split_quads(V, P, fid):
    sa, sb = _quad_splits(P)  # (f, 2, 3)
    na, qa = _tri_quality(V, sa)
    nb, qb = _tri_quality(V, sb)

    def fold(n):
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.nan_to_num(
                (n[:, 0] * n[:, 1]).sum(-1)
                / (np.linalg.norm(n[:, 0], axis=-1) * np.linalg.norm(n[:, 1], axis=-1))
            )

    fa, fb = fold(na), fold(nb)
    qa, qb = qa.min(1), qb.min(1)
    other = ((fa < 0) & (fb > fa)) | ((qa < _NEEDLE) & (qb > qa))
    t = np.where(other[:, None, None], sb, sa).reshape(-1, 3)
    return t, np.repeat(fid, 2)


def _repeated(tris: np.ndarray) -> np.ndarray:
    """(T,) True for triangles whose vertex set occurs more than once."""
    s = np.sort(tris, axis=1)
    m = int(s.max()) + 1 if len(s) else 1
    if m < 2_000_000:  # m**3 < 2**63: one int64 key each
        key = (s[:, 0] * m + s[:, 1]) * m + s[:, 2]
        _, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
    else:
        _, inv, cnt = np.unique(s, axis=0, return_inverse=True, return_counts=True)
    return cnt[inv.ravel()] > 1


def _undo_duplicate_quad_splits(V, tris, origin, flat, start, sizes):
    """Quads whose split duplicates a triangle of another face take their other diagonal."""
    dup = _repeated(tris)
    if not dup.any():
        return tris
    quads = np.unique(origin[dup])
    quads = quads[sizes[quads] == 4]
    if len(quads) == 0:
        return tris
    P = flat[start[quads][:, None] + np.arange(4)]
    sa, sb = _quad_splits(P)
    tris = tris.copy()
    rows = np.flatnonzero(np.isin(origin, quads))  # two per quad, in order
    cur = tris[rows].reshape(-1, 2, 3)
    is_a = (cur == sa).all((1, 2))
    tris[rows] = np.where(is_a[:, None, None], sb, sa).reshape(-1, 3)
    # keep the flip only where it removed the duplicate without making another
    still = _repeated(tris)[rows].reshape(-1, 2).any(1)
    if still.any():
        back = rows.reshape(-1, 2)[still].ravel()
        tris[back] = cur[still].reshape(-1, 3)
    return tris


def _in_newell_planes(X: np.ndarray) -> np.ndarray:
    """(f, k, 3) polygons -> (f, k, 2) their coordinates in their Newell planes (the plane of the
    area vector), counter-clockwise; the first side along the first axis."""
    Xn = np.roll(X, -1, axis=1)
    nrm = np.stack(
        [
            ((X[..., 1] - Xn[..., 1]) * (X[..., 2] + Xn[..., 2])).sum(1),
            ((X[..., 2] - Xn[..., 2]) * (X[..., 0] + Xn[..., 0])).sum(1),
            ((X[..., 0] - Xn[..., 0]) * (X[..., 1] + Xn[..., 1])).sum(1),
        ],
        1,
    )
    ln = np.linalg.norm(nrm, axis=1)
    nrm = np.where(ln[:, None] > 0, nrm / np.where(ln > 0, ln, 1)[:, None], [0.0, 0.0, 1.0])
    e1 = X[:, 1] - X[:, 0]
    e1 = e1 - (e1 * nrm).sum(1)[:, None] * nrm
    l1 = np.linalg.norm(e1, axis=1)
    e1 = np.where(l1[:, None] > 0, e1 / np.where(l1 > 0, l1, 1)[:, None], [1.0, 0.0, 0.0])
    e2 = np.cross(nrm, e1)
    return np.stack([(X * e1[:, None]).sum(-1), (X * e2[:, None]).sum(-1)], -1)


def _ear_clip(V, P, fid):
    """Ear clipping of f polygons with k vertices each, in their Newell planes, shortest diagonal
    first. A polygon with no ear left (self-overlapping in its plane) cuts its shortest diagonal."""
    f, k = P.shape
    X = V[P]  # (f, k, 3)
    Q = _in_newell_planes(X)
    rows = np.arange(f)
    nxt = np.tile((np.arange(k) + 1) % k, (f, 1))
    prv = np.tile((np.arange(k) - 1) % k, (f, 1))
    alive = np.ones((f, k), dtype=bool)
    out = []
    scale = np.abs(Q).max((1, 2))[:, None] + 1e-300

    def cross(o, a, b):
        return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (
            b[..., 0] - o[..., 0]
        )

    for _ in range(k - 3):
        A = np.take_along_axis(Q, prv[..., None], 1)
        C = np.take_along_axis(Q, nxt[..., None], 1)
        convex = cross(A, Q, C) > 1e-12 * scale**2
        # a reflex vertex inside (or on) the ear spoils it
        reflex = alive & ~convex
        inside = (
            (cross(A[:, :, None], Q[:, :, None], Q[:, None]) >= 0)
            & (cross(Q[:, :, None], C[:, :, None], Q[:, None]) >= 0)
            & (cross(C[:, :, None], A[:, :, None], Q[:, None]) >= 0)
        )  # (f, ear i, vertex j)
        own = (
            (np.arange(k)[None, None] == np.arange(k)[None, :, None])
            | (np.arange(k)[None, None] == prv[:, :, None])
            | (np.arange(k)[None, None] == nxt[:, :, None])
        )
        blocked = (inside & reflex[:, None, :] & ~own).any(2)
        diag = (
            (np.take_along_axis(X, prv[..., None], 1) - np.take_along_axis(X, nxt[..., None], 1)) ** 2
        ).sum(-1)
        ear = alive & convex & ~blocked
        score = np.where(ear, diag, np.inf)
        none = ~ear.any(1)
        score[none] = np.where(alive[none], diag[none], np.inf)
        i = np.argmin(score, axis=1)
        p, q = prv[rows, i], nxt[rows, i]
        out.append(np.stack([P[rows, p], P[rows, i], P[rows, q]], 1))
        alive[rows, i] = False
        nxt[rows, p] = q
        prv[rows, q] = p
    i = np.argmax(alive, axis=1)
    out.append(np.stack([P[rows, prv[rows, i]], P[rows, i], P[rows, nxt[rows, i]]], 1))
    t = np.stack(out, 1).reshape(-1, 3)
    return t, np.repeat(fid, k - 2)
