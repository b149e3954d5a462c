"""Triangle meshes: faces to triangles, per-corner tables and submeshes, OBJ/OFF reading and
procedural test surfaces.
"""
