#!/usr/bin/env python3
"""``make demo``: a headless tour of the Surface Coordinates extension on Blender's own primitives.

Builds Suzanne, a UV sphere and a grid bent isometrically onto a cylinder (plus its flat twin), drives the
operators through ``bpy.ops`` exactly as a user or script would, saves ``out/demo.blend`` and renders a
PNG of each result with Workbench into ``out/``; then recreates the paper's figures with Cycles at 1280x720
(scripts/paper_figures.py; the real meshes come from ``../shared/meshes`` beside the checkout, and without
them only the sheet figure is made). ``--docs`` also renders the user guide's pictures and writes every
picture the docs show into ``docs/img/`` (800 px wide, compressed); ``--guide`` renders only the guide's.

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


def render(
    path,
    objects,
    color_type,
    view=(0.0, -1.0, 0.35),
    lens=50,
    hide_others=True,
    size=(640, 480),
    engine="BLENDER_WORKBENCH",
):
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
        o.hide_render = (
            hide_others and o not in keep and o.type == "MESH" or (o.type == "CURVE" and o not in keep)
        )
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
    bpy.context.scene.cursor.location = (0.0, -0.6, 1.25)  # above the forehead
    bpy.ops.mesh.surface_coords_place_decal(output="MATERIAL", width=0.5, height=0.3, rotation=0.0)
    render(
        OUT / "suzanne_place_decal.png", [suzanne], "TEXTURE", view=(0.0, -1.0, 0.9), lens=60, engine="CYCLES"
    )


def main():
    """The paper's figures, each scene saved beside its PNG. ``--docs`` also renders the user guide's
    pictures (:func:`guide_figures`) and copies every picture the docs show into docs/img/;
    ``--guide`` renders only the guide's. The operator tour below (:func:`tour`, Workbench) is kept
    for ``--tour``: it is slow, and the figures show the same operators."""
    OUT.mkdir(exist_ok=True)
    register_from_checkout()
    if "--tour" in sys.argv:
        tour()
    docs = "--docs" in sys.argv or "--guide" in sys.argv
    if docs:
        guide_figures(docs=True)
    if "--guide" not in sys.argv:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        import paper_figures

        paper_figures.run(OUT, docs=docs)
    return 0


GUIDE_SIZE = (800, 450)  # small pictures: the docs show them at about this width


def to_docs(name):
    """docs/img/<name>.jpg from out/<name>.png (small, as every picture the docs show)."""
    from paper_figures import docs_copy

    docs_copy(OUT / f"{name}.png", name)


def clay(obj, name, rgb):
    mat = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    mat.use_nodes = True
    mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (*rgb, 1.0)
    obj.data.materials.append(mat)
    return mat


def guide_colors():
    """Surface Colors: one hue per corner of a pentagon on the bent sheet, blended across it."""
    clear_scene()
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=100, y_subdivisions=100, size=2.0)
    sheet = bpy.context.active_object
    sheet.name = "BentSheet"
    roll_onto_cylinder(sheet, 0.7)
    bpy.ops.object.shade_smooth()
    p = world_positions(sheet)
    angles = np.pi / 2 + np.arange(5) * 2 * np.pi / 5
    corners = [
        int(
            np.argmin(
                np.linalg.norm(p[:, 1:2] - 0.75 * np.sin(a), axis=1)
                + np.abs(np.arcsin(np.clip(p[:, 0] / 0.7, -1, 1)) * 0.7 - 0.75 * np.cos(a))
            )
        )
        for a in angles
    ]
    click_corners(sheet, corners)
    assert bpy.ops.mesh.surface_coords_colors() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    render(OUT / "guide_colors.png", [sheet], "VERTEX", view=(0.3, -1.0, 1.0), size=GUIDE_SIZE)
    to_docs("guide_colors")


def guide_layout():
    """Seamless Layout UV: a 3 x 2 grid of quads on a bent sheet, one checker across all six cells."""
    clear_scene()
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=90, y_subdivisions=60, size=2.0)
    sheet = bpy.context.active_object
    sheet.name = "LayoutSheet"
    sheet.scale = (1.0, 0.66, 1.0)
    bpy.ops.object.transform_apply(scale=True)
    p = world_positions(sheet)

    def at(x, y):
        return int(np.argmin(np.linalg.norm(p[:, :2] - (x, y), axis=1)))

    xs, ys = (-0.9, -0.3, 0.3, 0.9), (-0.6, 0.0, 0.6)
    quads = [
        [at(xs[c], ys[r]), at(xs[c + 1], ys[r]), at(xs[c + 1], ys[r + 1]), at(xs[c], ys[r + 1])]
        for r in range(2)
        for c in range(3)
    ]
    roll_onto_cylinder(sheet, 0.6)
    bpy.ops.object.shade_smooth()
    activate(sheet)
    text = "; ".join(" ".join(str(v) for v in q) for q in quads)
    assert bpy.ops.mesh.surface_coords_layout(polygons=text, columns=3) == {"FINISHED"}
    mat = clay(sheet, "Layout Checker", (0.8, 0.8, 0.8))
    nt = mat.node_tree
    uv = nt.nodes.new("ShaderNodeUVMap")
    uv.uv_map = "SurfaceLayout"
    checker = nt.nodes.new("ShaderNodeTexChecker")
    checker.inputs["Scale"].default_value = 24.0
    checker.inputs["Color1"].default_value = (0.9, 0.85, 0.2, 1.0)
    checker.inputs["Color2"].default_value = (0.1, 0.2, 0.6, 1.0)
    nt.links.new(uv.outputs["UV"], checker.inputs["Vector"])
    nt.links.new(checker.outputs["Color"], nt.nodes["Principled BSDF"].inputs["Base Color"])
    render(
        OUT / "guide_layout.png", [sheet], "TEXTURE", view=(0.2, -1.0, 1.1), size=GUIDE_SIZE, engine="CYCLES"
    )
    to_docs("guide_layout")


def clay_sphere_with_decals(rgb, *decals):
    """An empty scene but a smooth clay sphere of colour ``rgb`` with material-layer decals, each
    (3D cursor location, Place Decal options); returns the sphere, active."""
    clear_scene()
    bpy.ops.mesh.primitive_uv_sphere_add(segments=96, ring_count=48)
    sphere = bpy.context.active_object
    sphere.name = "Sphere"
    bpy.ops.object.shade_smooth()
    clay(sphere, "Clay Sphere", rgb)
    activate(sphere)
    for where, options in decals:
        bpy.context.scene.cursor.location = where
        assert bpy.ops.mesh.surface_coords_place_decal(output="MATERIAL", **options) == {"FINISHED"}
    return sphere


def guide_decals():
    """Several decals on one sphere, the second with a handle that was then moved and turned."""
    sphere = clay_sphere_with_decals(
        (0.75, 0.45, 0.3),
        ((-0.45, -0.9, 0.1), dict(width=0.5, height=0.35, rotation=0.2)),
        ((0.45, -0.9, -0.1), dict(width=0.45, height=0.45, shape="POLYGON", sides=6, handle=True)),
    )
    handle = next(o for o in bpy.data.objects if o.type == "EMPTY")
    handle.location = (0.5, -0.8, -0.35)  # what G and R do with the handle in the viewport
    handle.rotation_euler.rotate_axis("Z", 0.5)
    bpy.context.view_layer.update()
    bpy.ops.object.surface_coords_update_decals()
    render(
        OUT / "guide_decals.png",
        [sphere],
        "TEXTURE",
        view=(0.0, -1.0, 0.15),
        lens=70,
        size=GUIDE_SIZE,
        engine="CYCLES",
    )
    to_docs("guide_decals")


def guide_bake():
    """Bake Decals and the glTF round trip: two decals on a sphere as Blender shows them, then the same
    sphere baked, exported to glTF and imported into an empty scene (what an engine or viewer gets)."""
    sphere = clay_sphere_with_decals(
        (0.3, 0.5, 0.75),
        ((-0.4, -0.9, 0.2), dict(width=0.6, height=0.45, rotation=0.2)),
        ((0.45, -0.9, -0.2), dict(width=0.5, shape="POLYGON", sides=6)),
    )
    shot = dict(view=(0.0, -1.0, 0.15), lens=70, size=GUIDE_SIZE, engine="CYCLES")
    render(OUT / "guide_bake_blender.png", [sphere], "TEXTURE", **shot)
    to_docs("guide_bake_blender")
    activate(sphere)
    got = bpy.ops.object.surface_coords_bake_decals(resolution=1024, samples=8, replace_material=True)
    assert got == {"FINISHED"}
    path = OUT / "guide_bake.glb"
    assert bpy.ops.export_scene.gltf(filepath=str(path), export_format="GLB", use_selection=True) == {
        "FINISHED"
    }
    clear_scene()
    assert bpy.ops.import_scene.gltf(filepath=str(path)) == {"FINISHED"}
    imported = next(o for o in bpy.data.objects if o.type == "MESH")
    render(OUT / "guide_bake_gltf.png", [imported], "TEXTURE", **shot)
    to_docs("guide_bake_gltf")


def guide_figures(docs=True):
    """The user guide's pictures of results the paper's figures do not show (colors, the seamless
    layout, several decals with a handle), and the README's Place Decal picture."""
    guide_colors()
    guide_layout()
    guide_decals()
    guide_bake()
    clear_scene()
    suzanne = build_scene()[0]
    place_decal_step(suzanne)
    if docs:
        to_docs("suzanne_place_decal")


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
    sphere.data.materials.append(base)  # the decal goes over the object's own material
    click_corners(sphere, [nearest(sphere, p) for p in quad])
    bpy.ops.mesh.surface_coords_decal(rotation=0.0)
    bpy.ops.object.mode_set(mode="OBJECT")
    render(OUT / "sphere_decal.png", [sphere], "TEXTURE", view=(0.0, -1.0, 0.2), lens=70, engine="CYCLES")

    # 3. Bent sheet: colours interpolated from its four corners
    quad_b = [(9 + x, y, 0) for x, y in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    quad_b = [
        nearest(bent, (9 + 0.7 * math.sin((x - 9) / 0.7), y, 0.7 * (1 - math.cos((x - 9) / 0.7))))
        for x, y, _ in quad_b
    ]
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
