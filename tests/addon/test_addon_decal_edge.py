"""The decal's edge at pixel sharpness, through bpy.ops on the installed zip.

The UV map carries the coordinates of the ring of vertices just outside the polygon (checked against
core's outer ring recomputed here from the stored corners), the material clips per pixel at the target
polygon, and a small Cycles render shows the edge on the geodesic sides: the edge found in the image
(sub-pixel crossings of half the contrast along rows and columns) against the traced sides projected
through the camera (bpy_extras.object_utils.world_to_camera_view)."""

from sc_harness import in_blender


def _place_on_sphere(shape="RECTANGLE"):
    import bpy
    import numpy as np
    import sc_blender as B

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    ob = B.uv_sphere(96, 48)
    black = bpy.data.materials.new("Black")
    black.use_nodes = True
    black.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    black.node_tree.nodes["Principled BSDF"].inputs["Roughness"].default_value = 1.0
    ob.data.materials.append(black)
    img = bpy.data.images.new("White", 256, 256, alpha=True)
    img.pixels.foreach_set(np.ones(256 * 256 * 4, np.float32))
    bpy.context.scene.cursor.location = (0.2, -1.0, 0.25)
    kw = (
        dict(width=0.9, height=0.6, rotation=0.35)
        if shape == "RECTANGLE"
        else dict(shape="POLYGON", sides=5, width=0.9)
    )
    assert bpy.ops.mesh.surface_coords_place_decal(output="MATERIAL", image_name=img.name, **kw) == {
        "FINISHED"
    }
    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)  # later tests add objects at the cursor
    return ob


@in_blender
def test_decal_uvs_continue_on_the_outer_ring_and_the_material_clips_at_the_target():
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    ob = _place_on_sphere()
    me = ob.data
    st = me["surface_coords_placement"].to_dict()
    pts = [core.SurfacePoint(int(c[0]), c[1:]) for c in st["corners"]]
    V, F = B.positions(ob, True), B.triangles(ob)
    res = core.surface_coordinates(V, F, pts, outer_ring=2)  # the add-on writes two rings
    assert len(res.ring.vertices) > 30 and len(res.ring.undefined) == 0
    v, w, inside = res.with_ring()
    want = dict(zip(v.tolist(), core.decal_uv(w)))
    uv = np.empty(len(me.loops) * 2, np.float32)
    me.uv_layers["SurfaceDecal"].uv.foreach_get("vector", uv)
    uv = uv.reshape(-1, 2)
    lv = np.empty(len(me.loops), np.int32)
    me.loops.foreach_get("vertex_index", lv)
    on_ring = np.isin(lv, res.ring.vertices)
    assert on_ring.sum() > 100
    for k in np.flatnonzero(np.isin(lv, v)):
        assert np.allclose(uv[k], want[int(lv[k])], atol=1e-5)
    # ring UVs lie outside the unit square (continued across the sides), inside ones within it
    out = np.array([want[int(x)] for x in res.ring.vertices])
    assert ((out < -1e-6) | (out > 1 + 1e-6)).any(1).mean() > 0.9
    # the masks: the inside one stays the inside; the material's is inside and ring
    has = B.attr(ob, "surface_coord_decal_uv")[0].ravel().astype(bool)
    assert set(np.flatnonzero(has).tolist()) == set(v.tolist())
    mask = B.attr(ob, "surface_coord_decal_inside")[0].ravel().astype(bool)
    assert set(np.flatnonzero(mask).tolist()) == set(res.vertices.tolist())
    mat = next(s.material for s in ob.material_slots if s.material)
    nodes = mat.node_tree.nodes
    assert {n.attribute_name for n in nodes if n.bl_idname == "ShaderNodeAttribute"} == {
        "surface_coord_decal_uv"
    }
    clip = [n for n in nodes if n.bl_idname == "ShaderNodeMath" and n.label == "Surface Decal Clip"]
    assert len(clip) == 1 and clip[0].operation == "LESS_THAN"
    assert abs(clip[0].inputs[1].default_value - 0.5) < 1e-7  # the unit square's apothem


