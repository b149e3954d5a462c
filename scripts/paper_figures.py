"""The paper's figures, recreated by ``make demo``: Cycles CPU, 1280x720, few samples.

Each function builds its scene with the extension's operators (``bpy.ops``, as a user or a script would),
renders one PNG into ``out/`` and, with ``--docs``, a copy for the README into ``docs/img/``. The real
meshes come from the shared mesh folder beside the checkout (``../shared/meshes``); without it the
figures that need them are skipped with a note (the primitives' figures still render).

Imported by scripts/demo.py (which registers the extension from the checkout first).
"""

import math
import os
import time
from pathlib import Path

import bmesh
import bpy
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
WIDTH, HEIGHT = 1280, 720
SAMPLES = 8
DENOISE = os.environ.get("SURFACE_COORDS_DENOISE", "0") == "1"  # costs more than the render here


def shared_meshes():
    for cand in (
        ROOT.parent / "shared" / "meshes",
        Path(os.environ.get("SURFACE_COORDS_MESHES", "/nonexistent")),
        Path("/work/shared/meshes"),
    ):
        if cand.is_dir():
            return cand
    return None


# ---- scene helpers ------------------------------------------------------------------------------------


def read_mesh(path):
    path = str(path)
    if path.endswith(".off"):
        t = open(path).read().split()
        nv, nf = int(t[1]), int(t[2])
        v = np.array(t[4 : 4 + 3 * nv], float).reshape(-1, 3)
        rest = t[4 + 3 * nv :]
        faces, pos = [], 0
        for _ in range(nf):
            k = int(rest[pos])
            faces.append([int(x) for x in rest[pos + 1 : pos + 1 + k]])
            pos += 1 + k
        return v, faces
    verts, faces = [], []
    with open(path, errors="replace") as fh:
        for line in fh:
            if line.startswith("v "):
                verts.append([float(x) for x in line.split()[1:4]])
            elif line.startswith("f "):
                faces.append([int(s.split("/")[0]) - 1 for s in line.split()[1:]])
    return np.array(verts, float), faces


def mesh_object(name, verts, faces, location=(0, 0, 0), size=2.0, y_up=True, smooth=True):
    """A mesh object from arrays: y-up files turned z-up, centred and scaled to a bounding-box diagonal
    of ``size`` (the geometry is baked in; the object transform is a translation only)."""
    v = np.asarray(verts, float)
    if y_up:
        v = np.stack([v[:, 0], -v[:, 2], v[:, 1]], 1)
    lo, hi = v.min(0), v.max(0)
    v = (v - (lo + hi) / 2) * (size / np.linalg.norm(hi - lo))
    me = bpy.data.meshes.new(name)
    me.from_pydata(v.tolist(), [], [list(f) for f in faces])
    me.update()
    if smooth:
        me.shade_smooth()
    ob = bpy.data.objects.new(name, me)
    ob.location = location
    bpy.context.scene.collection.objects.link(ob)
    return ob


def activate(obj):
    for o in bpy.context.scene.objects:
        o.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj


def world_positions(obj):
    co = np.empty(len(obj.data.vertices) * 3, np.float32)
    obj.data.vertices.foreach_get("co", co)
    m = np.array(obj.matrix_world)
    return co.reshape(-1, 3) @ m[:3, :3].T + m[:3, 3]


def edges(obj):
    e = np.empty(len(obj.data.edges) * 2, np.int32)
    obj.data.edges.foreach_get("vertices", e)
    return e.reshape(-1, 2)


def facing_vertex(obj, direction, height=0.5):
    """The vertex most towards ``direction`` (world) among those near the given relative height."""
    p = world_positions(obj)
    z = (p[:, 2] - p[:, 2].min()) / max(np.ptp(p[:, 2]), 1e-9)
    ok = np.abs(z - height) < 0.12
    score = p @ np.asarray(direction, float)
    score[~ok] = -np.inf
    return int(np.argmax(score))


