"""The heat-map material (per-pixel colour map and iso-lines of constant screen width).

The rendered checks use a case with a closed form: on a flat triangle surface coordinates are the
planar barycentric coordinates (uniqueness on triangles), so the coordinate of corner B of the triangle
A=(-1.8,-0.9), B=(1.8,-0.9), C=(-1.8,0.9) is (x - A_x) / (B_x - A_x): its iso-lines are the vertical
lines x = A_x + (k / 20) (B_x - A_x). Renders are small (320x180 Cycles CPU, few samples).
"""

from sc_harness import in_blender


def _triangle_strip():
    """A flat 4 x 2 grid (fine enough for the inside mask) with the triangle's corners clicked."""
    import bpy
    import numpy as np
    import sc_blender as B

    ob = B.grid(81, 41, size=1.0, name="Strip")
    ob.scale = (4, 2, 1)
    bpy.ops.object.transform_apply(scale=True)
    corners = [B.nearest_vertex(ob, p) for p in ((-1.8, -0.9, 0), (1.8, -0.9, 0), (-1.8, 0.9, 0))]
    co = B.positions(ob)[corners]
    assert np.allclose(co[:, :2], [(-1.8, -0.9), (1.8, -0.9), (-1.8, 0.9)], atol=0.03)
    B.edit_select(ob, corners)
    return ob, co


def _render(tmp, name, location, rotation, samples=8, engine="CYCLES"):
    import os

    import bpy
    import numpy as np
    import sc_blender as B

    sc = bpy.context.scene
    B.use_engine(sc, engine, samples)
    sc.render.resolution_x, sc.render.resolution_y, sc.render.resolution_percentage = 320, 180, 100
    sc.view_settings.view_transform = "Standard"
    cam = bpy.data.objects.get("TestCam") or bpy.data.objects.new("TestCam", bpy.data.cameras.new("TestCam"))
    if cam.name not in sc.collection.objects:
        sc.collection.objects.link(cam)
    cam.location, cam.rotation_euler = location, rotation
    sc.camera = cam
    if bpy.data.objects.get("TestSun") is None:
        sun = bpy.data.objects.new("TestSun", bpy.data.lights.new("TestSun", "SUN"))
        sun.data.energy = 3.0
        sc.collection.objects.link(sun)
    for o in bpy.data.objects:
        if o.get("surface_coords_helper"):
            o.hide_render = True
    sc.render.image_settings.file_format = "PNG"
    sc.render.filepath = os.path.join(tmp, name + ".png")
    bpy.ops.render.render(write_still=True)
    img = bpy.data.images.load(sc.render.filepath)
    px = np.array(img.pixels[:], np.float32).reshape(img.size[1], img.size[0], 4)[::-1, :, :3]  # row 0 = top
    bpy.data.images.remove(img)
    return px


def _dark_runs(row):
    """(start, length) of the runs of pixels clearly darker than their neighbourhood (iso-line pixels)."""
    import numpy as np

    lum = row.max(axis=1)  # lines darken every channel; the brightest one keeps contrast in the blues
    pad = np.pad(lum, 8, mode="edge")
    local = np.array([np.max(pad[i : i + 17]) for i in range(len(lum))])
    dark = lum < 0.75 * local
    runs, i = [], 0
    while i < len(dark):
        if dark[i]:
            j = i
            while j < len(dark) and dark[j]:
                j += 1
            runs.append((i, j - i))
            i = j
        else:
            i += 1
    return runs


def _coloured_span(line):
    """(first, last + 1) of the longest run of clearly coloured (heat-mapped) pixels, 3 px trimmed."""

    col = (line.max(axis=1) - line.min(axis=1)) > 0.12
    best, i = (0, 0), 0
    while i < len(col):
        if col[i]:
            j = i
            while j < len(col) and (col[j] or (j + 3 < len(col) and col[j + 1 : j + 4].any())):
                j += 1
            if j - i > best[1] - best[0]:
                best = (i, j)
            i = j
        else:
            i += 1
    return best[0] + 3, best[1] - 3


