#!/usr/bin/env python3
"""``make demo``: a headless tour of the Surface Coordinates extension on Blender's own primitives.

Builds Suzanne, a UV sphere and a grid bent isometrically onto a cylinder (plus its flat twin), drives the
operators through ``bpy.ops`` exactly as a user or script would, saves ``out/demo.blend`` and renders a
PNG of each result with Workbench into ``out/``; then recreates the paper's figures with Cycles at 1280x720
(scripts/paper_figures.py; the real meshes come from ``../shared/meshes`` beside the checkout, and without
them only the sheet figure is made). ``--docs`` also writes the README's copies into ``docs/img/``.

The add-on package is registered from this checkout (the repository root *is* the extension package):
the same code the zip installs, no download needed.
"""
import math
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "out"

os.environ.setdefault("BLENDER_USER_RESOURCES", tempfile.mkdtemp(prefix="surface_coords_demo_"))
import bpy  # noqa: E402  (bpy first: it makes bmesh importable)
import bmesh  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from paper_figures import activate, click_corners, roll_onto_cylinder, world_positions  # noqa: E402  (one copy of the scene helpers)


def register_from_checkout():
    """Import the checkout as package ``surface_coords`` (a symlink in a temp dir) and register it."""
    pkg_dir = Path(tempfile.mkdtemp(prefix="surface_coords_pkg_"))
    (pkg_dir / "surface_coords").symlink_to(ROOT, target_is_directory=True)
    sys.path.insert(0, str(pkg_dir))
    import surface_coords
    surface_coords.register()
    return surface_coords


def clear_scene():
    for coll in (bpy.data.objects, bpy.data.meshes, bpy.data.materials, bpy.data.cameras, bpy.data.lights):
        for item in list(coll):
            coll.remove(item)


def main_part(obj):
    """Vertices of the largest connected part (Suzanne's eyes are separate parts)."""
    e = np.empty(len(obj.data.edges) * 2, np.int32)
    obj.data.edges.foreach_get("vertices", e)
    e = e.reshape(-1, 2)
    lab = np.arange(len(obj.data.vertices))
    while True:
        m = np.minimum(lab[e[:, 0]], lab[e[:, 1]])
        new = lab.copy()
        np.minimum.at(new, e[:, 0], m)
        np.minimum.at(new, e[:, 1], m)
        new = new[new]
        if np.array_equal(new, lab):
            break
        lab = new
    return lab == np.bincount(lab).argmax()


def nearest(obj, p):
    d = np.linalg.norm(world_positions(obj) - np.asarray(p), axis=1)
    d[~main_part(obj)] = np.inf
    return int(np.argmin(d))


def ring_corners(obj, center, rings, n):
    """n vertices at graph distance ``rings`` around ``center``, in angular order (a nice n-gon)."""
    e = np.empty(len(obj.data.edges) * 2, np.int32)
    obj.data.edges.foreach_get("vertices", e)
    e = e.reshape(-1, 2)
    dist = np.full(len(obj.data.vertices), -1)
    dist[center] = 0
    for d in range(1, rings + 1):
        front = dist == d - 1
        hit = np.concatenate([e[front[e[:, 0]], 1], e[front[e[:, 1]], 0]])
        hit = hit[dist[hit] < 0]
        dist[hit] = d
    ring = np.flatnonzero(dist == rings)
    p = world_positions(obj)
    q = p[ring] - p[center]
    _, _, vt = np.linalg.svd(q - q.mean(0))
    ring = ring[np.argsort(np.arctan2(q @ vt[1], q @ vt[0]))]
    return [int(ring[int(k * len(ring) / n)]) for k in range(n)]


