"""A lower bound of the length of a path on the surface between two of its points, sharper than their
chord where the surface bends away from it: the section bound of the rim certificate.

Any path on the surface M from y to p crosses every plane H that separates them, at a point z of
M ∩ H. For the plane through m = y + λ (p - y) normal to p - y, with c = |p - y|, such a z is
sqrt((λc)² + ρ²) from y and sqrt(((1 - λ)c)² + ρ²) from p, where ρ = |z - m|; so the path is at
least sqrt((λc)² + ρ²) + sqrt(((1 - λ)c)² + ρ²) long, with ρ the distance from m to M ∩ H (the
union of the sections of the faces that cross H). On a surface that bends, the chord runs through
the air or the solid and ρ is about the sagitta; on a flat one ρ is 0 and the bound is the chord.
Several planes (:data:`SECTION_FRACTIONS`) each give a bound; the largest holds.
"""

from __future__ import annotations

import numpy as np

#: where along the chord y -> p the cutting planes lie (fractions λ of it)
SECTION_FRACTIONS = (1 / 6, 2 / 6, 3 / 6, 4 / 6, 5 / 6)


class Surface:
    """The whole mesh the paths run on: vertices (M, 3), faces (T, 3) (every face, every piece: a
    path may pass anywhere on it). Its longest edge is found once, when first needed; the faces
    near a box are cut out for a box somewhat larger, and later boxes inside it reuse them."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray):
        self.V, self.F = vertices, faces
        self._longest: float | None = None
        self._near: tuple | None = None  # (lo, hi, triangles (t, 3, 3), centres (t, 3), extents (t, 1))

    def longest_edge(self) -> float:
        if self._longest is None:
            V, F, top = self.V, self.F, 0.0
            for s in range(0, len(F), 1 << 18):  # in chunks: no copy of the whole mesh's triangles
                f = F[s : s + (1 << 18)]
                for i in range(3):
                    e = np.sqrt(((V[f[:, i]] - V[f[:, i - 1]]) ** 2).sum(1))
                    with np.errstate(invalid="ignore"):
                        top = max(top, float(np.nanmax(e, initial=0.0)))
            self._longest = top
        return self._longest

    def triangles_in(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """(t, 3, 3) the faces that may have a point in the box [lo, hi] (3,) (a face's points are
        within its longest edge of each of its vertices, and within its extent of its centre)."""
        if self._near is None or (lo < self._near[0]).any() or (hi > self._near[1]).any():
            grow = 0.5 * (hi - lo).max()
            blo, bhi = lo - grow, hi + grow
            pad = self.longest_edge()
            with np.errstate(invalid="ignore"):
                inb = ((self.V >= blo - pad) & (self.V <= bhi + pad)).all(1)
            T = self.V[self.F[inb[self.F].any(1)]]
            cen = T.mean(1)
            rad = np.sqrt(((T - cen[:, None]) ** 2).sum(-1)).max(1)
            # a face with a NaN vertex gets no extent and is skipped: it bounds nothing
            ok = np.flatnonzero(np.isfinite(cen).all(1) & np.isfinite(rad))
            self._near = (blo, bhi, T[ok], cen[ok], rad[ok, None])
        _, _, T, cen, rad = self._near
        return T[((cen >= lo - rad) & (cen <= hi + rad)).all(1)]


def plane_reach(tri: np.ndarray, m: np.ndarray, u: np.ndarray, cap: np.ndarray) -> np.ndarray:
    """(q,) min(cap[j], distance from m[j] to the section of the triangles ``tri`` (t, 3, 3) by the
    plane through m[j] (q, 3) normal to the unit u[j] (q, 3)); triangles farther than cap[j] (q,)
    from m[j] are skipped (they cannot come closer)."""
    out = cap.astype(np.float64).copy()
    if len(tri) == 0 or len(m) == 0:
        return out
    cen = tri.mean(1)
    rad = np.sqrt(((tri - cen[:, None]) ** 2).sum(-1)).max(1)
    step = max(1, (1 << 20) // len(tri))
    for s in range(0, len(m), step):
        sl = slice(s, s + step)
        dc = np.sqrt(((cen[None] - m[sl, None]) ** 2).sum(-1))
        j, f = np.nonzero(dc <= cap[sl, None] + rad[None])
        if len(j) == 0:
            continue
        j += s
        t = tri[f]
        sd = np.einsum("kvi,ki->kv", t - m[j][:, None], u[j])
        # a vertex on the plane counts on the near side; a face crosses when it has both sides,
        # and then exactly two of its edges change side: their crossings bound its section
        neg = sd <= 0
        cross = neg.any(1) & ~neg.all(1)
        j, t, sd, neg = j[cross], t[cross], sd[cross], neg[cross]
        pts = []
        for a, b in ((0, 1), (1, 2), (2, 0)):
            ch = neg[:, a] != neg[:, b]
            w = np.where(ch, sd[:, a] / np.where(ch, sd[:, a] - sd[:, b], 1.0), np.nan)
            pts.append(t[:, a] + w[:, None] * (t[:, b] - t[:, a]))
        P = np.stack(pts, 1)  # (k, 3, 3): the two crossings, and a NaN row for the third edge
        first = np.argmax(np.isfinite(P[:, :, 0]), axis=1)
        last = 2 - np.argmax(np.isfinite(P[:, ::-1, 0]), axis=1)
        A, B = P[np.arange(len(P)), first], P[np.arange(len(P)), last]
        AB = B - A
        L2 = (AB**2).sum(1)
        w = np.clip(((m[j] - A) * AB).sum(1) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
        dist = np.sqrt(((A + w[:, None] * AB - m[j]) ** 2).sum(1))
        dist[~np.isfinite(dist)] = 0.0  # a face with a NaN vertex bounds nothing
        np.minimum.at(out, j, dist)
    return out


def reach_for(a: np.ndarray, b: np.ndarray, target: np.ndarray) -> np.ndarray:
    """(q,) a ρ >= the root of sqrt(a² + ρ²) + sqrt(b² + ρ²) = target (0 where a + b >= target):
    beyond it the bound reaches the target. Squaring twice, sqrt(b² + ρ²) = (target² + b² - a²) /
    (2 target); the root is taken a hair long for its rounding."""
    with np.errstate(divide="ignore", invalid="ignore"):
        r2 = ((target**2 + b**2 - a**2) / (2 * target)) ** 2 - b**2
    rho = np.sqrt(np.maximum(np.nan_to_num(r2), 0.0)) * (1.0 + 1e-9)
    return np.where(a + b >= target, 0.0, rho)


def section_bound(surface: Surface, Y: np.ndarray, X: np.ndarray, target: np.ndarray) -> np.ndarray:
    """(q,) lower bounds of the length of any path on ``surface`` from Y[j] to X[j] ((q, 3) each):
    at least |X[j] - Y[j]|, and as sharp as the planes of :data:`SECTION_FRACTIONS` make it, up
    to ``target`` (q,) (a bound is not sharpened past its target)."""
    D = X - Y
    c = np.sqrt((D**2).sum(1))
    best = c.copy()
    todo = (best < target) & (c > 0)
    if not todo.any():
        return best
    u = D / np.where(c > 0, c, 1.0)[:, None]
    # the bisector's plane needs the widest reach (the other planes' roots are smaller)
    cap_max = float(reach_for(0.5 * c[todo], 0.5 * c[todo], target[todo] * (1.0 + 1e-8)).max())
    lo = np.minimum(X[todo], Y[todo]).min(0) - cap_max
    hi = np.maximum(X[todo], Y[todo]).max(0) + cap_max
    tri = surface.triangles_in(lo, hi)
    for lam in SECTION_FRACTIONS:
        k = np.flatnonzero(todo)
        if len(k) == 0:
            break
        a, b = lam * c[k], (1.0 - lam) * c[k]
        # a little past the root, so that a face beyond the cap settles the pair despite the margin
        cap = reach_for(a, b, target[k] * (1.0 + 1e-8))
        rho = plane_reach(tri, Y[k] + lam * D[k], u[k], cap)
        # rounding of the crossings: the bound is taken a hair short
        got = (np.sqrt(a**2 + rho**2) + np.sqrt(b**2 + rho**2)) * (1.0 - 1e-9)
        best[k] = np.maximum(best[k], got)
        todo[k] = best[k] < target[k]
    return best
