"""Surface Coordinates core: barycentric coordinates on surfaces (Rustamov, SGP 2010).

Pure NumPy + pygeodesic; never imports bpy. Arrays in, arrays out::

    import core
    res = core.surface_coordinates(vertices, faces, corners, planar="mean_value")
    res.vertices, res.weights          # (r,) inside vertices, (r, n) coordinates
    core.center_of_mass(vertices, faces, corners, weights)      # (n,) -> (3,); (r, n) -> (r, 3)
    m = core.correspond(src_v, src_f, src_c, dst_v, dst_f, dst_c)

Corners may be surface points anywhere on the mesh, not only vertices::

    p = core.closest_points(vertices, triangles, [[0.1, 0.2, 0.3]]).points()[0]
    corners = core.geodesic_polygon(vertices, triangles, p, width=0.10, height=0.06, rotation=0.3)
    res = core.surface_coordinates(vertices, triangles, corners)   # rows per input vertex
"""

from .corners.placement import Placer, geodesic_rectangle, shoot_corners
from .corners.polygon import geodesic_polygon
from .corners.surface_point import ClosestPoints, InsertedPoints, SurfacePoint, closest_points, insert_points
from .errors import MeshError, PolygonError, SurfaceCoordsError, UndefinedCoordinatesError, WorkerError
from .exp_map.frames import TANGENT_MODES
from .outputs.coordinates import RingCoordinates, SurfaceCoordinates
from .outputs.interpolation import decal_uv, interpolate, regular_polygon
from .outputs.layout import LayoutUV, layout_from_edges, layout_uv
from .pipeline import SurfacePolygon, center_of_mass, surface_coordinates
from .reconstruct.center_of_mass import SurfacePoints
from .reconstruct.correspondence import Correspondence, correspond
from .single_point import PointCoordinates, coordinates_at_point
from .weights.planar import (
    PLANAR_KINDS,
    discrete_harmonic,
    maximum_entropy,
    mean_value,
    planar_coordinates,
    wachspress,
)

__all__ = [
    "PLANAR_KINDS",
    "TANGENT_MODES",
    "MeshError",
    "PolygonError",
    "SurfaceCoordsError",
    "UndefinedCoordinatesError",
    "WorkerError",
    "SurfacePolygon",
    "SurfaceCoordinates",
    "RingCoordinates",
    "SurfacePoints",
    "PointCoordinates",
    "Correspondence",
    "surface_coordinates",
    "center_of_mass",
    "coordinates_at_point",
    "geodesic_polygon",
    "correspond",
    "interpolate",
    "decal_uv",
    "regular_polygon",
    "mean_value",
    "wachspress",
    "discrete_harmonic",
    "maximum_entropy",
    "planar_coordinates",
    "SurfacePoint",
    "ClosestPoints",
    "InsertedPoints",
    "closest_points",
    "insert_points",
    "geodesic_rectangle",
    "shoot_corners",
    "Placer",
    "LayoutUV",
    "layout_uv",
    "layout_from_edges",
]