def ring_corners(obj, center, radius, n, phase=0.0):
    """n vertices around ``center`` at about ``radius`` (graph rings grown until their mean Euclidean
    distance reaches it), in angular order: a regular-looking n-gon."""
    e = edges(obj)
    p = world_positions(obj)
    dist = np.full(len(p), -1)
    dist[center] = 0
    d = 0
    while True:
        d += 1
        front = dist == d - 1
        hit = np.concatenate([e[front[e[:, 0]], 1], e[front[e[:, 1]], 0]])
        hit = hit[dist[hit] < 0]
        if len(hit) == 0:
            break
        dist[hit] = d
        ring = np.unique(hit)
        if np.mean(np.linalg.norm(p[ring] - p[center], axis=1)) >= radius:
            break
    q = p[ring] - p[center]
    _, _, vt = np.linalg.svd(q - q.mean(0))
    ang = np.arctan2(q @ vt[1], q @ vt[0])
    picks = []
    for k in range(n):
        a = phase + 2 * math.pi * k / n
        picks.append(int(ring[np.argmin(np.abs(np.angle(np.exp(1j * (ang - a)))))]))
    return picks


def click_corners(obj, corners):
    """What a user does: Edit Mode, vertex select, Shift-click the corners in order."""
    activate(obj)
    if obj.mode != "EDIT":
        bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_mode(type="VERT")
    bpy.ops.mesh.select_all(action="DESELECT")
    bm = bmesh.from_edit_mesh(obj.data)
    bm.verts.ensure_lookup_table()
    bm.select_history.clear()
    for i in corners:
        bm.verts[i].select = True
        bm.select_history.add(bm.verts[i])
    bmesh.update_edit_mesh(obj.data)


def roll_onto_cylinder(ob, radius):
    """Bend a grid object in its z = 0 plane onto a cylinder of ``radius`` about its y axis: an
    isometric bend (lengths along the surface unchanged, :func:`core.mesh.shapes.roll_onto_cylinder`)."""
    co = np.empty(len(ob.data.vertices) * 3, np.float32)
    ob.data.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    x = co[:, 0].copy()
    co[:, 0] = radius * np.sin(x / radius)
    co[:, 2] = radius * (1 - np.cos(x / radius))
    ob.data.vertices.foreach_set("co", co.ravel())
    ob.data.update()


def plain_material(ob, name, rgb):
    """Append a plain material of colour ``rgb`` (viewport and Principled base colour) to ``ob``."""
    mat = bpy.data.materials.new(name)
    mat.diffuse_color = (*rgb, 1.0)
    if mat.node_tree is None:
        mat.use_nodes = True
    mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (*rgb, 1.0)
    ob.data.materials.append(mat)
    return mat


def sphere_marker(name, location, radius, color):
    me = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=16, v_segments=8, radius=radius)
    bm.to_mesh(me)
    bm.free()
    me.shade_smooth()
    ob = bpy.data.objects.new(name, me)
    ob.location = location
    mat = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    mat.diffuse_color = (*color, 1.0)
    if mat.node_tree is None:
        mat.use_nodes = True
    bsdf = mat.node_tree.nodes.get("Principled BSDF")
    if bsdf is not None:
        bsdf.inputs["Base Color"].default_value = (*color, 1.0)
    me.materials.append(mat)
    bpy.context.scene.collection.objects.link(ob)
    return ob


def corner_dot(obj, vertex, radius):
    """The paper's dark red point at the corner whose coordinate is shown."""
    return sphere_marker(f"{obj.name} corner", world_positions(obj)[vertex], radius, (0.35, 0.0, 0.0))


def label(text, location, size, color=(0.02, 0.02, 0.2), facing=(0, -1, 0)):
    cu = bpy.data.curves.new(f"label {text}", "FONT")
    cu.body = text
    cu.size = size
    cu.align_x, cu.align_y = "CENTER", "CENTER"
    ob = bpy.data.objects.new(f"label {text}", cu)
    ob.location = location
    ob.rotation_euler = (math.radians(90), 0, math.atan2(facing[0], -facing[1]))
    mat = bpy.data.materials.get("LabelInk") or bpy.data.materials.new("LabelInk")
    mat.diffuse_color = (*color, 1.0)
    if mat.node_tree is None:
        mat.use_nodes = True
    mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (*color, 1.0)
    cu.materials.append(mat)
    bpy.context.scene.collection.objects.link(ob)
    return ob


