"""Corners of a geodesic polygon around a centre: a regular n-gon or a rectangle, placed exactly
(surface points shot along geodesics, :mod:`core.corners.placement`) or snapped to vertices, and
the rectangle checked to have coordinates before it is returned."""

from __future__ import annotations

import numpy as np

from ..distances.geodesic import GeodesicSolver
from ..errors import MeshError, PolygonError
from ..exp_map.frames import TANGENT_MODES, TangentFrames
from ..exp_map.log_map import log_map
from ..inputs import as_angle, as_choice, as_count, as_index, as_length, as_vertices
from ..mesh.triangulation import triangulate
from ..pipeline import SurfacePolygon
from ..region.local import edge_scale, region_around
from .placement import geodesic_rectangle, shoot_corners
from .surface_point import SurfacePoint


def geodesic_polygon(
    vertices,
    faces,
    center,
    radius: float | None = None,
    n: int = 8,
    tangent: str = "project",
    rotation: float = 0.0,
    *,
    snap: bool = False,
    width: float | None = None,
    height: float | None = None,
    reference=None,
):
    """Corners of a geodesic polygon around ``center``.

    By default they are placed exactly, as surface points (list of :class:`SurfacePoint`): the
    geodesics shot from the centre (a vertex or a :class:`SurfacePoint`) at angles a_k = rotation +
    2 pi k / n and length ``radius`` (a regular n-gon), or, with ``width`` and ``height``, the 4
    corners of a rectangle whose geodesic sides have exactly those lengths, its width axis at
    ``rotation`` (:func:`~core.corners.placement.geodesic_rectangle`). Angle 0 is ``reference`` (a
    direction in space, default +X) projected onto the tangent plane at the centre.

    ``snap=True`` (n-gons around a vertex only) returns (n,) the vertices nearest to
    exp_c(radius * (cos a_k, sin a_k)) instead (log map of one bounded propagation; angle 0 is the
    centre's first ring edge): a vertex polygon, as :func:`coordinates_at_point` needs.
    """
    if width is not None or height is not None:
        if width is None or height is None:
            raise PolygonError("give both width and height for a rectangle (or neither, with radius and n)")
        # a rectangle is always placed exactly
        return checked_rectangle(
            vertices,
            faces,
            center,
            as_length(width, "width"),
            as_length(height, "height"),
            as_angle(rotation, "rotation"),
            reference=reference,
        )
    as_choice(tangent, TANGENT_MODES, "tangent mode")
    if not snap or isinstance(center, SurfacePoint):
        radius = as_length(radius, "radius")
        n = as_count(n, "n (the number of corners)", 3)
        rotation = as_angle(rotation, "rotation")
        if not isinstance(center, SurfacePoint):  # the same checks as a snapped centre (no 2.6 -> 2)
            center = as_index(center, len(as_vertices(vertices)), "center")
        a = rotation + 2 * np.pi * np.arange(n) / n
        return shoot_corners(vertices, faces, center, a, np.full(n, radius), reference=reference)
    return _snapped_polygon(vertices, faces, center, radius, n, tangent, rotation)


def _snapped_polygon(vertices, faces, center, radius, n, tangent: str, rotation) -> np.ndarray:
    """(n,) the vertices nearest to exp_c(radius * (cos a_k, sin a_k)) around vertex ``center``
    (see :func:`geodesic_polygon`, ``snap=True``)."""
    V = as_vertices(vertices)
    F, _ = triangulate(faces, V)
    center = as_index(center, len(V), "center")
    radius = as_length(radius, "radius")
    n = as_count(n, "n (the number of corners)", 3)
    rotation = as_angle(rotation, "rotation")
    if not np.isin(center, F).any():
        raise PolygonError(f"center vertex {center} belongs to no face; pick a vertex of the surface")
    if not np.isfinite(V[center]).all():
        raise MeshError(f"center vertex {center} has NaN/infinite coordinates")
    region, src, ct = region_around(V, F, center, 1.3 * radius)
    d = GeodesicSolver(region.vertices, region.faces).distances(src, 1.2 * radius)
    lm = log_map(ct, TangentFrames(ct, tangent), d, src)
    a = rotation + 2 * np.pi * np.arange(n) / n
    target = radius * np.stack([np.cos(a), np.sin(a)], 1)
    ok = np.isfinite(lm).all(1)
    idx = np.flatnonzero(ok)
    err = ((lm[idx][None] - target[:, None]) ** 2).sum(-1)  # (n, k)
    best = np.argmin(err, axis=1)
    off = np.sqrt(err[np.arange(n), best])
    if (off > 0.35 * radius).any():  # a gross miss: the corner would not be near its place
        k = int(np.argmax(off))
        h = edge_scale(region.vertices, region.faces)
        if radius < 4 * h:
            # the target falls between vertices: the mesh is too coarse for so small a polygon
            raise PolygonError(
                f"radius {radius:g} is only {radius / h:.1f} edge lengths of the mesh around vertex "
                f"{center} (edges ~{h:.3g}): no vertex lies near the corner at angle "
                f"{np.degrees(a[k]):.0f} deg; pick a radius of at least {4 * h:.3g} (4 edges) or "
                "a finer mesh"
            )
        raise PolygonError(
            f"no vertex lies near the corner at angle {np.degrees(a[k]):.0f} deg, distance "
            f"{radius:g} from vertex {center} (the surface ends or folds before); "
            "pick a smaller radius or another centre"
        )
    out = region.to_global[idx[best]]
    if len(np.unique(out)) < n:
        raise PolygonError(f"radius {radius:g} is too small for {n} distinct corners on this mesh")
    return out


#: sizes tried, as fractions of a refused rectangle's, for the one that fits
FIT_SCALES = (0.75, 0.5, 0.35, 0.25)


def checked_rectangle(
    vertices, faces, center, width: float, height: float, rotation: float, reference=None
) -> list[SurfacePoint]:
    """The corners of :func:`~core.corners.placement.geodesic_rectangle`, returned only once the polygon
    they make has coordinates (its region, inside and injectivity checks pass, as
    :func:`surface_coordinates` will run them). Otherwise :class:`PolygonError` with the reason and
    the largest of :data:`FIT_SCALES` times the size that does, when one does."""

    def build(s: float) -> list[SurfacePoint]:
        corners = geodesic_rectangle(
            vertices, faces, center, s * width, s * height, rotation, reference=reference
        )
        SurfacePolygon(vertices, faces, corners)
        return corners

    try:
        return build(1.0)
    except (PolygonError, MeshError) as ex:
        reason = ex
    for s in FIT_SCALES:
        try:
            build(s)
        except (PolygonError, MeshError):
            continue
        raise PolygonError(
            f"a {width:g} x {height:g} rectangle has no coordinates here ({reason}); a "
            f"{s * width:.3g} x {s * height:.3g} one does"
        ) from None
    raise reason
