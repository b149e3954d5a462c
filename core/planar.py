"""Planar generalized barycentric coordinates of the origin, vectorised over many polygons.

All functions take ``polygons`` of shape (r, n, 2): r planar polygons with n vertices each (the
gradient polygons g_i = exp_p^{-1}(v_i) of r surface points), and return (r, n) coordinates
b of the origin: sum_i b_i = 1 and sum_i b_i g_i = 0.

Robustness: every polygon is first scaled by its largest vertex norm (coordinates are
similarity invariant), the origin on a vertex gives the Kronecker delta (Lagrange) and the
origin on a side gives the 1-D hat functions (edge linearity). No NaN/Inf is produced, also
within 1e-300 of a side, for points inside or on the polygon.

References: Hormann & Floater 2006 (mean value, arbitrary polygons); Floater, Hormann & Kós
2006 (the three-point family: Wachspress p=0, mean value p=1, discrete harmonic p=2);
Hormann & Sukumar 2008 (maximum entropy with the edge-based prior).
"""
from __future__ import annotations

import numpy as np

PLANAR_KINDS = ("mean_value", "wachspress", "discrete_harmonic", "maximum_entropy")

# relative distance (to the polygon's size) below which the origin counts as on a vertex
_VERTEX_EPS = 1e-13


def _prepare(polygons: np.ndarray):
    g = np.asarray(polygons, dtype=np.float64)
    if g.ndim == 2:
        g = g[None]
    if g.ndim != 3 or g.shape[2] != 2 or g.shape[1] < 3:
        raise ValueError(f"polygons must have shape (r, n>=3, 2), got {np.shape(polygons)}")
    r = np.sqrt(np.einsum("rnk,rnk->rn", g, g))
    scale = r.max(axis=1)
    scale[~(scale > 0)] = 1.0
    g = g / scale[:, None, None]
    r = r / scale[:, None]
    return g, r


