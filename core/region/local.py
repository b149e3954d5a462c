"""The local region: the part of the mesh on which a polygon's exact distances are computed.

Exact distances from the corners are only needed at the points the construction reads (the
vertices inside the polygon and their neighbours), so the propagations run on a small submesh
around the polygon. This module owns that submesh end to end:

* the **bound** per corner (how far its propagation must reach) and the **candidate region**
  cut from Euclidean bounds (:func:`~core.mesh.tables.faces_near`);
* its **validation** (what pygeodesic cannot take, on the region only) and the restriction to
  the corners' connected piece;
* the exact **distances** on it (:func:`~core.distances.geodesic.distance_fields`);
* the **certificate** that no needed shortest path leaves the region, and the **growth** of the
  region while the certificate or the caller (the inside test reaching where the distances stop)
  asks for more.

Interface: :class:`~core.region.growth.RegionGrowth` proposes :class:`LocalDistances`; the
caller classifies and either asks to grow or to certify what it read
(:mod:`core.region.certificate`). :func:`region_around` is the single-centre region (one
propagation from a point).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import MeshError
from ..mesh.tables import (
    CornerTable,
    Region,
    connected_components,
    extract_region,
    face_edges,
    faces_near,
    index_mask,
    trim_region,
    validate_region,
)


def edge_scale(V: np.ndarray, F: np.ndarray) -> float:
    """Median edge length of the triangles ``F`` (mesh length unit); 0 for none."""
    e = V[F[:, 1]] - V[F[:, 0]]
    ln = np.sqrt((e**2).sum(1))
    ln = ln[np.isfinite(ln)]
    return float(np.median(ln)) if len(ln) else 0.0


def refuse_multi_fans(region: Region, ct: CornerTable) -> None:
    """Raise :class:`MeshError` for region vertices whose faces form 2+ fans (pygeodesic silently
    stops propagating there)."""
    fans = ct.multi_fan_vertices()
    if len(fans):
        raise MeshError(
            f"non-manifold vertices near the polygon (faces meeting only at a vertex): "
            f"{region.to_global[fans][:5].tolist()}; Select > Select All by Trait > Non Manifold "
            "and rip or separate them"
        )


def region_around(
    V: np.ndarray, F: np.ndarray, point: int, radius: float, n_input: int | None = None
) -> tuple[Region, int, CornerTable]:
    """The validated region a geodesic of length ``radius`` from vertex ``point`` can reach, on
    the point's connected piece, the point's local index and the region's corner table.
    ``n_input``: ``V`` holds the input's vertices first and then points inserted into a copy
    (:func:`~core.mesh.tables.validate_region` does not name those as vertices)."""
    region = extract_region(V, F, faces_near(V, F, V[[point]], np.array([radius])))
    lab = connected_components(len(region.vertices), face_edges(region.faces))
    src = int(region.local([point])[0])
    region = extract_region(V, F, index_mask(len(F), region.face_global[lab[region.faces[:, 0]] == lab[src]]))
    region = trim_region(region, V, F, region.local([point]))
    validate_region(region, V, n_input)
    ct = CornerTable(region.vertices, region.faces)
    refuse_multi_fans(region, ct)
    return region, int(region.local([point])[0]), ct


@dataclass
class LocalDistances:
    """Exact distance fields of the corners on a validated local region.

    ``region`` the submesh (local indices), ``ct`` its corner table, ``corners`` (n,) the corners'
    local indices, ``dist`` (m, n) distance of local vertex k from corner i at [k, i] (``inf``
    past the corner's bound), ``corner_distances`` (n, n) d(v_j, v_i) at [j, i], ``h`` the median
    edge length near the polygon (mesh length unit), ``kind`` which candidate region it is
    ("certified": per-corner rings around the polygon, certified at their rim; "core": the
    corners' ball intersection, kept only if checked; "lens": the region that provably holds every
    needed geodesic).
    """

    region: Region
    ct: CornerTable
    corners: np.ndarray
    dist: np.ndarray
    corner_distances: np.ndarray
    h: float
    kind: str
    #: (n,) rings around the polygon's estimate each corner propagated on, and (n,) the faces of
    #: its region ("certified" regions only)
    rings: np.ndarray | None = None
    corner_faces: np.ndarray | None = None


@dataclass
class GrowthInputs:
    """What a region growth works from: the mesh (vertices (M, 3), faces (T, 3)), the corners (n,)
    (vertex indices), the median edge ``h`` near them, the worker processes, the progress callback,
    the ``timings`` it adds its seconds to and ``full_valence()`` (M,), the faces per vertex."""

    vertices: np.ndarray
    faces: np.ndarray
    corners: np.ndarray
    h: float
    workers: int | None
    progress: Callable[[float], None]
    timings: dict
    full_valence: Callable[[], np.ndarray]


class Growth:
    """What both region growths keep of their :class:`GrowthInputs`."""

    def __init__(self, g: GrowthInputs):
        self.V, self.F, self.corners = g.vertices, g.faces, g.corners
        self.h, self.workers, self._progress, self.timings = g.h, g.workers, g.progress, g.timings
        self._valence = g.full_valence
