"""The results and what they are used for: the coordinates of a polygon's vertices, interpolation
of values given at the corners, decal UVs and seamless layouts.
"""
