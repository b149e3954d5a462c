"""Bake Decals to glTF and back: two decals of known images on a UV sphere and on Spot (a shared scan
mesh without a UV map: Smart UV Project), as material layers, as mesh decals (Place Decal's default) or
one of each, baked, exported with Blender's glTF exporter, read back by a reader of our own (sc_gltf:
JSON, accessors, PNG through zlib) and sampled at the glTF texture coordinates of vertices whose decal
UV is known. The reference is the decal image's own texels at the decal UVs the target's layers or the
mesh decal object hold (read here, per target vertex), and the user's base colour, encoded to sRGB
here; vertices are matched by position, not by index."""

from sc_harness import in_blender

# decal images: four flat quadrants (u < 0.5 / >= 0.5, v < 0.5 / >= 0.5), stored 8-bit sRGB values
QUADS = (
    ((0.85, 0.20, 0.15), (0.15, 0.60, 0.90), (0.95, 0.85, 0.25), (0.35, 0.30, 0.40)),
    ((0.10, 0.75, 0.35), (0.70, 0.25, 0.80), (0.30, 0.30, 0.90), (0.90, 0.55, 0.55)),
)
BASE_LINEAR = (0.2, 0.45, 0.1)  # the user's Principled Base Color (scene linear)
TOL = 2.0 / 255.0


def _srgb(c):
    import numpy as np

    c = np.clip(np.asarray(c, float), 0, 1)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


def _quad_image(name, colors, size=64):
    import bpy
    import numpy as np

    img = bpy.data.images.new(name, size, size, alpha=True)
    px = np.ones((size, size, 4))
    h = size // 2
    for k, c in enumerate(colors):  # Blender's row 0 is v = 0
        rows = slice(0, h) if k < 2 else slice(h, size)
        cols = slice(0, h) if k % 2 == 0 else slice(h, size)
        px[rows, cols, :3] = c
    img.pixels.foreach_set(px.astype(np.float32).ravel())
    img.pack()
    return img


