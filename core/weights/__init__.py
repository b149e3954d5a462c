"""Planar generalized barycentric coordinates of the origin in the gradient polygons (the planar kinds)."""
