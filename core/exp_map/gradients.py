"""The gradient polygons of a polygon at any vertex of its region: exp_p^{-1} of the corners from the
corners' distance fields (:mod:`core.exp_map.log_map`), shot onto the corners in exact mode
(:mod:`core.exp_map.shooter`), and which vertices around the inside they can be computed at.
"""

from __future__ import annotations

import numpy as np

from ..mesh.tables import face_edges
from ..region.local import LocalDistances
from .frames import TangentFrames
from .log_map import exp_map_inverse, first_segments
from .shooter import Shooter, shot_gradients


class RegionGradients:
    """Gradient polygons on the region of ``local`` (its distances to the n corners), in the tangent
    ``frames``; ``exact`` shoots every first segment onto its corner. ``mesh_faces`` (T, 3) the
    whole mesh the region was cut from, with ``n_mesh`` vertices (a region vertex with fewer faces
    in the region than in the mesh is on the region's cut rim: its one-ring is incomplete)."""

    def __init__(
        self, local: LocalDistances, frames: TangentFrames, exact: bool, mesh_faces: np.ndarray, n_mesh: int
    ):
        self.local, self.frames, self.exact = local, frames, exact
        self._mesh_faces, self._n_mesh = mesh_faces, n_mesh
        self._full_valence = None

    def shoot(self, pts: np.ndarray, corner: np.ndarray, phi: np.ndarray):
        """:func:`~core.exp_map.shooter.shot_gradients` at local vertices ``pts`` (k,) from the first
        segments (``corner``, ``phi``) (k, n)."""
        R = self.local.region
        shooter = Shooter(R.vertices, R.faces, self.local.ct)
        L = self.local
        return shot_gradients(L.ct, shooter, self.frames, L.dist, R.vertices[L.corners], pts, corner, phi)

    def at(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Gradient polygons (k, n, 2) and their lifts (k, n, 3) at local vertices ``pts`` (k,)."""
        L = self.local
        n = len(L.corners)
        if len(pts) == 0:
            return np.zeros((0, n, 2)), np.zeros((0, n, 3))
        fs = first_segments(L.ct, L.dist, pts)
        g = exp_map_inverse(L.ct, self.frames, L.dist, pts, fs)
        if self.exact:
            g = self.shoot(pts, fs.corner, fs.phi)[0]
        return g, self.frames.lift(pts[:, None], g)

    def margin(self, inside: np.ndarray, rings: int) -> np.ndarray:
        """(k,) local vertices within ``rings`` edges of the ``inside`` ones (region-local) whose
        gradient polygons can be computed (every corner reached, a complete one-ring: not on the
        region's cut rim)."""
        L = self.local
        ct, m = L.ct, len(L.region.vertices)
        if self._full_valence is None:  # an O(mesh) count, only when a margin is asked for
            self._full_valence = np.bincount(self._mesh_faces.ravel(), minlength=self._n_mesh)
        full = self._full_valence[L.region.to_global]
        usable = np.isfinite(L.dist).all(1) & (ct.valence == full) & (ct.valence > 0)
        flag = np.zeros(m, dtype=bool)
        flag[inside] = True
        ee = face_edges(L.region.faces)
        for _ in range(rings):
            grow = flag[ee[:, 0]] & ~flag[ee[:, 1]] & usable[ee[:, 1]]
            if not grow.any():
                break
            flag[ee[grow, 1]] = True
        flag[inside] = False
        return np.flatnonzero(flag)

    def outer_ring(self, inside: np.ndarray, depth: int, n_input: int) -> tuple[np.ndarray, np.ndarray]:
        """(the vertices within ``depth`` edges outside the ``inside`` ones whose gradient polygons
        can be computed, those where they cannot), region-local; only input vertices (global index
        below ``n_input``), not inserted corners."""
        R = self.local.region
        flag = np.zeros(len(R.vertices), dtype=bool)
        flag[inside] = True
        ee = face_edges(R.faces)
        reach = flag.copy()
        for _ in range(depth):
            reach[ee[reach[ee[:, 0]], 1]] = True
        near = np.flatnonzero(reach & ~flag)
        near = near[R.to_global[near] < n_input]
        usable = set(self.margin(inside, depth).tolist())
        ok = np.array([v in usable for v in near.tolist()], dtype=bool)
        return near[ok], near[~ok]
