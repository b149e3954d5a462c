"""Independent references for the tests: closed forms written from the literature, sharing no code
with ``core`` (only NumPy). Each states where it comes from.

Planar coordinates of a point x with respect to a polygon v_1..v_n (the tests pass x = origin and
v_i = g_i, the gradient polygon), surface log maps exp_p^{-1}(v) in closed form on the unit
sphere, a cylinder and a cone, and the cylinder's geodesics (helices).
"""

from __future__ import annotations

import numpy as np


# --------------------------------------------------------------------------- planar
def _signed_angles(g):
    """alpha_i: the signed angle at the origin from g_i to g_{i+1}, from arctan2 of each vector."""
    th = np.arctan2(g[..., 1], g[..., 0])
    return np.angle(np.exp(1j * (np.roll(th, -1, axis=-1) - th)))


def mean_value_tan_half(g):
    """Floater 2003 / Hormann–Floater 2006: w_i = (tan(alpha_{i-1}/2) + tan(alpha_i/2)) / |g_i|,
    normalised. g (r, n, 2), origin strictly inside (not on a side). -> (r, n)."""
    a = _signed_angles(g)
    t = np.tan(a / 2)
    w = (np.roll(t, 1, axis=-1) + t) / np.linalg.norm(g, axis=-1)
    return w / w.sum(-1, keepdims=True)


def _tri_area(a, b, c):
    return 0.5 * (
        (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])
    )


def wachspress_area_ratios(g):
    """Wachspress 1975 (Meyer et al. 2002 form): w_i = C_i / (A_{i-1} A_i), C_i = area(v_{i-1}, v_i,
    v_{i+1}), A_i = area(x, v_i, v_{i+1}); x = origin. Convex polygons. -> (r, n)."""
    o = np.zeros_like(g[..., 0, :])[..., None, :]
    gp, gn = np.roll(g, 1, axis=-2), np.roll(g, -1, axis=-2)
    A = _tri_area(o, g, gn)
    C = _tri_area(gp, g, gn)
    w = C / (np.roll(A, 1, axis=-1) * A)
    return w / w.sum(-1, keepdims=True)


def discrete_harmonic_cotangents(g):
    """Discrete harmonic (cotangent) coordinates (Pinkall–Polthier 1993; Eck et al. 1995):
    w_i = cot(angle at v_{i-1} in triangle (x, v_{i-1}, v_i)) + cot(angle at v_{i+1} in triangle
    (x, v_i, v_{i+1})), the two angles opposite the edge x v_i. x = origin. -> (r, n)."""

    def cot_at(a, b, c):  # cotangent of the angle at a in triangle (a, b, c)
        u, v = b - a, c - a
        return (u * v).sum(-1) / np.abs(u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0])

    x = np.zeros_like(g)
    gp, gn = np.roll(g, 1, axis=-2), np.roll(g, -1, axis=-2)
    w = cot_at(gp, x, g) + cot_at(gn, g, x)
    return w / w.sum(-1, keepdims=True)


def triangle_area_ratios(g):
    """The unique barycentric coordinates of the origin in a triangle g (r, 3, 2): sub-areas over
    the area (Möbius). -> (r, 3)."""
    o = np.zeros_like(g[..., 0, :])
    a, b, c = g[..., 0, :], g[..., 1, :], g[..., 2, :]
    A = _tri_area(a, b, c)
    return np.stack([_tri_area(o, b, c), _tri_area(a, o, c), _tri_area(a, b, o)], -1) / A[..., None]


def maxent_edge_prior(g):
    """Hormann–Sukumar 2008, edge-based prior: m_i ~ prod_{j not in {i-1, i}} rho_j with
    rho_j = |v_j - x| + |v_{j+1} - x| - |v_{j+1} - v_j|. -> (r, n)."""
    r = np.linalg.norm(g, axis=-1)
    rho = r + np.roll(r, -1, axis=-1) - np.linalg.norm(np.roll(g, -1, axis=-2) - g, axis=-1)
    n = g.shape[-2]
    m = np.stack([np.prod(np.delete(rho, [(i - 1) % n, i], axis=-1), axis=-1) for i in range(n)], -1)
    return m / m.sum(-1, keepdims=True)