def show(obj, corners, index):
    """Select the corners and Show Coordinate ``index`` (heat-map material, iso-lines per pixel)."""
    click_corners(obj, corners)
    assert bpy.ops.mesh.surface_coords_show(index=index, draw_sides=False) == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")


def setup_render(scene):
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = SAMPLES
    scene.cycles.use_adaptive_sampling = False
    # optional (SURFACE_COORDS_DENOISE=1): OpenImageDenoise with albedo and normal guides keeps the
    # 2-pixel iso-lines (they are in the albedo); on this 2-core machine it costs more than the render
    scene.cycles.use_denoising = DENOISE
    scene.cycles.denoiser = "OPENIMAGEDENOISE"
    scene.cycles.denoising_input_passes = "RGB_ALBEDO_NORMAL"
    scene.cycles.max_bounces = 1
    scene.render.resolution_x, scene.render.resolution_y = WIDTH, HEIGHT
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGB"
    scene.render.image_settings.color_depth = "8"
    scene.render.image_settings.compression = 100
    world = scene.world or bpy.data.worlds.new("FigureWorld")
    scene.world = world
    if world.node_tree is None:
        world.use_nodes = True
    bg = world.node_tree.nodes.get("Background")
    bg.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)  # white paper
    bg.inputs["Strength"].default_value = 0.55
    sun = bpy.data.objects.get("FigureSun")
    if sun is None:
        sun = bpy.data.objects.new("FigureSun", bpy.data.lights.new("FigureSun", "SUN"))
        scene.collection.objects.link(sun)
    sun.data.energy = 2.2
    sun.data.angle = math.radians(10)
    return sun


def frame(objects, view, lens=50.0, margin=1.08):
    """Camera looking along -``view`` at the objects' bounding box, fitted to the frame."""
    from mathutils import Vector

    scene = bpy.context.scene
    pts = np.concatenate([world_positions(o) for o in objects if o.type == "MESH"])
    lo, hi = pts.min(0), pts.max(0)
    center = (lo + hi) / 2
    cam_data = bpy.data.cameras.get("FigureCam") or bpy.data.cameras.new("FigureCam")
    cam_data.lens = lens
    cam = bpy.data.objects.get("FigureCam") or bpy.data.objects.new("FigureCam", cam_data)
    if cam.name not in scene.collection.objects:
        scene.collection.objects.link(cam)
    d = np.asarray(view, float)
    d /= np.linalg.norm(d)
    cam.location = center + d * 10.0
    cam.rotation_euler = (Vector(center) - cam.location).to_track_quat("-Z", "Y").to_euler()
    scene.camera = cam
    bpy.context.view_layer.update()
    # fit: project the points into the camera and scale the distance so they fill the frame
    m = np.array(cam.matrix_world.inverted())
    q = pts @ m[:3, :3].T + m[:3, 3]
    aspect = WIDTH / HEIGHT
    tan_x = math.tan(cam_data.angle / 2) if aspect >= 1 else math.tan(cam_data.angle / 2) * aspect
    tan_y = tan_x / aspect
    need = 0.0
    for axis, t in ((0, tan_x), (1, tan_y)):
        need = max(need, float(np.max(np.abs(q[:, axis]) / t + q[:, 2] + 10.0)))
    cam.location = center + d * need * margin
    sun = bpy.data.objects.get("FigureSun")
    if sun is not None:
        sun.rotation_euler = (Vector(d) + Vector((0.3, 0.0, 0.8))).to_track_quat("Z", "Y").to_euler()
    return cam


DOCS_WIDTH = 800  # pictures in docs/img/ are at most this wide: small in the repository