def _placed(ob):
    """The placed decal's centre (world) and corners (surface points)."""
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    st = ob.data["surface_coords_placement"].to_dict()
    return np.array(st["center_xyz"]), [core.SurfacePoint(int(c[0]), c[1:]) for c in st["corners"]]


def _render(ob, c, res_x, res_y, samples, corners, engine="CYCLES"):
    """Render the decal (film transparent: black background) and project its traced geodesic sides
    through the camera with the render's own settings; returns (intensity (H, W), row 0 = bottom;
    projected sides (k, 2) in pixels)."""
    import os
    import tempfile

    import bpy
    import numpy as np
    import sc_blender as B
    from mathutils import Vector

    sc = bpy.context.scene
    # the scene's settings are put back afterwards: later tests in this Blender render too
    saved = [
        (sc.render, "engine"),
        (sc.cycles, "device"),
        (sc.cycles, "samples"),
        (sc.cycles, "use_denoising"),
        (sc.eevee, "taa_render_samples"),
        (sc.eevee, "use_shadows"),
        (sc.eevee, "use_raytracing"),
        (sc.cycles, "max_bounces"),
        (sc.render, "resolution_x"),
        (sc.render, "resolution_y"),
        (sc.render, "resolution_percentage"),
        (sc.view_settings, "view_transform"),
        (sc.render, "film_transparent"),
        (sc.render.image_settings, "file_format"),
        (sc.render.image_settings, "color_mode"),
        (sc.render.image_settings, "color_depth"),
        (sc.render, "filepath"),
        (sc, "camera"),
        (sc, "world"),
    ]
    saved = [(o, k, getattr(o, k)) for o, k in saved]
    world = None
    try:
        B.use_engine(sc, engine, samples)
        if engine != "EEVEE":
            sc.cycles.max_bounces = 0
        sc.render.resolution_x, sc.render.resolution_y, sc.render.resolution_percentage = res_x, res_y, 100
        sc.view_settings.view_transform = "Standard"
        world = bpy.data.worlds.new("EdgeWorld")
        sc.world = world
        world.use_nodes = True
        world.node_tree.nodes["Background"].inputs["Color"].default_value = (1, 1, 1, 1)
        world.node_tree.nodes["Background"].inputs["Strength"].default_value = 1.0
        cam = bpy.data.objects.new("EdgeCam", bpy.data.cameras.new("EdgeCam"))
        sc.collection.objects.link(cam)
        cam.location = Vector(c * 3.2)
        cam.rotation_euler = (Vector(c) - cam.location).to_track_quat("-Z", "Y").to_euler()
        cam.data.lens = 50
        sc.camera = cam
        for o in bpy.data.objects:
            if o.get("surface_coords_helper"):
                o.hide_render = True
        sc.render.film_transparent = True  # the white world lights the sphere but is not seen
        sc.render.image_settings.file_format = "PNG"
        sc.render.image_settings.color_mode = "RGBA"
        sc.render.image_settings.color_depth = "16"
        sc.render.filepath = os.path.join(tempfile.mkdtemp(), "edge.png")
        bpy.ops.render.render(write_still=True)
        img = bpy.data.images.load(sc.render.filepath)
        px = np.array(img.pixels[:], np.float32).reshape(img.size[1], img.size[0], 4)
        px = px[:, :, :3].mean(2) * px[:, :, 3]  # row 0 = bottom; the background black
        if os.environ.get("SURFACE_COORDS_KEEP_RENDERS"):
            import shutil

            shutil.copyfile(
                sc.render.filepath,
                os.path.join(os.environ["SURFACE_COORDS_KEEP_RENDERS"], f"decal_edge_{ob.name}.png"),
            )
        bpy.data.images.remove(img)
        return px, _projected_sides(ob, cam, corners, res_x, res_y)
    finally:
        for o, k, v in saved:
            setattr(o, k, v)
        if world is not None:
            bpy.data.worlds.remove(world)


