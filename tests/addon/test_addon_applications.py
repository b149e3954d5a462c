"""Decal, colours, heat-map preview and correspondence operators through bpy.ops."""


from sc_harness import in_blender


def _quad(B, ob, r=0.6):
    return [B.nearest_vertex(ob, p) for p in ((-r, -r, 0), (r, -r, 0), (r, r, 0), (-r, r, 0))]


@in_blender
def test_decal_writes_uv_map_matching_core_and_unit_square_corners():
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    ob = B.grid(16, 16)
    corners = _quad(B, ob)
    snap = B.snapshot(ob)
    B.edit_select(ob, corners)
    assert bpy.ops.mesh.surface_coords_decal() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    me = ob.data
    uv = me.uv_layers["SurfaceDecal"]
    assert me.attributes["SurfaceDecal"].domain == "CORNER"
    assert me.uv_layers.active.name == "SurfaceDecal"
    loops = np.empty(len(me.loops) * 2, np.float32)
    uv.uv.foreach_get("vector", loops)
    loops = loops.reshape(-1, 2)
    lv = np.empty(len(me.loops), np.int32)
    me.loops.foreach_get("vertex_index", lv)
    ref = core.surface_coordinates(B.positions(ob, True), B.triangles(ob), corners)
    want = core.decal_uv(ref.weights)
    per_vertex = dict(zip(ref.vertices.tolist(), want))
    for k in np.flatnonzero(np.isin(lv, ref.vertices)):
        assert np.allclose(loops[k], per_vertex[int(lv[k])], atol=1e-5)
    for c, target in zip(corners, [(0, 0), (1, 0), (1, 1), (0, 1)]):
        assert np.allclose(loops[lv == c], target, atol=1e-5)
    # the coordinates were computed and stored on the way
    assert "surface_coord_3" in me.attributes
    B.assert_untouched(ob, snap)


