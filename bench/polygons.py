"""The benchmark polygons, shared by ``bench/run.py`` and the exactness tests (one definition).

Every polygon is placed on a mesh from the shared folder by geodesic polar coordinates around a
fixed centre vertex (the log map of one bounded propagation), so the same corners come back on
every machine.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import core
from core.distances.geodesic import GeodesicSolver
from core.exp_map.frames import TangentFrames
from core.exp_map.log_map import log_map
from core.mesh import shapes
from core.mesh.io import load_mesh
from core.mesh.triangulation import triangulate
from core.region.local import region_around

ROOT = Path(__file__).resolve().parents[1]
RADIUS = 0.05  # Table 1's octagon radius, as a fraction of the bounding-box diagonal


def meshes_dir() -> Path:
    for cand in (ROOT.parent / "shared" / "meshes", Path("/work/shared/meshes")):
        if cand.is_dir():
            return cand
    raise FileNotFoundError("shared meshes not found beside the checkout (../shared/meshes)")


def load(name: str):
    """(V (M, 3), F (T, 3)) of a shared mesh, or ``icosphere<k>``."""
    if name.startswith("icosphere"):
        return shapes.icosphere(int(name[9:]))
    V, faces = load_mesh(meshes_dir() / name)
    return V, triangulate(faces)[0]


def surface_area(V: np.ndarray, F: np.ndarray) -> float:
    return float(
        0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1).sum()
    )


def centre_vertex(F: np.ndarray, frac: float = 0.33) -> int:
    ids = np.unique(F)
    return int(ids[int(frac * len(ids))])


def polygon_at(V: np.ndarray, F: np.ndarray, center: int, targets: np.ndarray) -> np.ndarray:
    """Corners (k,): the vertices nearest to exp_center(t) for the tangent targets (k, 2)."""
    R = float(np.linalg.norm(targets, axis=1).max())
    region, src, ct = region_around(V, F, int(center), 1.3 * R)
    d = GeodesicSolver(region.vertices, region.faces).distances(src, 1.2 * R)
    lm = log_map(ct, TangentFrames(ct, "project"), d, src)
    idx = np.flatnonzero(np.isfinite(lm).all(1))
    err = ((lm[idx][None] - targets[:, None]) ** 2).sum(-1)
    return region.to_global[idx[np.argmin(err, axis=1)]]


def star_targets(r: float, points: int = 5, inner: float = 0.45) -> np.ndarray:
    """A non-convex star: ``points`` tips at radius r, notches at inner * r."""
    a = np.pi / 2 + np.pi * np.arange(2 * points) / points
    rad = np.where(np.arange(2 * points) % 2 == 0, r, inner * r)
    return np.stack([rad * np.cos(a), rad * np.sin(a)], 1)


def ear_targets(r: float) -> np.ndarray:
    """A bar 2r x 0.6r with a thin ear (0.3r wide, 1.3r long) sticking out of one side."""
    return r * np.array([[-1, -0.3], [1, -0.3], [1, 0.3], [0.15, 0.3], [0.0, 1.6], [-0.15, 0.3], [-1, 0.3]])


def octagon(V: np.ndarray, F: np.ndarray):
    """Table 1's regular geodesic octagon: radius RADIUS x diagonal (smaller where that one is
    not injective on this mesh), around the first of a few fixed, spread-out vertices where it
    fits and holds its centre. Returns (corners (8,), radius fraction)."""
    used = np.zeros(len(V), dtype=bool)
    used[F.ravel()] = True
    diag = float(np.linalg.norm(np.ptp(V[used], axis=0)))
    ids = np.flatnonzero(used)
    for frac_r in (RADIUS, 0.03, 0.02):
        for frac in (0.33, 0.5, 0.2, 0.7, 0.1):
            c = int(ids[int(frac * len(ids))])
            try:
                corners = core.geodesic_polygon(V, F, c, frac_r * diag, 8, snap=True)
                g = core.coordinates_at_point(V, F, c, [corners]).gradient[0]
                ln = np.linalg.norm(g, axis=1) / (frac_r * diag)
                if ln.min() < 0.8 or ln.max() > 1.2:  # not a regular octagon here
                    continue
                # a centre outside means the sides met beyond it (the octagon wraps the tip of a thin
                # part: the cat's at 5%, two corners 0.003 apart): not the regular octagon wanted
                if c not in core.SurfacePolygon(V, F, corners).inside:
                    continue
                return corners, frac_r
            except core.SurfaceCoordsError:
                continue
    raise RuntimeError("no octagon fits")


def sqrt_area_polygon(V: np.ndarray, F: np.ndarray, frac: float, shape: str = "octagon") -> np.ndarray:
    """A polygon of radius ``frac`` x sqrt(surface area) around the vertex a third of the way
    through the used vertices: ``"octagon"`` (regular), ``"star"`` (five points, non-convex) or
    ``"ear"`` (a bar with a thin ear)."""
    r = frac * np.sqrt(surface_area(V, F))
    c = centre_vertex(F)
    if shape == "octagon":
        return core.geodesic_polygon(V, F, c, r, 8, snap=True)
    return polygon_at(V, F, c, star_targets(r) if shape == "star" else ear_targets(r))


def ring_polygon(V: np.ndarray, F: np.ndarray, frac: float, n: int = 8) -> np.ndarray:
    """A convex n-gon built another way than :func:`sqrt_area_polygon`'s: of the vertices on the
    geodesic ring of radius ``frac`` x sqrt(surface area) around the same centre (within half a
    median edge of it), those nearest in angle (in the log map) to n equal steps from angle 0."""
    r = frac * np.sqrt(surface_area(V, F))
    return ring_polygon_at(V, F, centre_vertex(F), r, 2 * np.pi * np.arange(n) / n)


def ring_polygon_at(V: np.ndarray, F: np.ndarray, center: int, r: float, angles: np.ndarray) -> np.ndarray:
    """Corners (k,): of the vertices on the geodesic ring of radius ``r`` (mesh length unit) around
    vertex ``center`` (within half a median edge of it), those nearest in angle (radians, in the
    log map) to ``angles`` (k,), increasing: a polygon inscribed in a geodesic circle, so convex."""
    region, src, ct = region_around(V, F, int(center), 1.3 * r)
    d = GeodesicSolver(region.vertices, region.faces).distances(src, 1.2 * r)
    lm = log_map(ct, TangentFrames(ct, "project"), d, src)
    P = region.vertices[region.faces]
    h = float(np.median(np.linalg.norm(P[:, 0] - P[:, 1], axis=1)))
    ring = np.flatnonzero(np.isfinite(d) & (np.abs(d - r) < 0.5 * h) & np.isfinite(lm).all(1))
    ang = np.arctan2(lm[ring, 1], lm[ring, 0])
    off = np.abs((ang[None] - np.asarray(angles)[:, None] + np.pi) % (2 * np.pi) - np.pi)
    return region.to_global[ring[np.argmin(off, axis=1)]]


#: the polygons of the speed rows: (label, mesh, how the corners are made, convex)
SPEED_CASES = [
    ("bunny 0.08·√area octagon", "stanford-bunny.obj", ("sqrt_area", 0.08, "octagon"), True),
    ("bunny 0.08·√area octagon from ring vertices", "stanford-bunny.obj", ("ring", 0.08), True),
    ("bunny 0.10·√area octagon", "stanford-bunny.obj", ("sqrt_area", 0.10, "octagon"), True),
    ("ogre 5% octagon", "ogre.obj", ("octagon",), True),
    ("cheburashka 0.08·√area octagon", "cheburashka.obj", ("sqrt_area", 0.08, "octagon"), True),
    ("bunny 0.08·√area star", "stanford-bunny.obj", ("sqrt_area", 0.08, "star"), False),
    ("bunny 0.08·√area ear", "stanford-bunny.obj", ("sqrt_area", 0.08, "ear"), False),
]

#: Table 1's meshes (their 5% octagons are bench polygons too)
TABLE1 = ["spot.obj", "cheburashka.obj", "cat-00.off", "stanford-bunny.obj", "ogre.obj", "icosphere8"]


def make_corners(V: np.ndarray, F: np.ndarray, how: tuple) -> np.ndarray:
    if how[0] == "octagon":
        return octagon(V, F)[0]
    if how[0] == "ring":
        return ring_polygon(V, F, how[1])
    return sqrt_area_polygon(V, F, how[1], how[2])