def _note(text):
    """Print a measurement (and keep it beside the renders with SURFACE_COORDS_KEEP_RENDERS set)."""
    import os

    print(text)
    keep = os.environ.get("SURFACE_COORDS_KEEP_RENDERS")
    if keep:
        with open(os.path.join(keep, "decal_edge.txt"), "a") as fh:
            fh.write(text + "\n")


def _projected_sides(ob, cam, corners, W, H):
    """The polygon's traced geodesic sides projected into the image (pixels, centres at integers)."""
    import bpy
    import numpy as np
    import sc_blender as B
    from bpy_extras.object_utils import world_to_camera_view
    from mathutils import Vector

    core = B.ext("core")
    sc = bpy.context.scene
    V, F = B.positions(ob, True), B.triangles(ob)
    sides = core.surface_coordinates(V, F, corners).sides
    poly = []
    for s in sides:
        # densify: the side is straight within each face, its projection nearly so
        t = np.linspace(0, 1, 6)[:-1]
        dense = np.concatenate([a + t[:, None] * (b - a) for a, b in zip(s[:-1], s[1:])] + [s[-1:]])
        q = np.array([tuple(world_to_camera_view(sc, cam, Vector(p)))[:2] for p in dense])
        poly.append(q * [W, H] - 0.5)  # pixel centres at integers, row 0 = bottom
    return np.concatenate(poly)


def _edge_deviation(px, poly):
    """Sub-pixel crossings of half the contrast along every row and column, and their distances (pixels)
    to the projected sides ``poly``."""
    import numpy as np

    lo, hi = np.percentile(px, 2), np.percentile(px, 98)
    mid = 0.5 * (lo + hi)
    cross = []
    for axis in (0, 1):
        img = px if axis == 0 else px.T
        a, b = img[:, :-1], img[:, 1:]
        r, k = np.nonzero((a - mid) * (b - mid) < 0)
        f = (mid - a[r, k]) / (b[r, k] - a[r, k])
        x = k + f
        cross.append(np.c_[x, r] if axis == 0 else np.c_[r, x])
    cross = np.concatenate(cross)
    d = np.sqrt(((cross[:, None, :] - poly[None]) ** 2).sum(-1)).min(1)
    return d, len(cross), hi - lo


@in_blender
def test_render_decal_edge_lies_on_the_projected_geodesic_sides():
    import numpy as np

    ob = _place_on_sphere()
    c, corners = _placed(ob)
    d, count, contrast = _edge_deviation(*_render(ob, c, 200, 150, 16, corners))
    assert contrast > 0.4
    assert count > 250  # the whole outline was found (its perimeter is ~300 px)
    _note(
        f"rectangle edge vs projected geodesic sides: {count} crossings, max {d.max():.2f} px, "
        f"mean {d.mean():.2f} px"
    )
    assert d.max() <= 1.5, (d.max(), np.sort(d)[-5:])


@in_blender
def test_render_pentagon_decal_edge_lies_on_the_projected_geodesic_sides():
    ob = _place_on_sphere("POLYGON")
    c, corners = _placed(ob)
    d, count, contrast = _edge_deviation(*_render(ob, c, 200, 150, 16, corners))
    assert contrast > 0.4 and count > 200
    _note(
        f"pentagon edge vs projected geodesic sides: {count} crossings, max {d.max():.2f} px, mean {d.mean():.2f} px"
    )
    assert d.max() <= 1.5, d.max()


