"""Polygon corners: surface points anywhere on the mesh, and corners placed exactly by geodesic shooting."""
