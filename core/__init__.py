"""Surface Coordinates core: barycentric coordinates on surfaces (Rustamov, SGP 2010).

Pure NumPy + pygeodesic; never imports bpy. Arrays in, arrays out::

    import core
    res = core.surface_coordinates(vertices, faces, corners, planar="mean_value")
    res.vertices, res.weights          # (r,) inside vertices, (r, n) coordinates
    core.center_of_mass(vertices, faces, corners, weights)      # (n,) -> (3,); (r, n) -> (r, 3)
    m = core.correspond(src_v, src_f, src_c, dst_v, dst_f, dst_c)
"""
from .applications import Correspondence, correspond, decal_uv, interpolate, regular_polygon
from .center_of_mass import SurfacePoints
from .coordinates import (PointCoordinates, SurfaceCoordinates, SurfacePolygon, center_of_mass, geodesic_polygon,
                          coordinates_at_point, surface_coordinates)
from .errors import MeshError, PolygonError, SurfaceCoordsError, UndefinedCoordinatesError
from .exp_map import TANGENT_MODES
from .planar import PLANAR_KINDS, discrete_harmonic, maximum_entropy, mean_value, planar_coordinates, wachspress

__all__ = [
    "PLANAR_KINDS", "TANGENT_MODES", "MeshError", "PolygonError", "SurfaceCoordsError", "UndefinedCoordinatesError",
    "SurfacePolygon", "SurfaceCoordinates", "SurfacePoints", "PointCoordinates", "Correspondence",
    "surface_coordinates", "center_of_mass", "coordinates_at_point", "geodesic_polygon", "correspond", "interpolate",
    "decal_uv", "regular_polygon", "mean_value", "wachspress", "discrete_harmonic", "maximum_entropy",
    "planar_coordinates",
]
