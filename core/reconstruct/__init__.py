"""From coordinates back to the surface: the Riemannian centre of mass, and correspondence between two
surfaces.
"""