@in_blender
def test_render_decal_operator_edge_with_rotation_flip_and_scale():
    """The stored-polygon Decal with the image turned, mirrored and shrunk inside the polygon: the clip
    undoes them, so the edge is still the polygon's (a vertex quad here), not the image's."""
    import bpy
    import numpy as np
    import sc_blender as B

    ob = _place_on_sphere()
    bpy.ops.mesh.surface_coords_clear()
    V = B.positions(ob, True)
    c = np.array([0.2, -1.0, 0.25]) / np.linalg.norm([0.2, -1.0, 0.25])
    e1 = np.cross(c, [0, 0, 1.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(e1, c)
    corners = [
        B.nearest_vertex(ob, c + 0.42 * (np.cos(t) * e1 + np.sin(t) * e2)) for t in (0.3, 1.9, 3.4, 4.9)
    ]
    B.edit_select(ob, corners)
    assert bpy.ops.mesh.surface_coords_decal(image_name="White", rotation=0.5, flip=True, scale=1.5) == {
        "FINISHED"
    }
    bpy.ops.object.mode_set(mode="OBJECT")
    d, count, contrast = _edge_deviation(*_render(ob, V[corners].mean(0), 200, 150, 16, corners))
    assert contrast > 0.4 and count > 200
    _note(
        f"decal operator (rotation 0.5, flip, scale 1.5) edge vs geodesic sides: {count} crossings, "
        f"max {d.max():.2f} px, mean {d.mean():.2f} px"
    )
    assert d.max() <= 1.5, d.max()


def _sphere_quad():
    """A vertex quad on the sphere, selected in Edit Mode, and the sphere."""
    import bpy
    import numpy as np
    import sc_blender as B

    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    ob = B.uv_sphere(64, 32)
    c = np.array([0.2, -1.0, 0.25]) / np.linalg.norm([0.2, -1.0, 0.25])
    e1 = np.cross(c, [0, 0, 1.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(e1, c)
    corners = [
        B.nearest_vertex(ob, c + 0.42 * (np.cos(t) * e1 + np.sin(t) * e2)) for t in (0.3, 1.9, 3.4, 4.9)
    ]
    return ob, corners


@in_blender
def test_decal_on_reordered_corners_keeps_the_ring_in_step_and_an_old_state_gets_its_ring():
    """Reorder renumbers the stored coordinates without recomputing: the ring's columns follow the
    corners (the UV map then equals core's for the new order). A state stored before the ring was kept
    (no 'ring' in it) makes Decal compute the ring once."""
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    ob, corners = _sphere_quad()
    B.edit_select(ob, corners)
    assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    assert bpy.ops.mesh.surface_coords_reorder(first=1) == {"FINISHED"}
    assert bpy.ops.mesh.surface_coords_decal(use_material=False) == {"FINISHED"}
    new = corners[1:] + corners[:1]
    V, F = B.positions(ob, True), B.triangles(ob)
    v, w, _ = core.surface_coordinates(V, F, new, outer_ring=2).with_ring()
    got = B.uv_by_vertex(ob, "SurfaceDecal")
    np.testing.assert_allclose(got[v], core.decal_uv(w), atol=1e-5)
    # an old state: no ring stored, nothing cached
    st = ob.data["surface_coords"]
    del st["ring"]
    del st["ring_weights"]
    B.ext("addon.coords").clear_cache()
    bpy.ops.mesh.surface_coords_clear()
    B.edit_select(ob, new)
    assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    st = ob.data["surface_coords"]
    del st["ring"]
    del st["ring_weights"]
    B.ext("addon.coords").clear_cache()
    assert bpy.ops.mesh.surface_coords_decal(use_material=False) == {"FINISHED"}
    has = B.attr(ob, "surface_coord_decal_uv")[0].ravel().astype(bool)
    assert set(np.flatnonzero(has).tolist()) == set(v.tolist())
    np.testing.assert_allclose(B.uv_by_vertex(ob, "SurfaceDecal")[v], core.decal_uv(w), atol=1e-5)
    assert "ring" in ob.data["surface_coords"]  # written again with the fresh coordinates
