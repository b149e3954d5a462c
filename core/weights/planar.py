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

from ..errors import PolygonError, SurfaceCoordsError, UndefinedCoordinatesError

PLANAR_KINDS = ("mean_value", "wachspress", "discrete_harmonic", "maximum_entropy")

# relative distance (to the polygon's size) below which the origin counts as on a vertex
_VERTEX_EPS = 1e-13
# distance of the origin from a side's line (polygon scaled to size 1) below which it counts as on
# it, where two consecutive sides are (see _collinear_limit): the limit is then within ~1e-9 of
# the exact value, and the product form would lose about as much to cancellation
_COLLINEAR_EPS = 1e-9
# a straight run's middle vertex is at least this far from the origin (closer: the Lagrange
# regime, where the product form is accurate)
_NEAR_VERTEX = 1e-6


def _prepare(polygons: np.ndarray):
    try:
        g = np.asarray(polygons, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as e:
        raise PolygonError(f"polygons must be an (r, n, 2) array of numbers: {e}") from None
    if g.ndim == 2:
        g = g[None]
    if g.ndim != 3 or g.shape[2] != 2 or g.shape[1] < 3:
        raise PolygonError(f"polygons must have shape (r, n>=3, 2), got {np.shape(polygons)}")
    if not np.isfinite(g).all():
        rows = np.flatnonzero(~np.isfinite(g).all((1, 2)))
        raise PolygonError(f"polygons hold NaN or infinite coordinates (rows {rows[:5].tolist()})")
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
    """Rows divided by their sums; a row whose sum is zero or not finite becomes NaN (the
    coordinates are undefined there: :func:`_checked` refuses it)."""
    s = w.sum(axis=1, keepdims=True)
    bad = ~np.isfinite(s) | (s == 0)
    s[bad] = 1.0
    b = w / s
    b[bad[:, 0]] = np.nan
    return b


def _checked(b: np.ndarray, kind: str) -> np.ndarray:
    """Every returned row sums to 1 and is finite, or we raise (never a silent zero row)."""
    bad = ~np.isfinite(b).all(1)
    bad[~bad] = np.abs(b[~bad].sum(1) - 1.0) > 1e-9 * np.maximum(1.0, np.abs(b[~bad]).max(1))
    if bad.any():
        rows = np.flatnonzero(bad)
        raise UndefinedCoordinatesError(
            f"{kind} coordinates are undefined for {len(rows)} of {len(b)} polygons (rows "
            f"{', '.join(str(int(i)) for i in rows[:5])}{', …' if len(rows) > 5 else ''}): the origin lies "
            "where "
            "their weights sum to zero (outside the polygon, or where a non-convex polygon's weights have a "
            "pole); use mean_value, which is defined for any polygon",
            rows,
        )
    return b


def _log_products(F: np.ndarray):
    """prod_{j != i-1, i} F_j for every i, as (log of the absolute value, sign), without under- or
    overflow for any n (the product of n - 2 areas of a unit-size polygon underflows near n = 200).
    Exact zeros are counted: the product is zero (log -inf) unless every zero factor is excluded."""
    zero = F == 0
    L = np.log(np.abs(np.where(zero, 1.0, F)))
    sg = np.where(F < 0, -1.0, 1.0)
    Lm, zm, sm = np.roll(L, 1, axis=1), np.roll(zero, 1, axis=1), np.roll(sg, 1, axis=1)
    left = zero.sum(1, keepdims=True) - zero - zm
    logp = L.sum(1, keepdims=True) - L - Lm
    sign = np.prod(sg, axis=1, keepdims=True) * sg * sm
    return np.where(left > 0, -np.inf, logp), sign


def _from_logs(logw: np.ndarray, sign: np.ndarray) -> np.ndarray:
    """sign * exp(logw), scaled per row so that its largest entry is 1 (rows of -inf stay 0)."""
    top = np.max(logw, axis=1, keepdims=True)
    top = np.where(np.isfinite(top), top, 0.0)
    return sign * np.exp(logw - top)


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
    two_a = g[..., 0] * g1[..., 1] - g[..., 1] * g1[..., 0]  # 2 * signed area(0, g_i, g_{i+1})
    dot = np.einsum("rnk,rnk->rn", g, g1)
    rr = r * r1
    plus = rr + dot  # = rr (1 + cos a) >= 0, zero when the origin is on side i
    minus = rr - dot  # = rr (1 - cos a) >= 0
    # tan(a/2) = two_a / plus = minus / two_a; use the form whose denominator is large
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(
            plus >= minus, two_a / np.where(plus > 0, plus, 1.0), minus / np.where(two_a != 0, two_a, 1.0)
        )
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
    return _checked(_lagrange(_normalise(w), r), "mean_value")


def _three_point(polygons: np.ndarray, p: int, kind: str) -> np.ndarray:
    """Floater–Hormann–Kós three-point coordinates, product form (no division by the areas).

    w_i = (r_{i+1}^p A_{i-1} - r_i^p B_i + r_{i-1}^p A_i) * prod_{j != i-1, i} A_j
    with A_i = area(0, g_i, g_{i+1}) and B_i = area(0, g_{i-1}, g_{i+1}) (products in log space).

    Where consecutive vectors g_{j0} .. g_{j0+k} (k >= 2) lie on one line through the origin, k
    consecutive areas vanish and every w_i is zero: there :func:`_collinear_limit` takes the limit
    of the normalised coordinates as the origin approaches that line (the same from either side).
    """
    g, r = _prepare(polygons)
    g1 = np.roll(g, -1, axis=1)
    gm = np.roll(g, 1, axis=1)
    A = 0.5 * (g[..., 0] * g1[..., 1] - g[..., 1] * g1[..., 0])
    B = 0.5 * (gm[..., 0] * g1[..., 1] - gm[..., 1] * g1[..., 0])
    rp = r**p if p else np.ones_like(r)
    c = np.roll(rp, -1, axis=1) * np.roll(A, 1, axis=1) - rp * B + np.roll(rp, 1, axis=1) * A
    logp, sign = _log_products(A)
    with np.errstate(divide="ignore"):
        w = _from_logs(logp + np.log(np.abs(c)), sign * np.sign(c))
    # the origin's distance to each side's line (polygon scaled to size 1); on an exactly straight
    # run of sides it is the same for all of them, so a run is never split by the threshold
    side = np.sqrt(((g1 - g) ** 2).sum(-1))
    flat = 2 * np.abs(A) <= _COLLINEAR_EPS * side
    # two consecutive such sides through a vertex far from the origin (else it is the Lagrange
    # regime, which the product form handles): a straight run, the origin on its line
    seed = flat & np.roll(flat, 1, axis=1) & (r > _NEAR_VERTEX)
    rows = np.flatnonzero(seed.any(1) & ~(r <= _VERTEX_EPS).any(1))
    if len(rows):
        w[rows] = _collinear_limit(g[rows], r[rows], A[rows], c[rows], flat[rows], seed[rows], p)
    return _lagrange(_normalise(w), r)


def _collinear_limit(g, r, A, c, flat, seed, p):
    """Limit of the three-point weights where a run of consecutive vectors g_{j0} .. g_{j0+k}
    (k >= 2 areas A_{j0} .. A_{j0+k-1} zero) lies on one line through the origin.

    Move the origin off the line by eps along its normal nu: each zero area becomes eps a_m with
    a_m = nu x (g_{m+1} - g_m) / 2, and B_j (j inside the run) eps nu x (g_{j+1} - g_{j-1}) / 2. Every
    w_i is then O(eps^(k-1)) for the k + 1 vertices of the run and O(eps^k) for the others, so the
    normalised limit lives on the run: w_j = c'_j prod_{m != j-1, j} A'_m, with A' = a on the run
    and A elsewhere, and c'_j = r_{j+1}^p a_{j-1} - r_j^p beta_j + r_{j-1}^p a_j inside the run (its
    O(eps) coefficient; zero for Wachspress, p = 0, whose straight-angle vertices weigh nothing)
    and c_j at the run's two ends. The same limit is reached from both sides: all run weights
    carry one factor eps^(k-1) (also for several runs on the same line). Rows with runs on two
    different lines through the origin have no limit (it depends on the direction of approach):
    NaN, refused by :func:`_checked`.
    """
    q, n = r.shape
    qi = np.arange(q)
    g1, gm = np.roll(g, -1, axis=1), np.roll(g, 1, axis=1)
    # the line's direction: the longest side next to a seed vertex
    j = np.argmax(seed, axis=1)
    d1, d0 = g1[qi, j] - g[qi, j], g[qi, j] - gm[qi, j]
    d = np.where((np.einsum("qk,qk->q", d1, d1) >= np.einsum("qk,qk->q", d0, d0))[:, None], d1, d0)
    u = d / np.sqrt((d**2).sum(1))[:, None]
    # every flat side must lie along that line (several runs on it share the limit); a flat side
    # along another line: the origin is on two lines at once, no limit
    e = g1 - g
    el = np.sqrt((e**2).sum(-1))
    along = np.abs(u[:, None, 0] * e[..., 1] - u[:, None, 1] * e[..., 0]) <= 1e-6 * el
    other = (flat & ~along).any(1) | flat.all(1)
    # nu x d = -u . d for nu = u rotated by +90 degrees
    a = -0.5 * np.einsum("qk,qnk->qn", u, g1 - g)
    beta = -0.5 * np.einsum("qk,qnk->qn", u, g1 - gm)
    F = np.where(flat, a, A)
    logp, sign = _log_products(F)
    inner = flat & np.roll(flat, 1, axis=1)  # both areas next to vertex j vanish
    member = flat | np.roll(flat, 1, axis=1)
    rp = r**p if p else np.ones_like(r)
    if p == 0:
        cd = np.zeros_like(a)
    else:
        cd = np.roll(rp, -1, axis=1) * np.roll(a, 1, axis=1) - rp * beta + np.roll(rp, 1, axis=1) * a
    cc = np.where(inner, cd, c)
    with np.errstate(divide="ignore"):
        logw = np.where(member, logp + np.log(np.abs(cc)), -np.inf)
    w = _from_logs(logw, sign * np.sign(cc))
    w[other] = np.nan
    return w


def wachspress(polygons: np.ndarray) -> np.ndarray:
    """Wachspress coordinates (rational, defined for convex polygons). (r, n, 2) -> (r, n)."""
    return _checked(_three_point(polygons, 0, "wachspress"), "wachspress")


def discrete_harmonic(polygons: np.ndarray) -> np.ndarray:
    """Discrete harmonic (cotangent) coordinates; defined for convex polygons (may be negative
    inside some). (r, n, 2) -> (r, n)."""
    return _checked(_three_point(polygons, 2, "discrete_harmonic"), "discrete_harmonic")


def maximum_entropy(polygons: np.ndarray, tol: float = 1e-13, max_iter: int = 60) -> np.ndarray:
    """Maximum entropy coordinates (Hormann & Sukumar 2008) with the edge-based prior.

    b_i = m_i exp(-l . g_i) / Z, with l the minimiser of log sum_i m_i exp(-l . g_i) (convex;
    damped Newton, all points at once) and prior m_i ~ prod_{j != i-1, i} rho_j,
    rho_j = |g_j| + |g_{j+1}| - |g_{j+1} - g_j| (zero on side j), which gives Lagrange and edge
    linearity. Defined for the origin inside the convex hull. (r, n, 2) -> (r, n).
    """
    g, r = _prepare(polygons)
    prior = _edge_prior(g, r)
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
        return w / s, (top + np.log(s))[:, 0]  # weights, log Z

    for _ in range(max_iter):
        rows = np.flatnonzero(active)
        if rows.size == 0:
            break
        b, f0 = log_terms(lam[rows], rows)
        gr = g[rows]
        mean = np.einsum("rn,rnk->rk", b, gr)  # gradient of log Z is -mean
        done = np.sqrt((mean**2).sum(1)) < tol
        active[rows[done]] = False
        rows, b, f0, gr, mean = rows[~done], b[~done], f0[~done], gr[~done], mean[~done]
        if rows.size == 0:
            break
        cov = np.einsum("rn,rnk,rnl->rkl", b, gr, gr) - mean[:, :, None] * mean[:, None, :]
        tr = np.trace(cov, axis1=1, axis2=2)
        cov = cov + (1e-300 + 1e-12 * tr)[:, None, None] * np.eye(2)  # degenerate on sides
        step = np.linalg.solve(cov, mean[..., None])[..., 0]  # Newton: lam += cov^-1 mean
        alpha, pending = _backtrack(log_terms, rows, lam[rows], step, f0, mean)
        lam[rows] += alpha[:, None] * step
        active[rows[pending]] = False  # no progress possible
    b, _ = log_terms(lam, np.arange(g.shape[0]))
    return _checked(_lagrange(b, r), "maximum_entropy")


def _edge_prior(g: np.ndarray, r: np.ndarray) -> np.ndarray:
    """The edge-based prior of maximum entropy coordinates, (r, n): m_i ~ prod_{j != i-1, i} rho_j
    with rho_j = |g_j| + |g_{j+1}| - |g_{j+1} - g_j| (zero on side j), normalised; ``g`` (r, n, 2)
    the polygons, ``r`` (r, n) their corners' lengths."""
    g1 = np.roll(g, -1, axis=1)
    side = np.sqrt(((g1 - g) ** 2).sum(-1))
    rho = np.maximum(r + np.roll(r, -1, axis=1) - side, 0.0)
    logp, _ = _log_products(rho)  # rho >= 0: no signs
    return _normalise(_from_logs(logp, np.ones_like(rho)))


def _backtrack(
    log_terms, rows: np.ndarray, lam: np.ndarray, step: np.ndarray, f0: np.ndarray, mean: np.ndarray
):
    """Backtracking (Armijo) line search per row for the Newton steps ``step`` (q, 2) of polygons
    ``rows`` (q,) from ``lam`` (q, 2), where ``log_terms(lam_k, rows_k)`` gives (weights, log Z),
    ``f0`` (q,) is log Z at ``lam`` and ``-mean`` (q, 2) its gradient. log Z is convex, so halving
    finds a decrease. Returns (step lengths (q,), rows that found none (q,) bool, their length set to 0)."""
    alpha = np.ones(len(step))
    pending = np.ones(len(step), dtype=bool)
    for _ls in range(60):
        k = np.flatnonzero(pending)
        if k.size == 0:
            break
        _, f1 = log_terms(lam[k] + alpha[k, None] * step[k], rows[k])
        ok = f1 <= (
            f0[k]
            - 1e-4 * alpha[k] * np.einsum("rk,rk->r", mean[k], step[k])
            + 8 * np.finfo(float).eps * np.maximum(1.0, np.abs(f0[k]))
        )  # rounding
        pending[k[ok]] = False
        alpha[k[~ok]] *= 0.5
    alpha[pending] = 0.0
    return alpha, pending


_KINDS = {
    "mean_value": mean_value,
    "wachspress": wachspress,
    "discrete_harmonic": discrete_harmonic,
    "maximum_entropy": maximum_entropy,
}


def planar_coordinates(polygons: np.ndarray, kind: str = "mean_value") -> np.ndarray:
    """Dispatch to one of :data:`PLANAR_KINDS`. (r, n, 2) -> (r, n)."""
    if not isinstance(kind, str) or kind not in _KINDS:
        raise SurfaceCoordsError(f"unknown planar coordinates {kind!r}; choose one of {PLANAR_KINDS}")
    fn = _KINDS[kind]
    return fn(polygons)