@in_blender
def test_heat_material_node_tree_reads_the_coordinate_attribute_and_builds_the_iso_lines():
    import bpy
    import sc_blender as B

    ob, _ = _triangle_strip()
    assert bpy.ops.mesh.surface_coords_show(index=1) == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    slot = ob.material_slots[0]
    assert slot.link == "OBJECT" and ob.data.materials[0] is None, "shown through an object-linked slot"
    mat = slot.material
    assert mat.get("surface_coords_heat") and mat.get("surface_coords_created")
    nodes = mat.node_tree.nodes
    attrs = {n.attribute_name for n in nodes if n.bl_idname == "ShaderNodeAttribute"}
    assert attrs == {"surface_coord_1", "surface_coord_inside"}
    ramp = next(n for n in nodes if n.bl_idname == "ShaderNodeValToRGB")
    cols = [tuple(e.color[:3]) for e in ramp.color_ramp.elements]
    assert cols[0][2] > cols[0][0] and cols[-1][0] > cols[-1][2], "blue low, red high"
    rng = next(n for n in nodes if n.label == "Coordinate Range")
    vals = B.attr(ob, "surface_coord_1")[0].ravel()
    inside = B.attr(ob, "surface_coord_inside")[0].ravel()
    assert rng.inputs["From Min"].default_value == min(0.0, float(vals[inside].min()))
    assert rng.inputs["From Max"].default_value == max(1.0, float(vals[inside].max()))
    levels = next(n for n in nodes if n.label == "Levels")
    assert levels.inputs[1].default_value == 20
    # the derivative comes from three Bump nodes (s, window x, window y): per pixel, in both engines
    bumps = [n for n in nodes if n.bl_idname == "ShaderNodeBump"]
    assert sorted(n.label for n in bumps) == ["Gradient s", "Gradient x", "Gradient y"]
    assert any(n.bl_idname == "ShaderNodeTexCoord" and n.outputs["Window"].is_linked for n in nodes)
    out = next(n for n in nodes if n.bl_idname == "ShaderNodeOutputMaterial")
    assert out.inputs["Surface"].is_linked
    # the resolution follows the render settings through drivers
    bpy.context.scene.render.resolution_x = 640
    bpy.context.view_layer.update()
    assert nodes["Resolution X"].outputs[0].default_value == 640
    # the colour attribute is still written for Solid / Workbench
    assert "SurfaceCoordPreview" in ob.data.color_attributes
    bpy.ops.mesh.surface_coords_clear()
    assert len(ob.material_slots) == 0, "Clear removes the slot it added"
    assert not [m.name for m in bpy.data.materials if m.get("surface_coords_heat")]


@in_blender
def test_heat_material_render_shows_the_twenty_per_unit_iso_lines_at_the_closed_form_places():
    iso_lines_at_closed_form_places("CYCLES", 8)


def iso_lines_at_closed_form_places(engine, samples):
    """The closed-form check of the iso-lines, rendered with ``engine`` (also run with EEVEE:
    tests/addon/test_addon_eevee.py)."""
    import math
    import tempfile

    import bpy
    import numpy as np

    _triangle_strip()
    assert bpy.ops.mesh.surface_coords_show(index=1) == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    tmp = tempfile.mkdtemp()
    px = _render(tmp, "top", (0, 0, 6), (0, 0, 0), samples=samples, engine=engine)
    # perspective camera straight down: x_px = 160 + x * 320 / (2 * 6 * tan(fov / 2))
    fov = bpy.context.scene.camera.data.angle
    scale = 320 / (2 * 6 * math.tan(fov / 2))
    y_world = -0.8  # b_B runs from 0 to (0.9 - 0.8) / 1.8 from the top
    row = int(round(90 - y_world * scale))
    x0, x1 = _coloured_span(px[row])  # inside the triangle on that row
    assert abs(x0 - (160 - 1.8 * scale)) < 6 and abs(x1 - (160 + 1.6 * scale)) < 8, (x0, x1)
    # the inside mask still follows the mesh's faces near the hypotenuse (the decal's edge): stop 1.5 faces before
    x1 = min(x1, int(160 + (1.6 - 0.075) * scale))
    runs = _dark_runs(px[row, x0:x1])
    centres = np.array([x0 + s + (n - 1) / 2 for s, n in runs])
    vmax = (1.6 - -1.8) / 3.6
    want = np.array([160 + (-1.8 + k / 20 * 3.6) * scale for k in range(1, int(vmax * 20 + 1e-9) + 1)])
    assert len(centres) == len(want) == 18, f"{len(centres)} lines found, {len(want)} expected: {runs}"
    assert np.max(np.abs(centres - want)) <= 1.0, f"iso-lines off their closed-form places: {centres - want}"
    assert all(1 <= n <= 3 for _, n in runs), f"line widths (px) {runs}"
    # the whole row of the triangle's base side: the 19 interior levels (+ the level 0 on side AC)
    base = px[int(round(90 + 0.85 * scale))]
    b0, b1 = _coloured_span(base)
    full = _dark_runs(base[b0 : min(b1, int(160 + (1.8 - 2 * 0.05 - 0.075) * scale))])
    assert len(full) == 19, f"{len(full)} interior iso-lines near the base, expected 19: {full}"


