"""Mesh decals (Place Decal's default output) through bpy.ops on the installed zip: a child object holding
the faces under the decal with its own UVs and material, the user's data untouched bit for bit (the
whole-data snapshot of sc_userdata), removed by Remove Decal and Clear, and exported to glTF as it is.

References the code under test did not produce: the coordinates recomputed here by core from the stored
corners (with two outer rings), the symmetry of a square on a uniform grid (the centre vertex maps to
(0.5, 0.5)), the grid's own normal and spacing for the lift, and the .glb file parsed here."""

from sc_harness import in_blender


def _ours(kind, name):
    """What a placement may add (the decal object, its mesh, material and image; our mesh properties)."""
    return (
        (kind in ("object", "mesh") and ".SurfaceCoords." in name)
        or (kind == "material" and name.startswith("SurfaceDecal ") and name != "SurfaceDecal 0 (Grid)")
        or (kind == "image" and name == "SurfaceDecal Grid")
        or (kind == "prop" and name.startswith("surface_coords"))
    )


def _user_grid():
    """A 20 x 20 grid with the user's material, UV map (active), attribute and a look-alike of our names."""
    import bpy
    import numpy as np
    import sc_blender as B

    ob = B.grid(20, 20)
    me = ob.data
    mat = bpy.data.materials.new("Paint")
    mat.use_nodes = True
    mat.diffuse_color = (0.2, 0.4, 0.6, 1.0)
    me.materials.append(mat)
    me.uv_layers.new(name="UVMap")
    me.uv_layers.new(name="Paint UV")
    me.uv_layers.active = me.uv_layers["Paint UV"]
    w = me.attributes.new("weight", "FLOAT", "POINT")
    w.data.foreach_set("value", np.linspace(0, 1, len(me.vertices)).astype(np.float32))
    # the user's things with the names ours would take: never reused, renamed or removed
    look = bpy.data.objects.new(
        "Grid.SurfaceCoords.mesh_decal", bpy.data.meshes.new("Grid.SurfaceCoords.mesh_decal")
    )
    bpy.context.scene.collection.objects.link(look)
    bpy.data.materials.new("SurfaceDecal 0 (Grid)").use_fake_user = True
    B.activate(ob)
    return ob


def _decal_object(ob, k=0):
    import bpy

    got = [
        o
        for o in bpy.data.objects
        if o.get("surface_coords_helper") == "mesh_decal"
        and o.get("surface_coords_owner") == ob
        and int(o.get("surface_coords_decal_id", -1)) == k
    ]
    assert len(got) == 1, f"expected one mesh decal {k} of {ob.name}, found {[o.name for o in got]}"
    return got[0]


def _decal_arrays(d):
    """(world positions (N, 3), source vertex (N,), inside (N,), per-loop vertex (L,), per-loop UV (L, 2))."""
    import numpy as np
    import sc_blender as B

    me = d.data
    src = B.attr(d, "surface_coord_vertex")[0].ravel().astype(np.int64)
    inside = B.attr(d, "surface_coord_decal_inside")[0].ravel().astype(bool)
    lv = np.empty(len(me.loops), np.int32)
    me.loops.foreach_get("vertex_index", lv)
    uv = np.empty(len(me.loops) * 2, np.float32)
    me.uv_layers["SurfaceDecal"].uv.foreach_get("vector", uv)
    return B.positions(d, True), src, inside, lv, uv.reshape(-1, 2)