def _lagrange(b: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Overwrite rows whose origin sits on a vertex with the Kronecker delta."""
    at = r <= _VERTEX_EPS
    rows = at.any(axis=1)
    if rows.any():
        k = np.argmin(r[rows], axis=1)
        b[rows] = 0.0
        b[np.flatnonzero(rows), k] = 1.0
    return b


def _normalise(w: np.ndarray) -> np.ndarray:
    s = w.sum(axis=1, keepdims=True)
    bad = ~np.isfinite(s) | (s == 0)
    s[bad] = 1.0
    b = w / s
    b[bad[:, 0]] = 0.0
    return b


def mean_value(polygons: np.ndarray) -> np.ndarray:
    """Mean value coordinates (Hormann & Floater 2006) of the origin; valid for non-convex polygons.

    polygons: (r, n, 2) -> (r, n). w_i = (tan(a_{i-1}/2) + tan(a_i/2)) / |g_i|, with a_i the signed
    angle at the origin between g_i and g_{i+1}. The weights are multiplied by a common factor
    (min_j |g_j| and, near a side m, cot(a_m/2) evaluated in a form that stays finite) so that
    they stay finite on vertices and sides.
    """
    g, r = _prepare(polygons)
    g1 = np.roll(g, -1, axis=1)
    r1 = np.roll(r, -1, axis=1)
    two_a = g[..., 0] * g1[..., 1] - g[..., 1] * g1[..., 0]      # 2 * signed area(0, g_i, g_{i+1})
    dot = np.einsum("rnk,rnk->rn", g, g1)
    rr = r * r1
    plus = rr + dot            # = rr (1 + cos a) >= 0, zero when the origin is on side i
    minus = rr - dot           # = rr (1 - cos a) >= 0
    # tan(a/2) = two_a / plus = minus / two_a; use the form whose denominator is large
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(plus >= minus, two_a / np.where(plus > 0, plus, 1.0),
                     minus / np.where(two_a != 0, two_a, 1.0))
    # side closest to being straight through the origin (angle near pi)
    rel = np.where(rr > 0, plus / np.where(rr > 0, rr, 1.0), 2.0)
    m = np.argmin(rel, axis=1)
    idx = np.arange(g.shape[0])
    near = rel[idx, m] < 1.0
    # factor = cot(a_m/2) = two_a_m / minus_m (finite because minus_m ~ 2 rr there)
    fac = np.ones(g.shape[0])
    mm = minus[idx, m]
    fac[near] = two_a[idx, m][near] / np.where(mm[near] > 0, mm[near], 1.0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ts = t * fac[:, None]
    # the term of side m itself is exactly 1 after scaling (tan * cot), whatever the rounding
    ts[idx[near], m[near]] = 1.0
    ts = np.where(np.isfinite(ts), ts, 0.0)
    rmin = r.min(axis=1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv_r = np.where(r > 0, rmin / np.where(r > 0, r, 1.0), 0.0)
    w = (np.roll(ts, 1, axis=1) + ts) * inv_r
    return _lagrange(_normalise(w), r)


def _three_point(polygons: np.ndarray, p: int) -> np.ndarray:
    """Floater–Hormann–Kós three-point coordinates, product form (no division by the areas).

    w_i = (r_{i+1}^p A_{i-1} - r_i^p B_i + r_{i-1}^p A_i) * prod_{j != i-1, i} A_j
    with A_i = area(0, g_i, g_{i+1}) and B_i = area(0, g_{i-1}, g_{i+1}).
    """
    g, r = _prepare(polygons)
    n = g.shape[1]
    g1 = np.roll(g, -1, axis=1)
    gm = np.roll(g, 1, axis=1)
    A = 0.5 * (g[..., 0] * g1[..., 1] - g[..., 1] * g1[..., 0])
    B = 0.5 * (gm[..., 0] * g1[..., 1] - gm[..., 1] * g1[..., 0])
    rp = r ** p if p else np.ones_like(r)
    Am = np.roll(A, 1, axis=1)
    c = np.roll(rp, -1, axis=1) * Am - rp * B + np.roll(rp, 1, axis=1) * A
    # prod over j not in {i-1, i}: prefix/suffix products would be O(n); n is small, loop over i
    w = np.empty_like(c)
    for i in range(n):
        keep = [j for j in range(n) if j not in ((i - 1) % n, i)]
        w[:, i] = c[:, i] * np.prod(A[:, keep], axis=1)
    return _lagrange(_normalise(w), r)


def wachspress(polygons: np.ndarray) -> np.ndarray:
    """Wachspress coordinates (rational, defined for convex polygons). (r, n, 2) -> (r, n)."""
    return _three_point(polygons, 0)


def discrete_harmonic(polygons: np.ndarray) -> np.ndarray:
    """Discrete harmonic (cotangent) coordinates; defined for convex polygons (may be negative
    inside some). (r, n, 2) -> (r, n)."""
    return _three_point(polygons, 2)


def maximum_entropy(polygons: np.ndarray, tol: float = 1e-13, max_iter: int = 60) -> np.ndarray:
    """Maximum entropy coordinates (Hormann & Sukumar 2008) with the edge-based prior.

    b_i = m_i exp(-l . g_i) / Z, with l the minimiser of log sum_i m_i exp(-l . g_i) (convex;
    damped Newton, all points at once) and prior m_i ~ prod_{j != i-1, i} rho_j,
    rho_j = |g_j| + |g_{j+1}| - |g_{j+1} - g_j| (zero on side j), which gives Lagrange and edge
    linearity. Defined for the origin inside the convex hull. (r, n, 2) -> (r, n).
    """
    g, r = _prepare(polygons)
    n = g.shape[1]
    g1 = np.roll(g, -1, axis=1)
    side = np.sqrt(((g1 - g) ** 2).sum(-1))
    rho = np.maximum(r + np.roll(r, -1, axis=1) - side, 0.0)
    prior = np.empty_like(rho)
    for i in range(n):
        keep = [j for j in range(n) if j not in ((i - 1) % n, i)]
        prior[:, i] = np.prod(rho[:, keep], axis=1)
    prior = _normalise(prior)
    lam = np.zeros((g.shape[0], 2))
    active = np.ones(g.shape[0], dtype=bool)
    logm = np.log(np.where(prior > 0, prior, 1.0))
    dead = prior <= 0

    def log_terms(lam_, rows):
        e = logm[rows] - np.einsum("rnk,rk->rn", g[rows], lam_)
        e[dead[rows]] = -np.inf
        top = e.max(axis=1, keepdims=True)
        w = np.exp(e - top)
        s = w.sum(axis=1, keepdims=True)
        return w / s, (top + np.log(s))[:, 0]      # weights, log Z

    for _ in range(max_iter):
        rows = np.flatnonzero(active)
        if rows.size == 0:
            break
        b, f0 = log_terms(lam[rows], rows)
        gr = g[rows]
        mean = np.einsum("rn,rnk->rk", b, gr)                   # gradient of log Z is -mean
        done = np.sqrt((mean ** 2).sum(1)) < tol
        active[rows[done]] = False
        rows, b, f0, gr, mean = rows[~done], b[~done], f0[~done], gr[~done], mean[~done]
        if rows.size == 0:
            break
        cov = np.einsum("rn,rnk,rnl->rkl", b, gr, gr) - mean[:, :, None] * mean[:, None, :]
        tr = np.trace(cov, axis1=1, axis2=2)
        cov = cov + (1e-300 + 1e-12 * tr)[:, None, None] * np.eye(2)   # degenerate on sides
        step = np.linalg.solve(cov, mean[..., None])[..., 0]     # Newton: lam += cov^-1 mean
        # backtracking line search per row: log Z is convex, so halving finds a decrease
        alpha = np.ones(rows.size)
        pending = np.ones(rows.size, dtype=bool)
        for _ls in range(60):
            k = np.flatnonzero(pending)
            if k.size == 0:
                break
            _, f1 = log_terms(lam[rows[k]] + alpha[k, None] * step[k], rows[k])
            ok = f1 <= (f0[k] - 1e-4 * alpha[k] * np.einsum("rk,rk->r", mean[k], step[k])
                        + 8 * np.finfo(float).eps * np.maximum(1.0, np.abs(f0[k])))  # rounding
            pending[k[ok]] = False
            alpha[k[~ok]] *= 0.5
        alpha[pending] = 0.0
        lam[rows] += alpha[:, None] * step
        active[rows[pending]] = False                            # no progress possible
    b, _ = log_terms(lam, np.arange(g.shape[0]))
    return _lagrange(b, r)


_KINDS = {
    "mean_value": mean_value,
    "wachspress": wachspress,
    "discrete_harmonic": discrete_harmonic,
    "maximum_entropy": maximum_entropy,
}


def planar_coordinates(polygons: np.ndarray, kind: str = "mean_value") -> np.ndarray:
    """Dispatch to one of :data:`PLANAR_KINDS`. (r, n, 2) -> (r, n)."""
    try:
        fn = _KINDS[kind]
    except KeyError:
        raise ValueError(f"unknown planar coordinates {kind!r}; choose one of {PLANAR_KINDS}") from None
    return fn(polygons)