def build_scene():
    bpy.ops.mesh.primitive_monkey_add(location=(0, 0, 0))
    suzanne = bpy.context.active_object
    suzanne.name = "Suzanne"
    mod = suzanne.modifiers.new("Subdivision", "SUBSURF")
    mod.levels = 4
    bpy.ops.object.modifier_apply(modifier=mod.name)
    bpy.ops.object.shade_smooth()

    bpy.ops.mesh.primitive_uv_sphere_add(segments=96, ring_count=48, location=(3, 0, 0))
    sphere = bpy.context.active_object
    sphere.name = "Sphere"
    bpy.ops.object.shade_smooth()

    flat, bent = None, None
    for name, x0, bend in (("Sheet", 6.0, False), ("BentSheet", 9.0, True)):
        bpy.ops.mesh.primitive_grid_add(x_subdivisions=120, y_subdivisions=120, size=2.0, location=(x0, 0, 0))
        ob = bpy.context.active_object
        ob.name = name
        if bend:  # isometric bend: roll the sheet onto a cylinder (lengths unchanged)
            roll_onto_cylinder(ob, 0.7)
            bent = ob
        else:
            flat = ob
        bpy.ops.object.shade_smooth()
    return suzanne, sphere, flat, bent


def render(path, objects, color_type, view=(0.0, -1.0, 0.35), lens=50, hide_others=True, size=(640, 480),
           engine="BLENDER_WORKBENCH"):
    """Workbench (attribute colours) or, for materials, a few Cycles CPU samples."""
    scene = bpy.context.scene
    scene.render.engine = engine
    if engine == "CYCLES":
        scene.cycles.device = "CPU"
        scene.cycles.samples = 24
        scene.cycles.use_denoising = False
        world = scene.world or bpy.data.worlds.new("DemoWorld")
        scene.world = world
        world.color = (0.05, 0.05, 0.06)
        if world.node_tree is not None:
            bg = world.node_tree.nodes.get("Background")
            if bg is not None:
                bg.inputs["Color"].default_value = (0.05, 0.05, 0.06, 1.0)
        if bpy.data.objects.get("DemoSun") is None:
            sun = bpy.data.objects.new("DemoSun", bpy.data.lights.new("DemoSun", "SUN"))
            sun.data.energy = 4.0
            sun.rotation_euler = (math.radians(50), math.radians(-20), math.radians(-30))
            scene.collection.objects.link(sun)
    scene.render.resolution_x, scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.display.shading.light = "STUDIO"
    scene.display.shading.color_type = color_type
    scene.display.shading.show_cavity = False
    scene.display.shading.show_object_outline = False
    scene.display.shading.single_color = (0.8, 0.8, 0.8)
    scene.render.image_settings.file_format = "PNG"
    keep = set(objects)
    for o in objects:
        keep.update(c for c in bpy.data.objects if c.parent == o)
    for o in scene.objects:
        o.hide_render = hide_others and o not in keep and o.type == "MESH" or (o.type == "CURVE" and o not in keep)
    pts = np.concatenate([world_positions(o) for o in objects])
    lo, hi = pts.min(0), pts.max(0)
    center, radius = (lo + hi) / 2, float(np.linalg.norm(hi - lo)) / 2
    cam_data = bpy.data.cameras.get("DemoCam") or bpy.data.cameras.new("DemoCam")
    cam_data.lens = lens
    cam = bpy.data.objects.get("DemoCam") or bpy.data.objects.new("DemoCam", cam_data)
    if cam.name not in scene.collection.objects:
        scene.collection.objects.link(cam)
    d = np.asarray(view, float)
    d /= np.linalg.norm(d)
    dist = radius / math.tan(cam_data.angle / 2) * 1.1
    cam.location = center + d * dist
    from mathutils import Vector
    cam.rotation_euler = (Vector(center) - cam.location).to_track_quat("-Z", "Y").to_euler()
    scene.camera = cam
    scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    print("rendered", path)


def place_decal_step(suzanne):
    """Place Decal: a label of exact size at the 3D cursor on Suzanne's forehead, over a clay material."""
    activate(suzanne)
    base = bpy.data.materials.get("Clay Suzanne") or bpy.data.materials.new("Clay Suzanne")
    base.use_nodes = True
    base.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.55, 0.6, 0.7, 1.0)
    if not suzanne.data.materials:
        suzanne.data.materials.append(base)
    bpy.context.scene.cursor.location = (0.0, -0.6, 1.25)          # above the forehead
    bpy.ops.mesh.surface_coords_place_decal(width=0.5, height=0.3, rotation=0.0)
    render(OUT / "suzanne_place_decal.png", [suzanne], "TEXTURE", view=(0.0, -1.0, 0.9), lens=60,
           engine="CYCLES")