@in_blender
def test_heat_material_iso_lines_keep_their_screen_width_under_foreshortening():
    """Tilted camera: the lines' spacing on screen shrinks by half from near to far, their width does
    not (a vertex-colour or world-space line would thin out with the spacing)."""
    import math
    import tempfile

    import bpy
    import numpy as np

    _triangle_strip()
    assert bpy.ops.mesh.surface_coords_show(index=1) == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    # looking along +x from the side of corner A, tilted down: the lines run across the image
    px = _render(tempfile.mkdtemp(), "tilted", (-4.6, -0.7, 2.2), (math.radians(60), 0, math.radians(-90)))
    a, b = _coloured_span(px[:, 160])
    runs = _dark_runs(px[a:b, 160])
    assert len(runs) >= 12, f"too few iso-lines seen: {runs}"
    centres = np.array([s + (n - 1) / 2 for s, n in runs])
    gaps = np.diff(centres)
    assert gaps.max() > 1.6 * gaps.min(), f"the view is not foreshortened enough to test: {gaps}"
    widths = np.array([n for _, n in runs])
    assert widths.min() >= 1 and widths.max() <= 3, f"line widths (px) vary with depth: {widths}"


@in_blender
def test_heat_material_over_a_decal_gives_the_decal_back_and_clear_gives_the_users_material_back():
    import bpy

    ob, _ = _triangle_strip()
    skin = bpy.data.materials.new("Skin")
    ob.data.materials.append(skin)
    assert bpy.ops.mesh.surface_coords_decal() == {"FINISHED"}
    decal = ob.material_slots[0].material
    assert decal.name.startswith("Skin (SurfaceDecal)")
    assert bpy.ops.mesh.surface_coords_show(index=0) == {"FINISHED"}
    assert ob.material_slots[0].material.get("surface_coords_heat")
    assert bpy.ops.mesh.surface_coords_decal(rotation=0.5) == {"FINISHED"}  # the decal takes over again
    m = ob.material_slots[0].material
    assert m.get("surface_coords_decal") and m.get("surface_coords_base") == "Skin", "decal of the heat map"
    assert not [x.name for x in bpy.data.materials if x.get("surface_coords_heat")]
    assert bpy.ops.mesh.surface_coords_show(index=2) == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    bpy.ops.mesh.surface_coords_clear()
    assert ob.material_slots[0].link == "DATA" and ob.material_slots[0].material == skin
    assert sorted(x.name for x in bpy.data.materials) == ["Skin"]


@in_blender
def test_heat_material_draws_another_attribute_and_the_outside_one_without_grey():
    """The figure-7 form: an interpolated value inside, the true one outside, lines everywhere."""
    import bpy
    import sc_blender as B

    hm = B.ext("addon.outputs.heatmap_material")
    ob, _ = _triangle_strip()
    bpy.ops.object.mode_set(mode="OBJECT")
    mat = hm.build_heat_material(
        ob, 0, 0.0, 1.0, levels=10, size=4.0, attribute="inside_value", outside_attribute="outside_value"
    )
    nodes = mat.node_tree.nodes
    names = {n.attribute_name for n in nodes if n.bl_idname == "ShaderNodeAttribute"}
    assert names == {"inside_value", "outside_value", "surface_coord_inside"}
    assert next(n for n in nodes if n.label == "Levels").inputs[1].default_value == 10
    grey = next(n for n in nodes if n.label == "Inside" and n.bl_idname == "ShaderNodeMix")
    fac = hm.socket_of(grey.inputs, "Factor", "VALUE")
    assert not fac.is_linked and fac.default_value == 1.0, "no grey outside: the outside value is drawn"
    hm.apply(ob, mat)
    assert ob.material_slots[0].material == mat
    assert hm.remove(ob) == ["SurfaceCoords Heat Map"]
    assert len(ob.material_slots) == 0 and "SurfaceCoords Heat Map" not in bpy.data.materials
