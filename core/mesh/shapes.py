"""Procedural triangle meshes (the surfaces of the paper's figures 3 and 5), for tests, benchmarks
and demos: ``(vertices (M, 3) float, faces (T, 3) int)`` each."""

from __future__ import annotations

import numpy as np


def grid(n: int = 41, size: float = 2.0, jitter: float = 0.0, seed: int = 0):
    """n x n vertices on the square [-size/2, size/2]^2 at z = 0; ``jitter`` moves interior
    vertices randomly by that fraction of the spacing (irregular triangles)."""
    s = np.linspace(-size / 2, size / 2, n)
    x, y = np.meshgrid(s, s)
    V = np.c_[x.ravel(), y.ravel(), np.zeros(n * n)]
    if jitter:
        rng = np.random.default_rng(seed)
        inner = (np.abs(V[:, :2]) < size / 2 - 1e-9).all(1)
        V[inner, :2] += jitter * (size / (n - 1)) * rng.uniform(-1, 1, (int(inner.sum()), 2))
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    return V, np.r_[np.c_[a, b, c], np.c_[a, c, d]].astype(np.int64)


def height_field(kind: str, n: int = 61, size: float = 2.0):
    """A grid lifted to z = f(x, y): ``"hyperboloid"`` (z = sqrt(1 + x^2 + y^2), K < 0 is the
    one-sheet's; here the two-sheet cap, K > 0), ``"saddle"`` (z = (x^2 - y^2) / 2),
    ``"peaks"`` (Matlab's peaks, scaled), ``"paraboloid"``."""
    V, F = grid(n, size)
    x, y = V[:, 0], V[:, 1]
    if kind == "hyperboloid":
        z = np.sqrt(1 + x**2 + y**2) - 1
    elif kind == "saddle":
        z = 0.5 * (x**2 - y**2)
    elif kind == "paraboloid":
        z = 0.5 * (x**2 + y**2)
    elif kind == "peaks":
        X, Y = 3 * x / (size / 2), 3 * y / (size / 2)
        z = (
            (
                3 * (1 - X) ** 2 * np.exp(-(X**2) - (Y + 1) ** 2)
                - 10 * (X / 5 - X**3 - Y**5) * np.exp(-(X**2) - Y**2)
                - np.exp(-((X + 1) ** 2) - Y**2) / 3
            )
            * (size / 2)
            / 12
        )
    else:
        raise ValueError(f"unknown height field {kind!r}")
    V[:, 2] = z
    return V, F


def icosphere(subdivisions: int = 5, radius: float = 1.0):
    """Unit icosphere: 10 * 4^s + 2 vertices (s = 5: 10,242)."""
    t = (1 + 5**0.5) / 2
    V = np.array(
        [
            [-1, t, 0],
            [1, t, 0],
            [-1, -t, 0],
            [1, -t, 0],
            [0, -1, t],
            [0, 1, t],
            [0, -1, -t],
            [0, 1, -t],
            [t, 0, -1],
            [t, 0, 1],
            [-t, 0, -1],
            [-t, 0, 1],
        ],
        dtype=np.float64,
    )
    F = np.array(
        [
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ],
        dtype=np.int64,
    )
    V /= np.linalg.norm(V, axis=1)[:, None]
    for _ in range(subdivisions):
        e = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
        uniq, inv = np.unique(e, axis=0, return_inverse=True)
        mid = V[uniq].mean(1)
        mid /= np.linalg.norm(mid, axis=1)[:, None]
        m = len(V) + inv.reshape(3, -1).T  # midpoints of (01, 12, 20)
        V = np.r_[V, mid]
        a, b, c = F.T
        F = np.r_[
            np.c_[a, m[:, 0], m[:, 2]], np.c_[b, m[:, 1], m[:, 0]], np.c_[c, m[:, 2], m[:, 1]], m
        ].astype(np.int64)
    return V * radius, F


def uv_sphere(segments: int = 64, rings: int = 32, radius: float = 1.0, diagonal: int = 0):
    """A UV sphere like Blender's Add > UV Sphere: ``segments`` around, ``rings`` from pole to pole,
    quads split into triangles along the diagonal from their corner 0 (``diagonal=0``, as Blender's
    loop triangles do) or corner 1, triangle fans at the poles. (2 + (rings - 1) segments) vertices."""
    th = np.pi * np.arange(1, rings) / rings  # polar angle of each inner ring
    ph = 2 * np.pi * np.arange(segments) / segments
    ring = np.stack(
        [
            np.sin(th)[:, None] * np.cos(ph)[None],
            np.sin(th)[:, None] * np.sin(ph)[None],
            np.repeat(np.cos(th)[:, None], segments, 1),
        ],
        -1,
    ).reshape(-1, 3)
    V = np.r_[[[0.0, 0.0, 1.0]], ring, [[0.0, 0.0, -1.0]]] * radius
    idx = 1 + np.arange((rings - 1) * segments).reshape(rings - 1, segments)
    nxt = np.roll(idx, -1, axis=1)
    a, b, c, d = idx[:-1].ravel(), nxt[:-1].ravel(), nxt[1:].ravel(), idx[1:].ravel()
    quads = np.c_[a, d, c, b]  # outward (counter-clockwise seen from outside)
    if diagonal:
        quads = np.roll(quads, -1, axis=1)
    south = len(V) - 1
    F = np.r_[
        np.c_[np.zeros(segments, np.int64), idx[0], nxt[0]],
        quads[:, [0, 1, 2]],
        quads[:, [0, 2, 3]],
        np.c_[np.full(segments, south), nxt[-1], idx[-1]],
    ]
    return V, F.astype(np.int64)


def roll_onto_cylinder(vertices: np.ndarray, radius: float) -> np.ndarray:
    """Isometric bend of a sheet in the z = 0 plane: x -> arc of a cylinder of the given radius
    (about the y axis). Geodesic distances are unchanged (same connectivity)."""
    x, y = vertices[:, 0], vertices[:, 1]
    th = x / radius
    return np.c_[radius * np.sin(th), y, radius * (1 - np.cos(th))]