def main():
    """The paper's figures, each scene saved beside its PNG. The operator tour below
    (:func:`tour`, Workbench) is kept for ``--tour``: it alone took longer than the demo's 3-minute budget."""
    OUT.mkdir(exist_ok=True)
    register_from_checkout()
    if "--tour" in sys.argv:
        tour()
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import paper_figures
    paper_figures.run(OUT, docs="--docs" in sys.argv)
    return 0


def tour():
    clear_scene()
    suzanne, sphere, flat, bent = build_scene()

    # 1. Suzanne: a pentagon on the forehead, coordinates, and corner 0 shown as a heat map
    click_corners(suzanne, ring_corners(suzanne, nearest(suzanne, (0.0, -0.3, 0.95)), 30, 5))
    bpy.ops.mesh.surface_coords_compute()
    bpy.ops.mesh.surface_coords_show(index=0)
    bpy.ops.object.mode_set(mode="OBJECT")
    render(OUT / "suzanne_coordinate.png", [suzanne], "VERTEX", view=(0.0, -0.8, 1.0), lens=60)

    # 2. UV sphere: a quad decal with a generated image
    quad = [(3 - 0.35, -0.9, -0.3), (3 + 0.35, -0.9, -0.3), (3 + 0.35, -0.9, 0.3), (3 - 0.35, -0.9, 0.3)]
    base = bpy.data.materials.new("Clay")
    base.diffuse_color = (0.75, 0.45, 0.3, 1.0)
    if base.node_tree is None:
        base.use_nodes = True
    base.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.75, 0.45, 0.3, 1.0)
    sphere.data.materials.append(base)     # the decal goes over the object's own material
    click_corners(sphere, [nearest(sphere, p) for p in quad])
    bpy.ops.mesh.surface_coords_decal(rotation=0.0)
    bpy.ops.object.mode_set(mode="OBJECT")
    render(OUT / "sphere_decal.png", [sphere], "TEXTURE", view=(0.0, -1.0, 0.2), lens=70, engine="CYCLES")

    # 3. Bent sheet: colours interpolated from its four corners
    quad_b = [(9 + x, y, 0) for x, y in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    quad_b = [nearest(bent, (9 + 0.7 * math.sin((x - 9) / 0.7), y, 0.7 * (1 - math.cos((x - 9) / 0.7))))
              for x, y, _ in quad_b]
    click_corners(bent, quad_b)
    bpy.ops.mesh.surface_coords_show(index=0)
    bpy.ops.object.mode_set(mode="OBJECT")
    render(OUT / "sheet_coordinate.png", [bent], "VERTEX", view=(0.3, -1.0, 0.8))
    bpy.ops.mesh.surface_coords_colors()
    render(OUT / "sheet_colors.png", [bent], "VERTEX", view=(0.3, -1.0, 0.8))

    # 4. Correspondence: the flat sheet (source) onto the bent one (target), colours carried over
    quad_f = [nearest(flat, (6 + x, y, 0)) for x, y in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    click_corners(flat, quad_f)
    bpy.ops.mesh.surface_coords_compute()
    bpy.ops.object.mode_set(mode="OBJECT")
    activate(flat)
    bent.select_set(True)
    bpy.context.view_layer.objects.active = bent
    bpy.ops.object.surface_coords_correspond(transfer="SurfaceColors", marker_count=16)
    flat.data.color_attributes.active_color = flat.data.color_attributes["surface_corr_SurfaceColors"]
    render(OUT / "sheet_correspondence.png", [flat, bent], "VERTEX", view=(0.0, -1.0, 1.2), size=(800, 400))

    # 5. Place Decal at the 3D cursor (a rectangle measured along the surface)
    place_decal_step(suzanne)

    bpy.ops.wm.save_as_mainfile(filepath=str(OUT / "demo.blend"))
    print("saved", OUT / "demo.blend")



if __name__ == "__main__":
    sys.exit(main())