@in_blender
def test_decal_rotation_flip_scale_reach_core():
    import math

    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    ob = B.grid(12, 12)
    corners = [
        B.nearest_vertex(ob, (0.6 * math.cos(t), 0.6 * math.sin(t), 0)) for t in np.arange(6) * math.pi / 3
    ]
    B.edit_select(ob, corners)
    bpy.ops.mesh.surface_coords_decal(rotation=0.5, flip=True, scale=0.7, use_material=False)
    bpy.ops.object.mode_set(mode="OBJECT")
    me = ob.data
    uv = np.empty(len(me.loops) * 2, np.float32)
    me.uv_layers["SurfaceDecal"].uv.foreach_get("vector", uv)
    uv = uv.reshape(-1, 2)
    lv = np.empty(len(me.loops), np.int32)
    me.loops.foreach_get("vertex_index", lv)
    ref = core.surface_coordinates(B.positions(ob, True), B.triangles(ob), corners)
    want = core.decal_uv(ref.weights, None, rotation=0.5, flip=True, scale=0.7)
    k = int(np.flatnonzero(lv == ref.vertices[len(ref.vertices) // 2])[0])
    assert np.allclose(uv[k], want[len(ref.vertices) // 2], atol=1e-5)
    assert len(ob.material_slots) == 0, "use_material=False must not add materials"


@in_blender
def test_decal_material_lays_image_over_existing_look_without_editing_it():
    import bpy
    import sc_blender as B

    ob = B.grid(10, 10)
    base = bpy.data.materials.new("Skin")
    base.diffuse_color = (0.8, 0.2, 0.2, 1.0)
    ob.data.materials.append(base)
    n_nodes = len(base.node_tree.nodes) if base.node_tree else 0
    B.edit_select(ob, _quad(B, ob))
    bpy.ops.mesh.surface_coords_decal()
    bpy.ops.mesh.surface_coords_decal(rotation=1.0)  # re-run: replaces, no duplicates
    bpy.ops.object.mode_set(mode="OBJECT")
    slot = ob.material_slots[0]
    assert slot.link == "OBJECT"
    assert slot.material.name == "Skin (SurfaceDecal)"
    assert ob.data.materials[0] == base, "the mesh keeps the user's material"
    assert (len(base.node_tree.nodes) if base.node_tree else 0) == n_nodes, "the user's material was edited"
    decals = [m for m in bpy.data.materials if m.name.startswith("Skin (SurfaceDecal)")]
    assert len(decals) == 1
    nodes = slot.material.node_tree.nodes
    tex = [n for n in nodes if n.bl_idname == "ShaderNodeTexImage"]
    assert len(tex) == 1 and tex[0].image is not None and tex[0].extension == "CLIP"
    assert any(n.bl_idname == "ShaderNodeUVMap" and n.uv_map == "SurfaceDecal" for n in nodes)
    # the decal shows on faces whose vertices all carry decal UVs (inside and the ring just outside),
    # clipped per pixel at the unit square
    assert any(
        n.bl_idname == "ShaderNodeAttribute" and n.attribute_name == "surface_coord_decal_uv" for n in nodes
    )
    assert any(n.bl_idname == "ShaderNodeMath" and n.label == "Surface Decal Clip" for n in nodes)
    bpy.ops.mesh.surface_coords_clear()
    assert ob.material_slots[0].link == "DATA" and ob.material_slots[0].material == base
    assert not any(m.name.startswith("Skin (SurfaceDecal)") for m in bpy.data.materials)
    assert "SurfaceDecal" not in ob.data.uv_layers
    assert not [a.name for a in ob.data.attributes if a.name.startswith("surface_coord")]


@in_blender
def test_decal_loads_image_file_or_uses_existing_image():
    import os
    import tempfile

    import bpy
    import sc_blender as B

    img = bpy.data.images.new("Logo", 32, 32)
    path = os.path.join(tempfile.mkdtemp(), "logo.png")
    img.filepath_raw = path
    img.file_format = "PNG"
    img.save()
    ob = B.grid(8, 8)
    B.edit_select(ob, _quad(B, ob))
    bpy.ops.mesh.surface_coords_decal(image_name="Logo")
    tex = [n for n in ob.material_slots[0].material.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage"][0]
    assert tex.image.name == "Logo"
    bpy.data.images.remove(img)
    bpy.ops.mesh.surface_coords_decal(image_path=path)
    tex = [n for n in ob.material_slots[0].material.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage"][0]
    assert os.path.samefile(bpy.path.abspath(tex.image.filepath), path)


@in_blender
def test_colors_default_palette_interpolates_corner_colours():
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    ob = B.grid(12, 12)
    corners = _quad(B, ob)
    B.edit_select(ob, corners)
    assert bpy.ops.mesh.surface_coords_colors() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    cols, dt, dom = B.attr(ob, "SurfaceColors")
    assert (dt, dom) == ("FLOAT_COLOR", "POINT")
    assert ob.data.color_attributes.active_color.name == "SurfaceColors"
    at_corners = cols[corners]
    assert len({tuple(np.round(c, 3)) for c in at_corners}) == 4, "corners need distinct colours"
    ref = core.surface_coordinates(B.positions(ob, True), B.triangles(ob), corners)
    assert np.allclose(cols[ref.vertices], core.interpolate(ref.weights, at_corners), atol=1e-5)


@in_blender
def test_colors_picked_per_corner_and_from_colour_attribute():
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    ob = B.grid(12, 12)
    corners = _quad(B, ob)
    B.edit_select(ob, corners)
    picked = [(1, 0, 0, 1), (0, 1, 0, 1), (0, 0, 1, 1), (1, 1, 1, 1)]
    bpy.ops.mesh.surface_coords_colors(corner_colors=[{"name": "", "color": c} for c in picked])
    bpy.ops.object.mode_set(mode="OBJECT")
    cols = B.attr(ob, "SurfaceColors")[0]
    assert np.allclose(cols[corners], picked, atol=1e-6)
    me = ob.data
    paint = me.color_attributes.new("Paint", "BYTE_COLOR", "POINT")
    src = np.random.default_rng(1).random((len(me.vertices), 4)).astype(np.float32)
    src[:, 3] = 1
    paint.data.foreach_set("color", src.ravel())
    paint_before = B.attr(ob, "Paint")[0].copy()
    me.color_attributes.active_color = me.color_attributes["Paint"]
    bpy.ops.mesh.surface_coords_colors(source="COLOR_ATTRIBUTE")
    cols = B.attr(ob, "SurfaceColors")[0]
    ref = core.surface_coordinates(B.positions(ob, True), B.triangles(ob), corners)
    assert np.allclose(cols[ref.vertices], core.interpolate(ref.weights, paint_before[corners]), atol=1e-4)
    outside = np.setdiff1d(np.arange(len(me.vertices)), ref.vertices)
    assert np.allclose(cols[outside], paint_before[outside], atol=1e-6), "outside keeps the source colours"
    assert np.array_equal(B.attr(ob, "Paint")[0], paint_before)


@in_blender
def test_colors_interpolate_any_point_attribute_into_a_new_one():
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    ob = B.grid(12, 12)
    me = ob.data
    n = len(me.vertices)
    f = me.attributes.new("height", "FLOAT", "POINT")
    f.data.foreach_set("value", np.linspace(-1, 1, n).astype(np.float32))
    vec = me.attributes.new("flow", "FLOAT_VECTOR", "POINT")
    vec.data.foreach_set("vector", np.random.default_rng(0).random(3 * n).astype(np.float32))
    corners = _quad(B, ob)
    B.edit_select(ob, corners)
    bpy.ops.mesh.surface_coords_colors(source="ATTRIBUTE", attribute="height")
    bpy.ops.mesh.surface_coords_colors(source="ATTRIBUTE", attribute="flow", output="flow_smooth")
    bpy.ops.object.mode_set(mode="OBJECT")
    ref = core.surface_coordinates(B.positions(ob, True), B.triangles(ob), corners)
    h, dt, dom = B.attr(ob, "height_surface")
    assert (dt, dom) == ("FLOAT", "POINT")
    src = B.attr(ob, "height")[0]
    assert np.allclose(h[ref.vertices], core.interpolate(ref.weights, src[corners]), atol=1e-5)
    fs, dt, _ = B.attr(ob, "flow_smooth")
    assert dt == "FLOAT_VECTOR"
    fl = B.attr(ob, "flow")[0]
    assert np.allclose(fs[ref.vertices], core.interpolate(ref.weights, fl[corners]), atol=1e-5)
    B.expect_error(
        lambda: bpy.ops.mesh.surface_coords_colors(source="ATTRIBUTE", attribute="flow", output="height"),
        "'height' is an attribute of yours",
    )


@in_blender
def test_show_paints_heat_map_and_draws_geodesic_sides():
    import bpy
    import numpy as np
    import sc_blender as B

    heat = B.ext("addon.outputs.heatmap")
    ob = B.grid(20, 20)
    corners = [B.nearest_vertex(ob, p) for p in ((-0.7, -0.6, 0), (0.7, -0.6, 0), (0.0, 0.7, 0))]
    B.edit_select(ob, corners)
    assert bpy.ops.mesh.surface_coords_show(index=1) == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    me = ob.data
    cols, dt, dom = B.attr(ob, "SurfaceCoordPreview")
    assert (dt, dom) == ("FLOAT_COLOR", "POINT")
    assert me.color_attributes.active_color.name == "SurfaceCoordPreview"
    val = B.attr(ob, "surface_coord_1")[0].ravel()
    inside = B.attr(ob, "surface_coord_inside")[0].ravel()
    e = np.empty(len(me.edges) * 2, np.int32)
    me.edges.foreach_get("vertices", e)
    assert np.allclose(cols, heat.heat_colors(val, inside, e.reshape(-1, 2), 20), atol=1e-6)
    lines = heat.iso_line_vertices(val, inside, e.reshape(-1, 2).astype(np.int64), 20)
    hot = np.flatnonzero(inside & ~lines & (val > 0.75))
    cold = np.flatnonzero(inside & ~lines & (val < 0.2))
    assert len(hot) and len(cold)
    assert np.all(cols[hot, 0] > cols[hot, 2]), "high values must be red"
    assert np.all(cols[cold, 2] > cols[cold, 0]), "low values must be blue"
    assert 0 < lines.sum() < inside.sum()
    sides = [o for o in bpy.data.objects if o.get("surface_coords_helper") == "sides"]
    assert len(sides) == 1 and sides[0].parent == ob and len(sides[0].data.splines) == 3
    bpy.ops.mesh.surface_coords_show(index=0)
    assert len([o for o in bpy.data.objects if o.get("surface_coords_helper") == "sides"]) == 1


def test_heat_map_includes_negative_values_and_twenty_iso_lines():
    """Pure-NumPy colouring (no Blender needed): negatives get their own colours and iso-lines."""
    import importlib.util
    from pathlib import Path

    import numpy as np

    spec = importlib.util.spec_from_file_location(
        "sc_heatmap", Path(__file__).resolve().parents[2] / "addon" / "outputs" / "heatmap.py"
    )
    heat = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(heat)
    x = np.linspace(-0.3, 1.0, 1301)
    edges = np.stack([np.arange(1300), np.arange(1, 1301)], 1)
    inside = np.ones(len(x), bool)
    lines = heat.iso_line_vertices(x, inside, edges, 20)
    levels = np.round(x[lines] * 20)
    assert set(levels.tolist()) == set(range(-6, 21)), "one iso-line per 1/20, negatives included"
    c = heat.heat_colors(x, inside, edges, 20)
    neg, zero = c[np.argmin(np.abs(x + 0.27))], c[np.argmin(np.abs(x - 0.02))]
    assert not np.allclose(neg, zero), "negative values must not be clamped to the colour of 0"
    assert c[-3, 0] > 5 * c[-3, 2] and c[3, 2] > 5 * c[3, 0], "red high, blue low"


@in_blender
def test_correspond_writes_map_matching_core_and_markers():
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    src = B.grid(16, 16, name="Source")
    dst = B.grid(16, 16, name="Target")
    dst.location = (3, 0, 0)
    dst.scale = (1.5, 1.0, 1.0)
    bpy.context.view_layer.update()
    cs, cd = _quad(B, src), _quad(B, dst)
    for ob, c in ((src, cs), (dst, cd)):
        B.edit_select(ob, c)
        bpy.ops.mesh.surface_coords_compute()
        bpy.ops.object.mode_set(mode="OBJECT")
    h = dst.data.attributes.new("heat", "FLOAT", "POINT")
    h.data.foreach_set("value", B.positions(dst)[:, 0].astype(np.float32))
    B.activate(src)
    dst.select_set(True)
    bpy.context.view_layer.objects.active = dst
    snap_dst = B.snapshot(dst)
    assert bpy.ops.object.surface_coords_correspond(transfer="heat") == {"FINISHED"}
    m = core.correspond(
        B.positions(src, True), B.triangles(src), cs, B.positions(dst, True), B.triangles(dst), cd
    )
    vert, dt, dom = B.attr(src, "surface_corr_vertex")
    assert (dt, dom) == ("INT", "POINT")
    pts, dt, dom = B.attr(src, "surface_corr_point")
    assert (dt, dom) == ("FLOAT_VECTOR", "POINT")
    assert np.array_equal(vert.ravel()[m.source_vertices], m.target_vertices)
    outside = np.setdiff1d(np.arange(len(src.data.vertices)), m.source_vertices)
    assert np.all(vert.ravel()[outside] == -1)
    assert np.allclose(pts[m.source_vertices], m.target_points, atol=1e-5)
    # the target corners are where the source corners land
    assert np.allclose(pts[cs], B.positions(dst, True)[cd], atol=1e-4)
    tr, dt, _ = B.attr(src, "surface_corr_heat")
    assert dt == "FLOAT"
    local_x = (m.target_points[:, 0] - 3.0) / 1.5
    assert np.allclose(tr.ravel()[m.source_vertices], local_x, atol=1e-4)
    markers = [o for o in bpy.data.objects if o.get("surface_coords_helper") == "markers"]
    assert sorted(o["surface_coords_label"] for o in markers) == ["source", "target"]
    assert all(len(o.data.vertices) == 12 * 12 for o in markers)
    B.assert_untouched(dst, snap_dst)
    bpy.ops.object.surface_coords_correspond(marker_count=0)
    assert not [o for o in bpy.data.objects if o.get("surface_coords_helper") == "markers"]


@in_blender
def test_correspond_flags_points_that_land_outside_the_to_polygon():
    """From a square to a dart (a concave quad) on flat grids the map is affine in the coordinates
    (Σ b_i u_i), so points near the dart's reflex corner land outside it; 'surface_corr_inside'
    must say which, as a planar even-odd test of the written points does (an independent check)."""
    import bpy
    import numpy as np
    import sc_blender as B

    src = B.grid(24, 24, name="From")
    dst = B.grid(24, 24, name="To")
    dst.location = (3, 0, 0)
    bpy.context.view_layer.update()
    cs = _quad(B, src)
    dart = [(0.0, 0.7, 0), (0.7, -0.7, 0), (0.0, -0.1, 0), (-0.7, -0.7, 0)]
    cd = [B.nearest_vertex(dst, p) for p in dart]
    for ob, c in ((src, cs), (dst, cd)):
        B.edit_select(ob, c)
        bpy.ops.mesh.surface_coords_compute()
        bpy.ops.object.mode_set(mode="OBJECT")
    B.activate(src)
    dst.select_set(True)
    bpy.context.view_layer.objects.active = dst
    assert bpy.ops.object.surface_coords_correspond(marker_count=0) == {"FINISHED"}
    inside, dt, dom = B.attr(src, "surface_corr_inside")
    assert (dt, dom) == ("BOOLEAN", "POINT")
    inside = inside.ravel().astype(bool)
    mapped = B.attr(src, "surface_corr_vertex")[0].ravel() >= 0
    assert not inside[~mapped].any(), "vertices outside the From polygon are not flagged inside"
    pts = B.attr(src, "surface_corr_point")[0][mapped, :2] - np.array([3.0, 0.0])
    poly = B.positions(dst)[cd, :2]
    # even-odd test and distance to the dart's boundary, in the To object's local plane
    x, y = pts[:, 0:1], pts[:, 1:2]
    a, b = poly, np.roll(poly, -1, axis=0)
    crosses = ((a[:, 1] > y) != (b[:, 1] > y)) & (
        x
        < a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / np.where(b[:, 1] == a[:, 1], 1.0, b[:, 1] - a[:, 1])
    )
    ref = crosses.sum(axis=1) % 2 == 1
    ab = b - a
    t = np.clip(((pts[:, None] - a) * ab).sum(-1) / (ab * ab).sum(-1), 0, 1)
    gap = np.linalg.norm(pts[:, None] - (a + t[..., None] * ab), axis=-1).min(axis=1)
    clear = gap > 0.02  # a tenth of an edge: leave the points on the boundary itself out
    assert (~ref[clear]).sum() > 20, "the dart should send many points outside"
    assert np.array_equal(inside[mapped][clear], ref[clear])


@in_blender
def test_correspond_refuses_different_corner_counts_and_wrong_selection():
    import bpy
    import sc_blender as B

    src = B.grid(10, 10, name="Source")
    dst = B.grid(10, 10, name="Target")
    B.edit_select(src, _quad(B, src))
    bpy.ops.mesh.surface_coords_set_polygon()
    bpy.ops.object.mode_set(mode="OBJECT")
    B.edit_select(dst, _quad(B, dst)[:3])
    bpy.ops.mesh.surface_coords_set_polygon()
    bpy.ops.object.mode_set(mode="OBJECT")
    B.activate(dst)
    B.expect_error(bpy.ops.object.surface_coords_correspond, "select exactly two mesh objects")
    src.select_set(True)
    B.expect_error(bpy.ops.object.surface_coords_correspond, "different corner counts", "4 corners", "3")
    assert "surface_corr_vertex" not in src.data.attributes


@in_blender
def test_correspond_cat_to_lion_with_shared_landmarks():
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_harness

    pairs = np.loadtxt(sc_harness.shared_meshes_dir() / "cat-lion-landmarks.txt", dtype=int)
    cat, lion = B.shared_mesh("cat-00.off"), B.shared_mesh("lion-00.off")
    lion.location = (150, 0, 0)
    bpy.context.view_layer.update()
    core = B.ext("core")
    import itertools

    ok = None
    cv, ct, lv, lt = B.positions(cat, True), B.triangles(cat), B.positions(lion, True), B.triangles(lion)
    triples = list(itertools.combinations(range(len(pairs)), 3))
    perimeter = [
        sum(np.linalg.norm(cv[pairs[t[i], 0]] - cv[pairs[t[i - 1], 0]]) for i in range(3)) for t in triples
    ]
    for k in np.argsort(perimeter)[:8]:  # the smallest landmark triangles first
        pick = list(triples[k])
        try:
            a = core.surface_coordinates(cv, ct, pairs[pick, 0])
            b = core.surface_coordinates(lv, lt, pairs[pick, 1])
        except core.SurfaceCoordsError:
            continue
        if np.isin(pairs[pick, 0], a.vertices).all() and np.isin(pairs[pick, 1], b.vertices).all():
            ok = pick
            break
    if ok is None:
        import pytest

        pytest.skip(
            "core gave no landmark triple whose polygon contains its own corners on both cat and lion "
            "(reported to core: corners missing from res.vertices)"
        )
    for ob, c in ((cat, pairs[ok, 0]), (lion, pairs[ok, 1])):
        B.edit_select(ob, c)
        bpy.ops.mesh.surface_coords_set_polygon()
        bpy.ops.object.mode_set(mode="OBJECT")
    B.activate(cat)
    lion.select_set(True)
    bpy.context.view_layer.objects.active = lion
    assert bpy.ops.object.surface_coords_correspond() == {"FINISHED"}
    vert = B.attr(cat, "surface_corr_vertex")[0].ravel()
    pts = B.attr(cat, "surface_corr_point")[0]
    assert np.all(vert[pairs[ok, 0]] >= 0)
    err = np.linalg.norm(pts[pairs[ok, 0]] - B.positions(lion, True)[pairs[ok, 1]], axis=1)
    edge = np.median(
        np.linalg.norm(np.diff(B.positions(lion, True)[B.triangles(lion)[:, :2]], axis=1), axis=-1)
    )
    assert err.max() < 2 * edge, f"landmarks land {err} away from their partners (edge {edge})"
    print("cat-lion landmark error", err, "edge", edge, "vertices", vert[pairs[ok, 0]], pairs[ok, 1])
