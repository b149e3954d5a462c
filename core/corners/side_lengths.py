"""Exact geodesic side lengths of a polygon placed around a centre, and the directions of the sides
at their ends (the first variation of length), for the rectangle solve.
"""

from __future__ import annotations

import numpy as np

from ..distances.geodesic import distance_jobs
from ..errors import PolygonError
from ..exp_map.log_map import first_segments
from ..exp_map.shooter import Shooter
from ..mesh.tables import CornerTable, extract_region
from .frame import CenterFrame
from .surface_point import SurfacePoint, insert_points


def _end_tangents(job, d: np.ndarray, s: int, nb: list, at: np.ndarray, tangents: dict) -> None:
    """The unit directions of the shortest paths from corner s to its neighbours ``nb``, at both
    ends (see :func:`measure_sides`): at the neighbour, the first segment towards s in the
    distance field ``d`` (m,) of the job's mesh; at s, the direction in which the path shot back
    from the neighbour arrives, reversed."""
    V, F = job[0], job[1]
    ct = CornerTable(V, F)
    at = np.asarray(at, dtype=np.int64)
    if not np.isfinite(d[at]).all():
        return
    cand = first_segments(ct, d[:, None], at)
    c, ph = cand.corner[:, 0], cand.phi[:, 0]
    u = np.cos(ph)[:, None] * ct.e1[c] + np.sin(ph)[:, None] * ct.e2[c]
    end, ok, back, _ = Shooter(V, F, ct).shoot(c, ph, d[at], ct)
    for j, t in enumerate(nb):
        tangents[(t, s)] = u[j]
        if ok[j]:
            tangents[(s, t)] = -back[j]


def _face_bounds(fr: CenterFrame) -> tuple[np.ndarray, np.ndarray]:
    """(t,) the longest edge of every triangle of the centre's region, and (t,) the distance from
    the centre to its nearest vertex less that edge (no point of the triangle is nearer); kept."""
    if fr.longest is None:
        P = fr.region.vertices[fr.region.faces]
        fr.longest = np.sqrt(((P - np.roll(P, 1, axis=1)) ** 2).sum(-1)).max(1)
        dc = np.linalg.norm(fr.region.vertices - fr.region.vertices[fr.src], axis=1)
        fr.nearest = dc[fr.region.faces].min(1) - fr.longest
    return fr.longest, fr.nearest


def measure_sides(
    fr: CenterFrame,
    loc: list[SurfacePoint],
    end: np.ndarray,
    guess: np.ndarray,
    margin: float = 0.03,
    workers: int | None = 1,
    first: bool = True,
    moved: np.ndarray | None = None,
    tangents: dict | None = None,
) -> np.ndarray:
    """Exact geodesic distance from corner k to corner k+1, for an even number of corners: one
    bounded propagation from every other corner reaches both its neighbours (the points inserted
    into a copy of a small region holding every path of length <= the bound between them). The
    propagations are independent: with ``workers`` they run at once on the worker pool
    (:func:`~core.distances.geodesic.distance_jobs`; the same distances as run here).

    ``guess`` (n,) estimated side lengths: the propagations stop ``margin`` (relative; plus two
    edges on the ``first`` measurement, where the guess is an estimate, not a measured length)
    beyond them and are extended for a side that is not reached. Every side found within its bound is
    exact (its shortest path lies in the bound's ellipse, which the region holds); the margin only
    sets how much is propagated.

    ``moved`` (n,), if given, receives how far each corner was moved when inserted (a corner that
    nearly touches an edge is put on it, :data:`~core.corners.surface_point.SPLIT_MIN_ANGLE`): the sides
    are exact between the inserted points, so side k is within moved[k] + moved[k+1] of the
    distance between the corners as given.

    ``tangents``, if given, receives {(k, j): u} for both ends of every side: u (3,) the unit
    direction at corner k of the shortest path to its neighbour j (first variation: moving corner
    k by dx changes the side by -u . dx). At the far end it comes from the distance field (the
    first segment, :func:`~core.exp_map.log_map.first_segments`), at the source by shooting back along it."""
    n = len(loc)
    out = np.full(n, np.nan)
    guess = np.asarray(guess, dtype=np.float64)
    B = (1.0 + margin) * guess + (2 * fr.h if first else 0.0)  # per side k (k -> k+1)
    pending = list(range(0, n, 2))
    for _ in range(8):
        cut = _looked_at(fr, end, float(B.max()))
        jobs, wanted, nbs = [], [], []
        for s in pending:
            job, want, nb = _side_job(fr, loc, end, s, B, cut, moved)
            jobs.append(job)
            wanted.append(want)
            nbs.append(nb)
        retry = []
        fields = distance_jobs(jobs, workers)
        for s, (sides, at), d, nb, job in zip(pending, wanted, fields, nbs, jobs):
            if tangents is not None:
                _end_tangents(job, d[:, 0], s, nb, at, tangents)
            if not _take_sides(d[at, 0], sides, B, guess, out, fr.h):
                retry.append(s)
        pending = retry
        if not pending:
            return out
    raise PolygonError(
        "could not measure a side of the polygon (its corners are not connected "
        "within the surface around the centre); make it smaller"
    )


