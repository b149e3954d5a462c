"""What the operator benchmarks share (run inside headless bpy): the extension registered from this
checkout, and the wavy 316 x 316 sheet (100,489 vertices, a regular mesh: MMP's worst case)."""

import os
import sys
import tempfile
from importlib import import_module
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def register_extension():
    """Register the extension from this checkout in a throwaway user folder; returns its package."""
    os.environ.setdefault("BLENDER_USER_RESOURCES", tempfile.mkdtemp(prefix="surface_coords_bench_"))
    pkg_dir = Path(tempfile.mkdtemp(prefix="surface_coords_pkg_"))
    (pkg_dir / "surface_coords").symlink_to(ROOT, target_is_directory=True)
    sys.path.insert(0, str(pkg_dir))
    pkg = import_module("surface_coords")
    pkg.register()
    return pkg


def wavy_sheet(subdivisions: int = 316):
    """An empty scene but the sheet: z = 0.12 sin(5x) cos(4y) on a 2 x 2 grid of ``subdivisions``
    faces a side ((subdivisions + 1)^2 vertices). Returns (object, mesh, (M, 3) float32 vertex
    positions)."""
    import bpy
    import numpy as np

    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=subdivisions, y_subdivisions=subdivisions, size=2.0)
    ob = bpy.context.active_object
    me = ob.data
    co = np.empty(len(me.vertices) * 3, np.float32)
    me.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    co[:, 2] = 0.12 * np.sin(5 * co[:, 0]) * np.cos(4 * co[:, 1])
    me.vertices.foreach_set("co", co.ravel())
    me.update()
    return ob, me, co