def inside_polygon(P, x):
    """Even-odd point-in-polygon test of points x (k, 2) against polygon P (n, 2). -> (k,) bool."""
    res = np.zeros(len(x), dtype=bool)
    n = len(P)
    for i in range(n):
        a, b = P[i], P[(i + 1) % n]
        cond = (a[1] > x[:, 1]) != (b[1] > x[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            xi = a[0] + (x[:, 1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
        res ^= cond & (x[:, 0] < xi)
    return res


# --------------------------------------------------------------------------- log maps
def sphere_log_map(P, C):
    """exp_p^{-1}(c) on the unit sphere: the great-circle direction (c - (p.c) p, normalised) with
    length arccos(p.c), in an arbitrary tangent frame at each p. P (r, 3), C (n, 3) -> (r, n, 2)."""
    cos = np.clip(P @ C.T, -1, 1)
    w = C[None] - cos[..., None] * P[:, None]
    ln = np.linalg.norm(w, axis=-1)
    g3 = w / np.where(ln > 0, ln, 1)[..., None] * np.arccos(cos)[..., None]
    u = np.cross(P, [0.3, 0.5, 0.7])
    u /= np.linalg.norm(u, axis=1)[:, None]
    v = np.cross(P, u)
    return np.stack([(g3 * u[:, None]).sum(-1), (g3 * v[:, None]).sum(-1)], -1)


def cylinder_log_map(theta_p, y_p, theta_c, y_c, radius):
    """exp_p^{-1}(c) on the cylinder of the given radius, points given as (angle, height): the
    cylinder unrolls isometrically onto the plane, (theta, y) -> (radius theta, y); the shortest of
    the unrolled copies is the geodesic. In the frame (e_theta, e_y), e_theta x e_y = outward
    normal. theta_p, y_p (r,), theta_c, y_c (n,) -> (r, n, 2)."""
    dth = np.angle(np.exp(1j * (theta_c[None] - theta_p[:, None])))
    return np.stack([radius * dth, y_c[None] - y_p[:, None]], -1)


def cone_log_map(s_p, phi_p, s_c, phi_c, half_angle):
    """exp_p^{-1}(c) on a cone of the given half-angle, points given as (slant distance from the
    apex, azimuth): the cone develops onto a plane sector of angle 2 pi sin(half_angle), the point
    (s, phi) going to polar (s, phi sin(half_angle)); geodesics not through the apex are straight
    there (the development angle between the two points must be below pi). In the frame
    (radial, -azimuthal): radial x (-azimuthal) = outward normal (apex at the origin, the cone
    opening towards +z, azimuth counter-clockwise about +z). -> (r, n, 2)."""
    k = np.sin(half_angle)
    full = 2 * np.pi * k
    d = np.mod(k * (phi_c[None] - phi_p[:, None]) + full / 2, full) - full / 2  # nearest copy
    return np.stack([s_c[None] * np.cos(d) - s_p[:, None], -s_c[None] * np.sin(d)], -1)


def lengths_and_angles(g):
    """Frame-free description of gradient polygons g (r, n, 2): lengths (r, n) and the signed
    angles (r, n, n) from g_i to g_j (for pairs where both are non-zero)."""
    ln = np.linalg.norm(g, axis=-1)
    th = np.arctan2(g[..., 1], g[..., 0])
    return ln, np.angle(np.exp(1j * (th[..., None, :] - th[..., :, None])))


def cylinder_helix(theta0, y0, beta, t, radius):
    """The geodesic of the cylinder from (theta0, y0) leaving at angle beta from the circumference
    direction, after length t: a helix. -> (..., 3) points, axis along y (x = R sin, z = R cos)."""
    th = theta0 + t * np.cos(beta) / radius
    return np.stack([radius * np.sin(th), y0 + t * np.sin(beta), radius * np.cos(th)], -1)


# --------------------------------------------------------------------------- closed-form surfaces
def tube(n_around=96, n_along=41, radius=1.0, half_length=1.2):
    """A closed tube (cylinder about the y axis, open ends), outward-oriented: vertex k * n_around
    + j at angle theta_j = 2 pi j / n_around, height y_k. Its quads are planar rectangles, so the
    mesh is intrinsically flat: it develops isometrically onto the plane with vertex (j, k) at
    (chord * j, y_k), chord = 2 R sin(pi / n_around) (periodic in x with period n_around chord).
    Returns V, F, theta (M,), y (M,), development (M, 2), period."""
    th = 2 * np.pi * np.arange(n_around) / n_around
    y = np.linspace(-half_length, half_length, n_along)
    T, Y = np.meshgrid(th, y)
    V = np.stack([radius * np.sin(T), Y, radius * np.cos(T)], -1).reshape(-1, 3)
    idx = np.arange(n_along * n_around).reshape(n_along, n_around)
    a, b = idx[:-1], np.roll(idx, -1, axis=1)[:-1]
    c, d = np.roll(idx, -1, axis=1)[1:], idx[1:]
    F = np.r_[np.c_[a.ravel(), b.ravel(), c.ravel()], np.c_[a.ravel(), c.ravel(), d.ravel()]].astype(np.int64)
    chord = 2 * radius * np.sin(np.pi / n_around)
    J = np.tile(np.arange(n_around), n_along)
    dev = np.stack([chord * J, Y.ravel()], 1)
    return V, F, T.ravel(), Y.ravel(), dev, chord * n_around


def cone(n_rings=24, n_around=48, half_angle=np.pi / 6, length=1.0):
    """A cone with apex at the origin (vertex 0), axis +z, outward-oriented; vertex 1 + (k - 1) *
    n_around + j at slant distance s_k = k length / n_rings, azimuth phi_j = 2 pi j / n_around;
    generators are mesh edges. Its trapezoids are planar, so away from the apex it is intrinsically
    flat: it develops onto a sector, vertex (k, j) going to polar (s_k, j beta) with beta the apex
    angle of one fan triangle, 2 asin(sin(half_angle) sin(pi / n_around)).
    Returns V, F, s (M,), phi (M,), beta."""
    s = np.arange(1, n_rings + 1) * length / n_rings
    phi = 2 * np.pi * np.arange(n_around) / n_around
    S, Ph = np.meshgrid(s, phi, indexing="ij")
    r, z = S * np.sin(half_angle), S * np.cos(half_angle)
    V = np.r_[[[0.0, 0.0, 0.0]], np.stack([r * np.cos(Ph), r * np.sin(Ph), z], -1).reshape(-1, 3)]
    idx = 1 + np.arange(n_rings * n_around).reshape(n_rings, n_around)
    nxt = np.roll(idx, -1, axis=1)
    fan = np.c_[np.zeros(n_around, int), nxt[0], idx[0]]
    a, b, c, d = idx[:-1], nxt[:-1], nxt[1:], idx[1:]
    quads = np.r_[np.c_[a.ravel(), b.ravel(), c.ravel()], np.c_[a.ravel(), c.ravel(), d.ravel()]]
    F = np.r_[fan, quads].astype(np.int64)
    beta = 2 * np.arcsin(np.sin(half_angle) * np.sin(np.pi / n_around))
    return V, F, np.r_[0.0, S.ravel()], np.r_[0.0, Ph.ravel()], beta


def outward_oriented(V, F, outward):
    """Whether every face's normal (by its vertex order) points along ``outward`` (T, 3)."""
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    return bool(((n * outward).sum(1) > 0).all())


def development_log_map(dev_p, dev_c, period=None):
    """exp_p^{-1}(c) of an intrinsically flat surface from its development: the straight segment
    to the nearest periodic copy (period along x, for a tube). dev_p (r, 2), dev_c (n, 2) ->
    (r, n, 2), in the development's own frame (orientation of the development)."""
    g = dev_c[None] - dev_p[:, None]
    if period:
        g[..., 0] = np.mod(g[..., 0] + period / 2, period) - period / 2
    return g


def polar_development_log_map(s_p, psi_p, s_c, psi_c, full):
    """exp_p^{-1}(c) on a developable cone from its development: points at polar (s, psi) of a
    sector of angle ``full`` (the copies of c at psi_c + m full; the nearest one, which must be less
    than pi away). In the frame (radial, clockwise) at p, whose orientation is the outward normal's
    for :func:`cone`. -> (r, n, 2)."""
    d = np.mod(psi_c[None] - psi_p[:, None] + full / 2, full) - full / 2
    return np.stack([s_c[None] * np.cos(d) - s_p[:, None], -s_c[None] * np.sin(d)], -1)


# --------------------------------------------------------------------------- enclosed vertices
def enclosed_by_paths(
    V: np.ndarray, F: np.ndarray, paths: list, outside_vertex: int, band: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The vertices a closed curve of mesh paths encloses, by brute force: every path point is on
    a mesh vertex or an edge (the nearest of all of them); two vertices joined by an edge are on the
    same side of the curve when it crosses the edge an even number of times (Jordan); a search from
    ``outside_vertex`` two-colours the vertices off the curve. Returns (inside (m,), near (m,): on the
    curve or within ``band`` (m,) of it, where a discrete inside test may go either way)."""
    m = len(V)
    E = np.unique(np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1), axis=0)
    # only what lies within the curve's bounding box (widened by the longest edge) can be on it
    P = np.concatenate([np.asarray(p) for p in paths])
    pad = np.sqrt(((V[E[:, 0]] - V[E[:, 1]]) ** 2).sum(1)).max() + float(np.max(band))
    box = ((V >= P.min(0) - pad) & (V <= P.max(0) + pad)).all(1)
    Eb = np.flatnonzero(box[E[:, 0]] | box[E[:, 1]])
    A, B = V[E[Eb, 0]], V[E[Eb, 1]]
    AB = B - A
    scale = float(np.abs(V).max())
    on = np.zeros(m, dtype=bool)
    crossings = np.zeros(len(E), dtype=np.int64)
    for pts in paths:
        for q in np.asarray(pts):
            dv = np.sqrt(((V - q) ** 2).sum(1))
            if dv.min() <= 1e-9 * scale:
                on[int(np.argmin(dv))] = True
                continue
            t = np.clip(((q - A) * AB).sum(1) / (AB * AB).sum(1), 0, 1)
            crossings[Eb[int(np.argmin(((A + t[:, None] * AB - q) ** 2).sum(1)))]] += 1
    nbr = [[] for _ in range(m)]
    for (u, v), c in zip(E.tolist(), crossings.tolist()):
        nbr[u].append((v, c % 2))
        nbr[v].append((u, c % 2))
    colour = np.full(m, -1)
    colour[outside_vertex] = 0
    todo = [outside_vertex]
    while todo:
        u = todo.pop()
        for v, odd in nbr[u]:
            if not on[v] and colour[v] < 0:
                colour[v] = colour[u] ^ odd
                todo.append(v)
    near = np.zeros(m, dtype=bool)
    vb = np.flatnonzero(box)
    for pts in paths:
        Q = np.asarray(pts)
        a, b = Q[:-1], Q[1:]
        q = V[vb, None]
        t = np.clip(((q - a) * (b - a)).sum(-1) / np.maximum(((b - a) ** 2).sum(-1), 1e-300), 0, 1)
        near[vb] |= np.sqrt(((a + t[..., None] * (b - a) - q) ** 2).sum(-1)).min(1) < band[vb]
    used = np.zeros(m, dtype=bool)
    used[F.ravel()] = True
    return used & ~on & (colour != 0), near | on


# --------------------------------------------------------------------------- exact side lengths
def insert_plainly(V, F, pts):
    """Surface points (``face``, ``barycentric``) inserted into the WHOLE mesh by a plain 1-to-3 split
    of their faces, written here (not core's insertion nor its region): (vertices, faces, the new
    vertices' indices). Points on an edge are refused (this reference splits faces only)."""
    VV, F0, FF, idx, nv = [V], F.copy(), [], [], len(V)
    for p in pts:
        b = np.asarray(p.barycentric)
        assert b.min() > 1e-6, "this reference splits faces only; the point is on an edge"
        a, bb, c = F0[p.face]
        VV.append((b @ V[[a, bb, c]])[None])
        F0[p.face] = [a, bb, nv]
        FF.append(np.array([[bb, c, nv], [c, a, nv]]))
        idx.append(nv)
        nv += 1
    return np.concatenate(VV), np.concatenate([F0] + FF), idx


def plain_side_lengths(V, F, pts):
    """(n,) pygeodesic's exact path lengths from point k to point k+1 (cyclic), the points inserted
    by :func:`insert_plainly` (pygeodesic itself: the library, not core's wrapper of it)."""
    import pygeodesic.geodesic as pg

    Vn, Fn, idx = insert_plainly(V, F, pts)
    alg = pg.PyGeodesicAlgorithmExact(Vn, Fn.astype(np.int32))
    return np.array([alg.geodesicDistance(idx[k], idx[(k + 1) % len(idx)])[0] for k in range(len(idx))])


# --------------------------------------------------------------------------- one-ring regions
def one_ring_corner_region(V, F, inside, corner: int):
    """The polygon's faces (those with a vertex in ``inside`` or at ``corner``) plus one ring,
    restricted to the corner's connected piece, cut here from the whole mesh: (region, the
    corner's local index, its exact distance field on the region (pygeodesic, unbounded))."""
    from core.distances.geodesic import GeodesicSolver
    from core.mesh.tables import connected_components, extract_region, face_edges, index_mask

    vmask = np.zeros(len(V), dtype=bool)
    vmask[inside] = True
    vmask[corner] = True
    vmask[F[vmask[F].any(1)]] = True  # the polygon's faces' vertices: one ring more
    reg = extract_region(V, F, vmask[F].any(1))
    lab = connected_components(len(reg.vertices), face_edges(reg.faces))
    src = int(reg.local([corner])[0])
    reg = extract_region(V, F, index_mask(len(F), reg.face_global[lab[reg.faces[:, 0]] == lab[src]]))
    src = int(reg.local([corner])[0])
    return reg, src, GeodesicSolver(reg.vertices, reg.faces).distances(src)