def docs_copy(png, name):
    """Write docs/img/<name>.png from a rendered PNG: scaled to DOCS_WIDTH, RGB, fully compressed,
    through Blender's own image writer (no imaging library needed); returns its path."""
    dst = ROOT / "docs" / "img" / f"{name}.png"
    dst.parent.mkdir(parents=True, exist_ok=True)
    img = bpy.data.images.load(str(png))
    w, h = img.size
    if w > DOCS_WIDTH:
        img.scale(DOCS_WIDTH, round(h * DOCS_WIDTH / w))
    scene = bpy.context.scene
    settings = scene.render.image_settings
    old = settings.file_format, settings.color_mode, settings.color_depth, settings.compression
    settings.file_format, settings.color_mode, settings.color_depth, settings.compression = (
        "PNG",
        "RGB",
        "8",
        100,
    )
    try:
        img.save_render(str(dst), scene=scene)
    finally:
        settings.file_format, settings.color_mode, settings.color_depth, settings.compression = old
        bpy.data.images.remove(img)
    print("docs picture", dst)
    return dst


def render(name, objects, view, out, docs=False, lens=50.0):
    scene = bpy.context.scene
    keep = set(objects)
    for o in scene.objects:
        if o.type in ("MESH", "CURVE", "FONT"):
            o.hide_render = o not in keep
    frame([o for o in objects if o.type == "MESH" and not o.name.startswith(("label", "marker"))], view, lens)
    path = Path(out) / f"{name}.png"
    scene.render.filepath = str(path)
    t = time.time()
    bpy.ops.render.render(write_still=True)
    print(f"rendered {path} ({time.time() - t:.1f} s)")
    if docs:
        docs_copy(path, name)
    bpy.ops.wm.save_as_mainfile(filepath=str(Path(out) / f"{name}.blend"), copy=True)
    return path


# ---- the figures --------------------------------------------------------------------------------------


def figure_polygons(meshes, out, docs):
    """Figures 3-4: a triangle, a quad and a pentagon on three different real meshes."""
    spot = mesh_object("Spot", *read_mesh(meshes / "spot.obj"), location=(-1.75, 0, 0))
    spot.rotation_euler = (0, 0, math.radians(-90))
    cheb = mesh_object("Cheburashka", *read_mesh(meshes / "cheburashka.obj"), location=(0, 0, 0))
    cat = mesh_object("Cat", *read_mesh(meshes / "cat-00.off"), location=(1.85, 0, 0))
    cat.rotation_euler = (0, 0, math.radians(90))
    bpy.context.view_layer.update()
    bpy.ops.object.select_all(action="DESELECT")
    placed = []
    # Cheburashka's quad is turned by 45 degrees: upright, it covers a folded sliver of the scan
    # (vertices 164, 165, 2531), which core refuses rather than leave a hole in the inside. Spot's
    # triangle stays under 0.4: at 0.4 a corner's shortest paths go round the other way inside it
    for ob, n, radius, height, phase in (
        (spot, 3, 0.35, 0.5, 90),
        (cheb, 4, 0.22, 0.3, 45),
        (cat, 5, 0.13, 0.62, 90),
    ):
        c = ring_corners(ob, facing_vertex(ob, (0, -1, 0), height), radius, n, phase=math.radians(phase))
        show(ob, c, 0)
        placed.append(corner_dot(ob, c[0], 0.025))
    render("fig_polygons", [spot, cheb, cat] + placed, (0.0, -1.0, 0.25), out, docs)


def figure_isometry(out, docs):
    """Figure 5: the same polygon on a flat and on an isometrically bent sheet (coordinates agree)."""
    objs = []
    for name, x0, bend in (("Flat sheet", -1.3, False), ("Bent sheet", 1.3, True)):
        bpy.ops.mesh.primitive_grid_add(x_subdivisions=100, y_subdivisions=100, size=2.0, location=(x0, 0, 0))
        ob = bpy.context.active_object
        ob.name = name
        if bend:  # roll onto a cylinder: lengths along the surface unchanged
            roll_onto_cylinder(ob, 0.85)
        ob.data.shade_smooth()
        objs.append(ob)
    bpy.context.view_layer.update()
    # the same five grid vertices (a pentagon) on both: vertex indices are shared by the two grids
    flat = objs[0]
    p = world_positions(flat) - np.array([-1.3, 0, 0])
    picks = []
    for k in range(5):
        a = math.pi / 2 + 2 * math.pi * k / 5
        picks.append(
            int(np.argmin(np.linalg.norm(p[:, :2] - 0.8 * np.array([math.cos(a), math.sin(a)]), axis=1)))
        )
    dots = []
    for ob in objs:
        show(ob, picks, 0)
        dots.append(corner_dot(ob, picks[0], 0.03))
    render("fig_isometry", objs + dots, (0.0, -1.0, 1.1), out, docs)


