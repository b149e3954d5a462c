"""Which vertices a surface polygon holds: winding numbers, traced sides, and the refusals of polygons
that bound no disc.
"""