def _user_material(ob):
    import bpy

    mat = bpy.data.materials.new("Paint")
    if mat.node_tree is None:
        mat.use_nodes = True
    bsdf = next(n for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled")
    bsdf.inputs["Base Color"].default_value = BASE_LINEAR + (1.0,)
    ob.data.materials.append(mat)
    return mat


def expected_decal(uv, k):
    """Stored 8-bit value of decal image ``k`` at decal UVs ``uv`` (N, 2), and whether each is at least
    ``0.12`` away from the image's border and its quadrant borders (where a texel mixes two)."""
    import numpy as np

    cols = np.round(np.array(QUADS[k]) * 255) / 255
    q = (uv[:, 1] >= 0.5).astype(int) * 2 + (uv[:, 0] >= 0.5).astype(int)
    away = (
        (uv.min(1) > 0.12)
        & (uv.max(1) < 0.88)
        & (np.abs(uv[:, 0] - 0.5) > 0.1)
        & (np.abs(uv[:, 1] - 0.5) > 0.1)
    )
    return cols[q], away


def place_two_decals(ob, spots, size, outputs=("MATERIAL", "MATERIAL")):
    import bpy
    import sc_blender as B

    imgs = [_quad_image(f"Quads{k}", QUADS[k]) for k in range(2)]
    B.activate(ob)
    for k, p in enumerate(spots):
        got = bpy.ops.mesh.surface_coords_place_decal(
            output=outputs[k], use_cursor=False, location=p, width=size, height=size, image_name=imgs[k].name
        )
        assert got == {"FINISHED"}
    return imgs


def mesh_decal_object(ob, k):
    import bpy

    return next(
        o
        for o in bpy.data.objects
        if o.get("surface_coords_helper") == "mesh_decal"
        and o.get("surface_coords_owner") == ob
        and o.get("surface_coords_decal_id") == k
    )


def decal_layers(ob, k, output):
    """(decal UV (M, 2), inside (M,) bool, has a decal UV (M,) bool) of decal ``k`` per vertex of ``ob``:
    from the object's own layers (a material decal) or from its mesh decal object, whose vertices name
    their vertex of ``ob`` (``surface_coord_vertex``) and whose corners hold the decal UVs."""
    import numpy as np
    import sc_blender as B

    M = len(ob.data.vertices)
    if output == "MATERIAL":
        uv_name, mask, has = B.ext("addon.names").decal_layers(k)
        return (
            B.uv_by_vertex(ob, uv_name),
            B.attr(ob, mask)[0].ravel().astype(bool),
            B.attr(ob, has)[0].ravel().astype(bool),
        )
    d = mesh_decal_object(ob, k)
    src = B.attr(d, "surface_coord_vertex")[0].ravel().astype(np.int64)
    uv, inside, has = np.full((M, 2), np.nan), np.zeros(M, bool), np.zeros(M, bool)
    uv[src] = B.uv_by_vertex(d, "SurfaceDecal")
    inside[src] = B.attr(d, "surface_coord_decal_inside")[0].ravel().astype(bool)
    has[src] = True
    return uv, inside, has


# barycentric sample points per triangle: the centroid and six points towards the corners and edges
BARY = (
    (1 / 3, 1 / 3, 1 / 3),
    (0.6, 0.2, 0.2),
    (0.2, 0.6, 0.2),
    (0.2, 0.2, 0.6),
    (0.45, 0.45, 0.1),
    (0.1, 0.45, 0.45),
    (0.45, 0.1, 0.45),
)


def check_glb(path, ob, size, layers):
    """Read the .glb at ``path`` back and compare its base-colour texture with the decal images and the
    base colour, at surface points of every glTF triangle (their glTF UVs and their decal UVs are the
    same barycentric mix of the triangle's corners: both are linear on a triangle). ``layers``: each
    decal's (UV, inside, has UV) per vertex (:func:`decal_layers`)."""
    import numpy as np
    import sc_blender as B
    import sc_gltf

    glb = sc_gltf.Glb(path)
    assert len(glb.json["meshes"]) == 1, "the export holds more than the baked object"
    V = B.positions(ob)
    decal_uv, inside = [lay[0] for lay in layers], [lay[1] for lay in layers]
    has_uv = layers[0][2] | layers[1][2]
    centres = [V[inside[k]].mean(0) for k in range(2)]
    W = np.array(BARY)
    decal_err, out_err = [[], []], []
    for prim in glb.json["meshes"][0]["primitives"]:
        mat = glb.json["materials"][prim["material"]]
        tex_ref = mat["pbrMetallicRoughness"]["baseColorTexture"]
        tex = glb.json["textures"][tex_ref["index"]]
        mime, image = glb.image(tex["source"])
        assert mime == "image/png", mime
        P = glb.accessor(prim["attributes"]["POSITION"])
        T = glb.accessor(prim["attributes"][f"TEXCOORD_{tex_ref.get('texCoord', 0)}"])
        tri = glb.accessor(prim["indices"]).astype(np.int64).reshape(-1, 3)
        blender = np.column_stack([P[:, 0], -P[:, 2], P[:, 1]])  # glTF is Y up
        vid = np.empty(len(P), np.int64)
        for s in range(0, len(P), 512):
            d = ((blender[s : s + 512, None, :] - V[None, :, :]) ** 2).sum(-1)
            vid[s : s + 512] = d.argmin(1)
            assert np.sqrt(d.min(1)).max() < 1e-4, "a glTF vertex is not a vertex of the mesh"
        corner = vid[tri]  # (F, 3) Blender vertices of each glTF triangle
        uv_gl = np.einsum("sk,fkd->fsd", W, T[tri]).reshape(-1, 2)
        got = sc_gltf.sample(image, uv_gl)[:, :3].reshape(len(tri), len(W), 3)
        for k in range(2):
            whole = inside[k][corner].all(1)
            if k == 0:
                whole &= ~inside[1][corner].any(1)  # decal 1 lies over decal 0 where they overlap
            duv = np.einsum("sk,fkd->fsd", W, decal_uv[k][corner[whole]]).reshape(-1, 2)
            want, away = expected_decal(duv, k)
            g = got[whole].reshape(-1, 3)
            decal_err[k].append(np.abs(g[away] - want[away]))
        far = ~has_uv[corner].any(1)
        for c in centres:
            far &= (np.linalg.norm(V[corner] - c, axis=2) > 1.2 * size).all(1)
        out_err.append(np.abs(got[far].reshape(-1, 3) - _srgb(BASE_LINEAR)))
    for k in range(2):
        e = np.concatenate(decal_err[k])
        assert len(e) >= 30, f"too few points well inside decal {k} to check ({len(e)})"
        mae = float(e.mean())
        assert mae <= TOL, (
            f"decal {k}: baked texture against the decal image's texels MAE {mae * 255:.2f}/255"
        )
    e = np.concatenate(out_err)
    assert len(e) >= 30
    mae = float(e.mean())
    assert mae <= TOL, f"outside the decals: MAE {mae * 255:.2f}/255 against the user's base colour"
    return glb


def round_trip(tmp, ob, spots, size, resolution=256, outputs=("MATERIAL", "MATERIAL")):
    import os

    import bpy
    import numpy as np
    import sc_blender as B

    _user_material(ob)
    place_two_decals(ob, spots, size, outputs)
    layers = [decal_layers(ob, k, outputs[k]) for k in range(2)]
    B.activate(ob)
    got = bpy.ops.object.surface_coords_bake_decals(
        resolution=resolution, samples=2, margin=4, replace_material=True
    )
    assert got == {"FINISHED"}
    baked = bpy.data.images[f"{ob.name} SurfaceBake"]
    assert tuple(baked.size) == (resolution, resolution)
    assert baked.colorspace_settings.name == "sRGB"
    path = os.path.join(tmp, f"{ob.name}.glb")
    B.activate(ob)
    assert bpy.ops.export_scene.gltf(filepath=path, export_format="GLB", use_selection=True) == {"FINISHED"}
    check_glb(path, ob, size, layers)
    # Blender's importer finds the baked texture on the mesh again, with the same texels
    before = set(bpy.data.objects)
    assert bpy.ops.import_scene.gltf(filepath=path) == {"FINISHED"}
    new = [o for o in bpy.data.objects if o not in before and o.type == "MESH"]
    assert len(new) == 1
    mat = new[0].material_slots[0].material
    bsdf = next(n for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled")
    link = bsdf.inputs["Base Color"].links[0]
    node = link.from_node
    while node.bl_idname != "ShaderNodeTexImage":  # the importer may put a node between
        node = node.inputs[0].links[0].from_node
    img = node.image
    assert tuple(img.size) == (resolution, resolution) and img.colorspace_settings.name == "sRGB"
    a = np.empty(resolution * resolution * 4, np.float32)
    b = np.empty_like(a)
    img.pixels.foreach_get(a)
    baked.pixels.foreach_get(b)
    assert np.abs(a - b).max() <= 1.5 / 255, "the re-imported texture differs from the bake"
    assert len(new[0].data.uv_layers) >= 1


@in_blender
def test_baked_decals_survive_a_gltf_round_trip_on_a_uv_sphere():
    import tempfile

    import sc_blender as B

    ob = B.uv_sphere(48, 24)
    with tempfile.TemporaryDirectory() as tmp:
        round_trip(tmp, ob, [(0.0, 0.0, 1.2), (0.6, -0.8, 0.2)], 0.7)


@in_blender
def test_baked_decals_survive_a_gltf_round_trip_on_spot_with_a_new_uv_map():
    import tempfile

    import sc_blender as B

    ob = B.shared_mesh("spot.obj")
    assert len(ob.data.uv_layers) == 0
    spots = [(0.55, 0.1, 0.25), (0.0, 0.75, 0.25)]  # the flank and the back
    with tempfile.TemporaryDirectory() as tmp:
        round_trip(tmp, ob, spots, 0.2)
    assert "SurfaceBake" in ob.data.uv_layers


@in_blender
def test_baked_mesh_decals_survive_a_gltf_round_trip_in_their_stacking_order():
    import tempfile

    import sc_blender as B

    ob = B.uv_sphere(48, 24)
    # the second decal overlaps the first: where they overlap, the later one shows
    with tempfile.TemporaryDirectory() as tmp:
        round_trip(tmp, ob, [(0.0, 0.0, 1.2), (0.3, 0.0, 1.15)], 0.7, outputs=("MESH", "MESH"))
    for k in range(2):
        d = mesh_decal_object(ob, k)
        assert d.hide_get() and d.hide_render, "a baked mesh decal still shows over its own bake"


@in_blender
def test_a_mesh_decal_over_a_material_decal_survives_a_gltf_round_trip():
    import tempfile

    import sc_blender as B

    ob = B.uv_sphere(48, 24)
    with tempfile.TemporaryDirectory() as tmp:
        round_trip(tmp, ob, [(0.0, 0.0, 1.2), (0.3, 0.0, 1.15)], 0.7, outputs=("MATERIAL", "MESH"))