@in_blender
def test_place_decal_makes_a_child_mesh_decal_with_the_decal_uvs_and_leaves_the_users_data_bit_for_bit():
    import bpy
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    core = B.ext("core")
    ob = _user_grid()
    ob.location = (0.3, -0.2, 0.5)
    bpy.context.view_layer.update()
    V, F = B.positions(ob, True), B.triangles(ob)
    c = B.nearest_vertex(ob, (0.3, -0.2, 0.5))
    before = U.user_data(ignore=_ours, internal=False)
    assert bpy.ops.mesh.surface_coords_place_decal(
        use_cursor=False, location=tuple(V[c]), width=0.8, height=0.8, rotation=0.0
    ) == {"FINISHED"}
    U.assert_same(before, U.user_data(ignore=_ours, internal=False))
    me = ob.data
    assert not any(n.startswith(("SurfaceDecal", "surface_coord_decal")) for n in me.attributes.keys())
    d = _decal_object(ob)
    # follows the target: parented with the identity parent inverse, the target's own world matrix
    assert d.parent == ob
    np.testing.assert_allclose(np.array(d.matrix_parent_inverse), np.eye(4), atol=0)
    np.testing.assert_allclose(np.array(d.matrix_world), np.array(ob.matrix_world), atol=1e-6)
    # the faces: every target face whose vertices all have coordinates (inside and two outer rings)
    st = me["surface_coords_placement"].to_dict()
    pts = [core.SurfacePoint(int(p[0]), p[1:]) for p in st["corners"]]
    res = core.surface_coordinates(V, F, pts, outer_ring=2)
    v, w, _ = res.with_ring()
    want_uv = dict(zip(v.tolist(), core.decal_uv(w)))
    has = np.zeros(len(V), bool)
    has[v] = True
    whole = [p for p in me.polygons if has[list(p.vertices)].all()]
    X, src, inside, lv, uv = _decal_arrays(d)
    assert len(d.data.polygons) == len(whole) > 40
    assert set(src.tolist()) == {i for p in whole for i in p.vertices}
    # the decal's UVs are the coordinates' decal UVs; the centre vertex is (0.5, 0.5) by symmetry
    for k in range(len(lv)):
        np.testing.assert_allclose(uv[k], want_uv[int(src[lv[k]])], atol=1e-5)
    at_c = np.flatnonzero(src[lv] == c)
    assert len(at_c) and np.allclose(uv[at_c], 0.5, atol=1e-5)
    # its inside mask is the coordinates' inside
    assert set(src[inside].tolist()) == set(res.vertices.tolist())
    # lifted along the grid's normal (+Z) by 2% of the grid spacing, the same everywhere
    spacing = np.min(np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1))
    lift = X - V[src]
    np.testing.assert_allclose(lift[:, :2], 0, atol=1e-6)
    assert np.allclose(lift[:, 2], lift[0, 2], atol=1e-6) and 0.01 * spacing < lift[0, 2] < 0.05 * spacing
    # its own material: the grid image through its UV map, blended, casting no shadow
    mat = d.data.materials[0]
    assert mat is not None and mat.name != "SurfaceDecal 0 (Grid)"
    tex = [n for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage"]
    assert len(tex) == 1 and tex[0].image == bpy.data.images["SurfaceDecal Grid"]
    assert d.visible_shadow is False
    # the object moves: the decal goes with it
    ob.location = (1.0, 2.0, 3.0)
    ob.rotation_euler = (0.3, 0.2, 0.1)
    bpy.context.view_layer.update()
    np.testing.assert_allclose(np.array(d.matrix_world), np.array(ob.matrix_world), atol=1e-6)


@in_blender
def test_remove_decal_and_clear_take_the_mesh_decal_away_and_never_the_users_look_alikes():
    import bpy
    import sc_userdata as U

    ob = _user_grid()
    before = U.user_data(internal=False)
    for _ in range(2):
        assert bpy.ops.mesh.surface_coords_place_decal(
            use_cursor=False, location=(0.1, 0.0, 0.0), width=0.6, height=0.4
        ) == {"FINISHED"}
    d0, _ = _decal_object(ob, 0), _decal_object(ob, 1)
    kept = (d0.name, d0.data.name, d0.data.materials[0].name)
    assert bpy.ops.mesh.surface_coords_remove_decal(decal=1) == {"FINISHED"}
    assert _decal_object(ob, 0).name == kept[0]
    assert not [o for o in bpy.data.objects if o.get("surface_coords_decal_id") == 1]
    # re-placed as a material layer, decal 0 leaves its mesh decal; back as a mesh decal, the layers go
    assert bpy.ops.mesh.surface_coords_place_decal(
        use_cursor=False, location=(0.1, 0.0, 0.0), width=0.6, height=0.4, decal=0, output="MATERIAL"
    ) == {"FINISHED"}
    assert not [o for o in bpy.data.objects if o.get("surface_coords_helper") == "mesh_decal"]
    assert "SurfaceDecal" in ob.data.uv_layers
    assert bpy.ops.mesh.surface_coords_place_decal(
        use_cursor=False, location=(0.1, 0.0, 0.0), width=0.6, height=0.4, decal=0
    ) == {"FINISHED"}
    assert "SurfaceDecal" not in ob.data.uv_layers and ob.data.uv_layers.active.name == "Paint UV"
    assert _decal_object(ob, 0)
    assert bpy.ops.mesh.surface_coords_clear() == {"FINISHED"}
    assert not [o for o in bpy.data.objects if o.get("surface_coords_helper") == "mesh_decal"]
    U.assert_same(before, U.user_data(internal=False))


def _glb(path):
    """(the JSON chunk, the binary chunk) of a .glb file."""
    import json
    import struct

    with open(path, "rb") as fh:
        data = fh.read()
    magic, _version, _length = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF"
    n, kind = struct.unpack_from("<I4s", data, 12)
    assert kind == b"JSON"
    m, kind2 = struct.unpack_from("<I4s", data, 20 + n)
    assert kind2 == b"BIN\x00"
    return json.loads(data[20 : 20 + n]), data[28 + n : 28 + n + m]


def _accessor(g, binary, i):
    """Accessor ``i`` of a glTF file as a float32 array (count, components)."""
    import numpy as np

    acc = g["accessors"][i]
    assert acc["componentType"] == 5126  # FLOAT
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[acc["type"]]
    view = g["bufferViews"][acc["bufferView"]]
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    stride = view.get("byteStride", 4 * width)
    rows = [np.frombuffer(binary, np.float32, width, start + r * stride) for r in range(acc["count"])]
    return np.array(rows)


@in_blender
def test_gltf_export_holds_the_mesh_decal_with_its_uvs_and_the_decal_image():
    import os
    import tempfile

    import bpy
    import numpy as np
    import sc_blender as B

    ob = B.uv_sphere(48, 24)
    ob.data.materials.append(bpy.data.materials.new("Paint"))
    img = bpy.data.images.new("Logo", 64, 64, alpha=True)
    img.pixels.foreach_set(np.tile([0.9, 0.2, 0.1, 1.0], 64 * 64).astype(np.float32))
    bpy.context.scene.cursor.location = (0.2, -1.0, 0.25)
    assert bpy.ops.mesh.surface_coords_place_decal(image_name="Logo", width=0.9, height=0.6) == {"FINISHED"}
    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    d = _decal_object(ob)
    _, _, _, _, uv = _decal_arrays(d)
    path = os.path.join(tempfile.mkdtemp(), "decal.glb")
    assert bpy.ops.export_scene.gltf(filepath=path, export_format="GLB") == {"FINISHED"}
    g, binary = _glb(path)
    node = next(n for n in g["nodes"] if n.get("name") == d.name)
    prim = g["meshes"][node["mesh"]]["primitives"][0]
    got = _accessor(g, binary, prim["attributes"]["TEXCOORD_0"])
    # glTF's V runs down the image: v' = 1 - v; the exporter splits vertices, so compare the ranges
    want = np.c_[uv[:, 0], 1 - uv[:, 1]]
    np.testing.assert_allclose(got.min(0), want.min(0), atol=1e-5)
    np.testing.assert_allclose(got.max(0), want.max(0), atol=1e-5)
    assert (got.min(0) < 0.05).all() and (got.max(0) > 0.95).all()  # the decal's unit square is inside
    assert len(got) >= len(d.data.vertices)
    mat = g["materials"][prim["material"]]
    tex = g["textures"][mat["pbrMetallicRoughness"]["baseColorTexture"]["index"]]
    assert g["images"][tex["source"]]["name"] == "Logo"
    assert mat.get("alphaMode") == "BLEND"
    # the target goes out as it was: its own material, no decal UVs
    tnode = next(n for n in g["nodes"] if n.get("name") == ob.name)
    tprim = g["meshes"][tnode["mesh"]]["primitives"][0]
    assert g["materials"][tprim["material"]]["name"] == "Paint"
    assert "TEXCOORD_1" not in tprim["attributes"]


@in_blender
def test_update_decals_cuts_a_mesh_decal_again_after_the_mesh_was_edited_or_its_object_deleted():
    import bpy
    import numpy as np
    import sc_blender as B

    ob = _user_grid()
    assert bpy.ops.mesh.surface_coords_place_decal(
        use_cursor=False, location=(0.1, 0.0, 0.0), width=0.6, height=0.4
    ) == {"FINISHED"}
    n_faces = len(_decal_object(ob).data.polygons)
    lift = _decal_object(ob).data["surface_coords_offset"]
    # moved, the object carries the decal along: nothing to cut again
    ob.location = (1.0, 2.0, 0.0)
    bpy.context.view_layer.update()
    before = B.positions(_decal_object(ob), True)
    assert bpy.ops.object.surface_coords_update_decals() == {"FINISHED"}
    np.testing.assert_allclose(B.positions(_decal_object(ob), True), before, atol=1e-6)
    # the mesh edited (every vertex 0.05 up): cut again on the new faces, where it was on the object
    co = B.positions(ob)
    co[:, 2] += 0.05
    ob.data.vertices.foreach_set("co", co.astype(np.float32).ravel())
    ob.data.update()
    bpy.context.view_layer.update()
    assert bpy.ops.object.surface_coords_update_decals() == {"FINISHED"}
    d = _decal_object(ob)
    X, src, _, _, _ = _decal_arrays(d)
    V = B.positions(ob, True)
    np.testing.assert_allclose(X - V[src], np.tile([0.0, 0.0, lift], (len(src), 1)), atol=1e-6)
    assert len(d.data.polygons) == n_faces
    st = ob.data["surface_coords_placement"].to_dict()
    np.testing.assert_allclose(st["center_xyz"], [1.1, 2.0, 0.05], atol=1e-6)
    # its object deleted by the user: made again
    bpy.data.objects.remove(d, do_unlink=True)
    assert bpy.ops.object.surface_coords_update_decals() == {"FINISHED"}
    assert len(_decal_object(ob).data.polygons) == n_faces


@in_blender
def test_with_a_subdivision_modifier_the_mesh_decal_is_cut_from_the_mesh_and_lies_on_the_smooth_surface():
    import bpy
    import numpy as np
    import sc_blender as B
    from mathutils.bvhtree import BVHTree

    ob = B.uv_sphere(32, 16)
    sub = ob.modifiers.new("Subdivision", "SUBSURF")
    sub.levels = 2
    bpy.context.view_layer.update()
    bpy.context.scene.cursor.location = (0.2, -1.0, 0.25)
    # the layered material needs the shown faces to be the mesh's: refused, saying what to do
    B.expect_error(
        lambda: bpy.ops.mesh.surface_coords_place_decal(output="MATERIAL", width=0.6, height=0.4),
        "apply or turn off the modifiers",
    )
    assert bpy.ops.mesh.surface_coords_place_decal(width=0.6, height=0.4) == {"FINISHED"}
    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    d = _decal_object(ob)
    assert [m.type for m in d.modifiers] == ["SUBSURF", "SHRINKWRAP"] and d.modifiers[1].target == ob
    lift = d.data["surface_coords_offset"]
    deps = bpy.context.evaluated_depsgraph_get()
    surface = BVHTree.FromObject(ob, deps)  # the smooth surface the viewport shows (local = world here)
    ev = d.evaluated_get(deps).to_mesh()
    X = np.array([v.co[:] for v in ev.vertices])
    d.evaluated_get(deps).to_mesh_clear()
    assert len(X) > 4 * len(d.data.vertices)  # bent with the surface, not flat across its faces
    gaps = np.array([(surface.find_nearest(x)[0] - __import__("mathutils").Vector(x)).length for x in X])
    np.testing.assert_allclose(gaps, lift, atol=0.2 * lift)
    # its own vertices (the mesh's, lifted) stand off the smooth surface far more than that
    own = np.array([(surface.find_nearest(v.co)[0] - v.co).length for v in d.data.vertices])
    assert np.abs(own - lift).max() > 2 * lift, (np.abs(own - lift).max(), lift)