def figure_height(meshes, out, docs):
    """Figure 7: the height (z) interpolated from the polygon's corners (inside) next to the true height
    (outside), with the same colours and iso-lines: the interpolant's lines approximately continue them."""
    ob = mesh_object("Spot", *read_mesh(meshes / "spot.obj"))
    ob.rotation_euler = (0, 0, math.radians(-90))
    bpy.context.view_layer.update()
    p = world_positions(ob)
    me = ob.data
    h = me.attributes.new("height", "FLOAT", "POINT")
    h.data.foreach_set("value", p[:, 2].astype(np.float32))
    c = ring_corners(ob, facing_vertex(ob, (0.0, -1, 0), 0.5), 0.30, 5, phase=math.pi / 2)
    click_corners(ob, c)
    assert bpy.ops.mesh.surface_coords_colors(
        source="ATTRIBUTE", attribute="height", output="height_surface"
    ) == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    from surface_coords.addon.outputs import heatmap_material

    lo, hi = float(p[:, 2].min()), float(p[:, 2].max())
    mat = heatmap_material.build_heat_material(
        ob, 0, 0.0, 1.0, levels=20, size=2.0, attribute="height_norm", outside_attribute="height_true"
    )
    # both fields normalised to the bunny's height range, so 20 iso-lines span it
    vals = np.empty(len(me.vertices), np.float32)
    me.attributes["height_surface"].data.foreach_get("value", vals)
    for name, arr in (("height_norm", vals), ("height_true", p[:, 2])):
        a = me.attributes.new(name, "FLOAT", "POINT")
        a.data.foreach_set("value", ((arr - lo) / (hi - lo)).astype(np.float32))
    heatmap_material.apply(ob, mat)
    dots = [sphere_marker(f"marker {k}", p[v], 0.025, (0.35, 0.0, 0.0)) for k, v in enumerate(c)]
    render("fig_height", [ob] + dots, (0.2, -1.0, 0.25), out, docs)


def decal_image(n=512, cells=8):
    """A checkerboard with a red band along the image's bottom and a blue one along its left side (so the
    decal's orientation shows)."""
    y, x = np.mgrid[0:n, 0:n] / n
    chk = ((np.floor(x * cells) + np.floor(y * cells)) % 2).astype(float)
    rgb = np.stack([0.95 - 0.8 * chk] * 3, -1)
    rgb[y < 1 / cells / 3] = (0.8, 0.05, 0.05)
    rgb[x < 1 / cells / 3] = (0.05, 0.15, 0.8)
    rgba = np.concatenate([rgb, np.ones((n, n, 1))], -1)
    img = bpy.data.images.new("Checker", n, n, alpha=True)
    img.pixels.foreach_set(rgba.astype(np.float32).ravel())
    img.pack()
    return img


def figure_decals(meshes, out, docs):
    """Figure 9: decals on curved surfaces (the unit square / a regular pentagon of the image)."""
    objs = []
    img = decal_image()
    spec = [
        ("Spot", "spot.obj", (-1.3, 0, 0), 4, 0.33, 0.5),
        ("Cheburashka", "cheburashka.obj", (1.3, 0, 0), 4, 0.22, 0.3),
    ]
    for name, fn, loc, n, radius, height in spec:
        ob = mesh_object(name, *read_mesh(meshes / fn), location=loc)
        if name == "Spot":
            ob.rotation_euler = (0, 0, math.radians(-90))
        bpy.context.view_layer.update()
        plain_material(ob, f"{name} clay", (0.8, 0.62, 0.5))
        c = ring_corners(ob, facing_vertex(ob, (0, -1, 0), height), radius, n, phase=math.pi / 4)
        click_corners(ob, c)
        assert bpy.ops.mesh.surface_coords_decal(image_name=img.name) == {"FINISHED"}
        bpy.ops.object.mode_set(mode="OBJECT")
        objs.append(ob)
    render("fig_decals", objs, (0.0, -1.0, 0.3), out, docs)


