"""Tangent frames at mesh vertices: the plane each vertex's gradient polygon lives in, and the maps
from a direction in one of its corners to tangent coordinates and to 3-D vectors."""

from __future__ import annotations

import numpy as np

from ..mesh.tables import CornerTable

TANGENT_MODES = ("project", "flatten")


class TangentFrames:
    """Per-vertex 2-D tangent coordinates, for either tangent mode.

    ``to_tangent(corner, phi)`` maps a direction at angle phi inside a corner to a unit 2-D vector in
    the tangent plane of the corner's vertex.

    "project" is only a map of the one-ring onto the tangent plane where every face of the ring
    keeps its orientation there. A ring with a face folded over (a sliver turned back onto its
    neighbours, common in scans) projects onto itself twice: directions in the folded face land
    on the wrong side, and gradient polygons there wind wrongly (a notch in the inside, or a
    polygon refused for a cut locus it does not have). Such vertices (``folded``) take the
    intrinsic Welch–Witkin flattening instead, which is a bijection of every ring.
    """

    def __init__(self, ct: CornerTable, mode: str = "project"):
        if mode not in TANGENT_MODES:
            raise ValueError(f"unknown tangent mode {mode!r}; choose one of {TANGENT_MODES}")
        self.ct, self.mode = ct, mode
        if mode == "flatten":
            self.start, self.scale = ct.ring_angles()
            # the flattened angle 0 is the ring's first edge: lift along that edge's projection
            first = np.full(ct.n_vertices, len(ct.p), dtype=np.int64)
            np.minimum.at(first, ct.p, np.where(self.start == 0, np.arange(len(ct.p)), len(ct.p)))
        else:
            first = np.full(ct.n_vertices, len(ct.p), dtype=np.int64)
            np.minimum.at(first, ct.p, np.arange(len(ct.p)))
        first = np.minimum(first, len(ct.p) - 1)
        n = ct.normals()
        self.folded = np.zeros(ct.n_vertices, dtype=bool)
        if mode == "project":
            # a corner whose triangle's orientation does not survive the projection (e1 x e2 . n <= 0)
            flip = (np.cross(ct.e1, ct.e2) * n[ct.p]).sum(1) <= 0
            self.folded[ct.p[flip]] = True
            if self.folded.any():
                self.start, self.scale = ct.ring_angles()
                zero = np.full(ct.n_vertices, len(ct.p), dtype=np.int64)
                np.minimum.at(zero, ct.p, np.where(self.start == 0, np.arange(len(ct.p)), len(ct.p)))
                first = np.where(self.folded, np.minimum(zero, len(ct.p) - 1), first)
        u = ct.e1[first] - (ct.e1[first] * n).sum(1)[:, None] * n
        ln = np.sqrt((u**2).sum(1))
        u = u / np.where(ln > 0, ln, 1.0)[:, None]
        self.normal, self.u, self.v = n, u, np.cross(n, u)

    def lift(self, points: np.ndarray, g: np.ndarray) -> np.ndarray:
        """Tangent vectors g (..., 2) at vertices ``points`` (...) as vectors in space (..., 3), in
        the plane normal to the vertex normal (for "flatten", up to the flattening's distortion)."""
        return g[..., :1] * self.u[points] + g[..., 1:] * self.v[points]

    def to_tangent(
        self, corner: np.ndarray, phi: np.ndarray, cos_sin: np.ndarray | None = None
    ) -> np.ndarray:
        """Unit 2-D tangent vectors (..., 2) at the corners' vertices for the directions at angle
        ``phi`` inside ``corner`` (``cos_sin`` (..., 2) may pass cos/sin of phi already known)."""
        ct = self.ct
        p = ct.p[corner]
        if self.mode == "flatten":
            ang = self.scale[p] * (self.start[corner] + phi)
            return np.stack([np.cos(ang), np.sin(ang)], -1)
        E = getattr(self, "_E", None)
        if E is None:  # e1, e2 of every corner in its vertex's tangent coordinates
            u, v = self.u[ct.p], self.v[ct.p]
            E = self._E = np.stack(
                [(ct.e1 * u).sum(1), (ct.e1 * v).sum(1), (ct.e2 * u).sum(1), (ct.e2 * v).sum(1)], 1
            )
        Ec = E[corner]
        c, s = (cos_sin[..., 0], cos_sin[..., 1]) if cos_sin is not None else (np.cos(phi), np.sin(phi))
        x = c * Ec[..., 0] + s * Ec[..., 2]
        y = c * Ec[..., 1] + s * Ec[..., 3]
        ln = np.sqrt(x * x + y * y)
        flat = ln < 1e-12  # direction along the normal: keep the in-plane angle instead
        ln = np.where(flat, 1.0, ln)
        out = np.stack([np.where(flat, 1.0, x / ln), np.where(flat, 0.0, y / ln)], -1)
        fold = self.folded[p]
        if fold.any():
            ang = self.scale[p[fold]] * (self.start[corner[fold]] + np.asarray(phi)[fold])
            out[fold] = np.stack([np.cos(ang), np.sin(ang)], -1)
        return out