def _looked_at(fr: CenterFrame, end: np.ndarray, B: float) -> tuple:
    """The part of the centre's region a side measurement looks at, for corners ``end`` (n, 3) and
    the longest bound ``B`` on a side: (its faces, their triangles in its vertices X, X, the faces'
    longest edges, the distances from every corner to X). Every ellipsoid of a side lies in the
    ball of radius B / 2 about the side's midpoint, so within reach + B / 2 of the centre: only the
    faces that reach into that ball are kept."""
    R = fr.region
    longest, nearest = _face_bounds(fr)
    reach = float(np.linalg.norm(end - R.vertices[fr.src], axis=1).max())
    cf = np.flatnonzero(nearest <= reach + 0.5 * B)
    cv, Fc = np.unique(R.faces[cf], return_inverse=True)
    Fc = Fc.reshape(-1, 3)
    X = R.vertices[cv]
    return cf, Fc, X, longest[cf], [np.linalg.norm(X - end[k], axis=1) for k in range(len(end))]


def _take_sides(
    g: np.ndarray, sides: list, B: np.ndarray, guess: np.ndarray, out: np.ndarray, h: float
) -> bool:
    """Record the distances ``g`` (2,) found for ``sides`` into ``out`` where they are within their
    bounds ``B`` (then exact); widen the bound of a side not reached (three times the slack, at
    least 2 edges ``h``) and return False."""
    ok = True
    for gk, k in zip(g, sides):
        if np.isfinite(gk) and gk <= B[k]:
            out[k] = gk
        else:
            B[k] = guess[k] + max(3 * (B[k] - guess[k]), 2 * h)
            ok = False
    return ok


def _side_job(fr: CenterFrame, loc: list, end: np.ndarray, s: int, B: np.ndarray, cut, moved):
    """The propagation from corner s that measures its two sides: (job for
    :func:`~core.distances.geodesic.distance_jobs`, (the sides, the neighbours' vertices in the
    job's mesh), the neighbours). ``cut`` = (faces of the region looked at, their triangles in
    the vertices ``X`` looked at, ``X``, the faces' longest edges, the distances from every corner
    to ``X``)."""
    R, n = fr.region, len(loc)
    cf, Fc, X, le, dist_to = cut
    sides = [s, (s - 1) % n]  # side s: s -> s+1; side s-1: s-1 -> s
    nb = [(s + 1) % n, (s - 1) % n]
    # a path of length <= B from x_s to x_t lies in the ellipsoid |y - x_s| + |y - x_t| <= B,
    # whose points are within b = sqrt(B^2 - |x_s x_t|^2) / 2 of the line x_s x_t (the sum is
    # smallest, 2 sqrt(|x_s x_t|^2 / 4 + rho^2), abreast of the midpoint); a face holding such
    # a point y has its vertices within its longest edge of y: both bounds keep every face
    # the path may cross, and the second one keeps a strip, not an ellipse, along a long side
    near = np.zeros(len(cf), dtype=bool)
    for k, t in zip(sides, nb):
        e = dist_to[s] + dist_to[t]
        chord = end[t] - end[s]
        lc = float(np.linalg.norm(chord))
        rho = np.linalg.norm(np.cross(X - end[s], chord / max(lc, 1e-300)), axis=1)
        b = 0.5 * np.sqrt(max(B[k] ** 2 - lc**2, 0.0))
        near |= (e[Fc].min(1) <= B[k] + 2 * le) & (rho[Fc].min(1) <= b + le)
    fmask = np.zeros(len(R.faces), dtype=bool)
    fmask[cf[near]] = True
    fmask[[loc[s].face] + [loc[t].face for t in nb]] = True
    sub = extract_region(R.vertices, R.faces, fmask)
    lut = np.full(len(R.faces), -1)
    lut[sub.face_global] = np.arange(len(sub.faces))
    pts = [SurfacePoint(lut[loc[q].face], loc[q].barycentric) for q in [s] + nb]
    ins = insert_points(sub.vertices, sub.faces, pts)
    if moved is not None:
        for q, mv in zip([s] + nb, ins.moved):
            moved[q] = max(moved[q], float(mv))
    used = np.unique(ins.faces)
    re = np.full(len(ins.vertices), -1)
    re[used] = np.arange(len(used))
    job = (
        ins.vertices[used],
        re[ins.faces],
        [int(re[ins.index[0]])],
        float(max(B[k] for k in sides)) + 2 * fr.h,
    )
    return job, (sides, re[ins.index[1:3]]), nb