def figure_correspondence(meshes, out, docs):
    """Figure 10: cat -> lion. Three shared landmarks (labelled dark blue spheres) make the triangle on
    both; the coloured spheres are new correspondences found with surface coordinates."""
    pairs = np.loadtxt(meshes / "cat-lion-landmarks.txt", int)
    # (12, 19, 9) winds around a part on both: its sides enclose 1,014 cat vertices, the directions 167
    tri = pairs[[12, 2, 9]]
    cat = mesh_object("Cat", *read_mesh(meshes / "cat-00.off"), location=(-0.95, 0, 0))
    lion = mesh_object("Lion", *read_mesh(meshes / "lion-00.off"), location=(0.95, 0, 0))
    for ob in (cat, lion):
        ob.rotation_euler = (0, 0, math.radians(-90))
        plain_material(ob, f"{ob.name} grey", (0.75, 0.75, 0.75))
    bpy.context.view_layer.update()
    for ob, col in ((cat, 0), (lion, 1)):
        click_corners(ob, [int(v) for v in tri[:, col]])
        assert bpy.ops.mesh.surface_coords_set_polygon() == {"FINISHED"}
        bpy.ops.object.mode_set(mode="OBJECT")
    activate(cat)
    lion.select_set(True)
    bpy.context.view_layer.objects.active = lion
    assert bpy.ops.object.surface_coords_correspond(marker_count=14, marker_size=0.012) == {"FINISHED"}
    extra = []
    for ob, col in ((cat, 0), (lion, 1)):
        p = world_positions(ob)
        for k, v in enumerate(tri[:, col]):
            extra.append(sphere_marker(f"marker landmark {ob.name} {k}", p[v], 0.03, (0.0, 0.0, 0.25)))
            extra.append(label(str(k + 1), p[v] + np.array([0.0, -0.05, 0.09]), 0.09))
    markers = [o for o in bpy.data.objects if o.get("surface_coords_helper") == "markers"]
    markers += [c for o in markers for c in o.children]
    ink = bpy.data.materials.new("MarkerInk")  # Cycles shows the markers' colour attribute
    ink.use_nodes = True
    a = ink.node_tree.nodes.new("ShaderNodeAttribute")
    a.attribute_name = "MarkerColor"
    ink.node_tree.links.new(a.outputs["Color"], ink.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
    for o in markers:
        if o.type == "MESH" and "MarkerColor" in o.data.color_attributes:
            o.data.materials.clear()
            o.data.materials.append(ink)
    render("fig_correspondence", [cat, lion] + extra + markers, (0.15, -1.0, 0.3), out, docs)


def clear_scene():
    for coll in (bpy.data.objects, bpy.data.meshes, bpy.data.materials, bpy.data.curves, bpy.data.images):
        for item in list(coll):
            coll.remove(item)


def run(out, docs=False, only=None):
    """All figures into ``out``; returns the paths rendered."""
    meshes = shared_meshes()
    setup_render(bpy.context.scene)
    jobs = [("isometry", lambda: figure_isometry(out, docs))]
    if meshes is not None:
        jobs = (
            [("polygons", lambda: figure_polygons(meshes, out, docs))]
            + jobs
            + [
                ("height", lambda: figure_height(meshes, out, docs)),
                ("decals", lambda: figure_decals(meshes, out, docs)),
                ("correspondence", lambda: figure_correspondence(meshes, out, docs)),
            ]
        )
    else:
        print("note: the shared meshes (../shared/meshes) are missing: only the sheet figure is made")
    for name, job in jobs:
        if only and name not in only:
            continue
        clear_scene()
        setup_render(bpy.context.scene)
        t = time.time()
        job()
        print(f"figure {name}: {time.time() - t:.1f} s")
