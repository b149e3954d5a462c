# SPDX-License-Identifier: GPL-3.0-or-later
"""Mesh decals: a child object holding the faces under a placed decal, with its own UVs and material.

The user's mesh, materials and slots are never touched: the decal is a separate object parented to the
target (identity parent inverse, identity local matrix, so it follows the target's transform) whose mesh
is a copy of the target's faces whose every vertex carries decal UVs (the polygon's inside and the ring
just outside it, as ``decal_edge`` computes them), lifted along the vertex normals by a small fraction
of the mean edge so that it does not z-fight with the surface. Its material shows the image with alpha:
the image's own alpha, times the polygon clip for a regular n-gon; a rectangle is the unit square of the
UVs, so the image's clip extension cuts the outline there (what glTF exporters understand).

Each decal object is tagged (``surface_coords_helper`` = ``mesh_decal``, its owner and decal number):
it is found by its tags, never by name, so a user's object, mesh or material that has one of our names is
never reused or removed.
"""

import bpy
import numpy as np

from .. import meshdata, names, ownership
from ..errors import UserError
from . import materials, nodes, scene_objects

KIND = "mesh_decal"
#: the lift along the normals, as a fraction of the mean edge length of the decal's faces
OFFSET_FRACTION = 0.02
UV_NAME = names.DECAL_UV
SOURCE_VERTEX_ATTR = "surface_coord_vertex"  # INT, POINT on the decal mesh: the target's vertex
INSIDE_ATTR = names.DECAL_MASK_ATTR  # BOOLEAN, POINT on the decal mesh: inside the placed decal
NO_WHOLE_FACE = "The decal covers no whole face: subdivide or make it larger; nothing was written"


def mesh_checksum(me) -> str:
    """Checksum of a mesh's own vertex positions and face corners (an edit changes it; moving the
    object, its modifiers and shape keys do not): when a mesh decal is cut again."""
    return meshdata.checksum(meshdata.positions(me), meshdata.loop_vertices(me))


def find(owner, k):
    """The mesh decal object of ``owner``'s decal ``k`` (found by its tags), or None."""
    for o in scene_objects.find_helpers(owner, KIND):
        if int(o.get(names.DECAL_ID_PROP, -1)) == int(k):
            return o
    return None


def faces_under(loop_start, loop_total, loop_verts, has_uv):
    """Indices of the faces whose every vertex carries decal UVs. ``loop_start``, ``loop_total`` (P,)
    per face; ``loop_verts`` (L,) vertex of each face corner; ``has_uv`` (M,) bool per vertex."""
    if len(loop_start) == 0:
        return np.zeros(0, np.int64)
    ok = np.asarray(has_uv, bool)[loop_verts].astype(np.int64)
    bad = np.add.reduceat(1 - ok, loop_start)
    return np.flatnonzero((bad == 0) & (np.asarray(loop_total) > 0))


def vertex_normals(V, F):
    """Area-weighted unit vertex normals (M, 3) of the triangles ``F`` (T, 3) over ``V`` (M, 3)."""
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    out = np.zeros_like(V)
    for j in range(3):
        np.add.at(out, F[:, j], n)
    length = np.linalg.norm(out, axis=1, keepdims=True)
    return out / np.where(length > 0, length, 1.0)


def face_smooth(me):
    """(P,) bool: whether each face is shaded smooth, from the "sharp_face" attribute in one bulk copy
    (no such attribute: every face is smooth, as Blender reads it), else per face."""
    P = len(me.polygons)
    sharp = me.attributes.get("sharp_face")
    smooth = np.ones(P, bool)
    if sharp is None:
        return smooth
    if sharp.domain == "FACE" and sharp.data_type == "BOOLEAN" and len(sharp.data) == P:
        sharp.data.foreach_get("value", smooth)
        smooth = ~smooth
    else:
        me.polygons.foreach_get("use_smooth", smooth)
    return smooth


def read_faces(me):
    """The mesh's faces as arrays: (loop start (P,), loop total (P,), vertex of each corner (L,), smooth
    (P,) bool)."""
    P = len(me.polygons)
    start = np.empty(P, np.int32)
    me.polygons.foreach_get("loop_start", start)
    lv = meshdata.loop_vertices(me)
    return start.astype(np.int64), face_sizes(start, len(lv)), lv.astype(np.int64), face_smooth(me)


def face_sizes(start, n_loops):
    """(P,) int64 each face's corner count from the faces' first corners ``start`` (P,): a face's
    corners follow each other, faces in order, so its size is the gap to the next start."""
    return np.diff(np.append(np.asarray(start, np.int64), n_loops))


def decal_geometry(geom, me, uv, has_uv, inside):
    """The decal mesh in the target's local space, as arrays: (vertices (N, 3), per-corner vertex
    (L,), face sizes (P,), per-corner UV (L, 2), source vertex (N,), inside (N,) bool, smooth (P,),
    offset (world units)). ``uv`` (M, 2), ``has_uv`` and ``inside`` (M,) per target vertex. The faces'
    first corners are kept with ``geom`` (read once while its mesh does not change)."""
    m = np.array(geom.obj.matrix_world, dtype=np.float64)
    data = decal_arrays(
        geom.vertices, geom.triangles, m, (geom.face_starts, geom.corner_verts), uv, has_uv, inside
    )
    return None if data is None else shaded(data, face_smooth(me))


def shaded(data, smooth):
    """:func:`decal_arrays`' ``data`` with its faces' indices replaced by their shading: ``smooth`` (P,)
    bool per face of the target (read when the decal is written)."""
    return (*data[:6], np.asarray(smooth, bool)[data[6]], data[7])


def decal_arrays(W, T, matrix, faces, uv, has_uv, inside):
    """:func:`decal_geometry` from arrays only (no Blender data: a background job computes it), with
    the decal's faces' indices (P,) into the target in place of their shading. ``W`` (M, 3) world
    positions, ``T`` (T, 3) triangles, ``matrix`` (4, 4) the target's world matrix, ``faces``: (first
    corner (P,), vertex of each corner (L,)) of the target's faces. None when no face is whole."""
    start, lv = np.asarray(faces[0], np.int64), np.asarray(faces[1], np.int64)
    total = face_sizes(start, len(lv))
    faces = faces_under(start, total, lv, has_uv)
    if len(faces) == 0:
        return None
    loops = np.concatenate([np.arange(start[f], start[f] + total[f]) for f in faces])
    corner_v = lv[loops]
    used, local_idx = np.unique(corner_v, return_inverse=True)
    # each face corner's successor in its face: the edges whose mean length sets the lift
    sizes = total[faces]
    first = np.repeat(np.cumsum(sizes) - sizes, sizes)
    nxt = np.arange(len(loops)) + 1
    ends = np.cumsum(sizes) - 1
    nxt[ends] = first[ends]
    mean_edge = float(np.linalg.norm(W[corner_v] - W[corner_v[nxt]], axis=1).mean())
    offset = OFFSET_FRACTION * mean_edge
    # the triangles around the decal's vertices are all their normals are made of
    near = np.zeros(len(W), bool)
    near[used] = True
    lifted = W[used] + offset * vertex_normals(W, T[near[T].any(1)])[used]
    m = np.asarray(matrix, np.float64)
    local = (lifted - m[:3, 3]) @ np.linalg.inv(m[:3, :3]).T
    return (
        local,
        local_idx,
        sizes,
        np.asarray(uv, np.float64)[corner_v],
        used,
        np.asarray(inside, bool)[used],
        faces,
        offset,
    )


def _fill_mesh(dm, data):
    local, corner_v, sizes, corner_uv, used, inside, smooth, _ = data
    dm.clear_geometry()
    dm.vertices.add(len(local))
    _fill(dm, "position", "vector", local.astype(np.float32).ravel(), dm.vertices, "co")
    dm.loops.add(len(corner_v))
    _fill(dm, ".corner_vert", "value", corner_v.astype(np.int32), dm.loops, "vertex_index")
    dm.polygons.add(len(sizes))
    dm.polygons.foreach_set("loop_start", (np.cumsum(sizes) - sizes).astype(np.int32))
    _fill_shading(dm, smooth)
    dm.update(calc_edges=True)
    layer = dm.uv_layers.new(name=UV_NAME, do_init=False)
    layer.uv.foreach_set("vector", corner_uv.astype(np.float32).ravel())
    src = dm.attributes.new(SOURCE_VERTEX_ATTR, "INT", "POINT")
    src.data.foreach_set("value", used.astype(np.int32))
    mask = dm.attributes.new(INSIDE_ATTR, "BOOLEAN", "POINT")
    mask.data.foreach_set("value", inside)
    dm.validate()


def _fill(me, name, key, values, items, prop) -> None:
    """Set the mesh's own array ``name`` to ``values`` in one bulk copy of its attribute (``key``: its
    value's name) where the build has it, else per item (``items``' ``prop``): the same data."""
    a = me.attributes.get(name)
    if a is not None and len(a.data) == len(items):
        a.data.foreach_set(key, values)
    else:
        items.foreach_set(prop, values)


def _fill_shading(me, smooth) -> None:
    """Shade the faces smooth where ``smooth`` (P,) says: the "sharp_face" attribute in one bulk copy
    (none: every face smooth, as Blender reads it), else per face."""
    smooth = np.asarray(smooth, bool)
    sharp = me.attributes.get("sharp_face")
    if sharp is None and smooth.all():
        return
    if sharp is None:
        sharp = me.attributes.new("sharp_face", "BOOLEAN", "FACE")
    if sharp.domain == "FACE" and sharp.data_type == "BOOLEAN" and len(sharp.data) == len(smooth):
        sharp.data.foreach_set("value", ~smooth)
    else:
        me.polygons.foreach_set("use_smooth", smooth)


def build_material(mat, image, sides):
    """Fill ``mat`` (ours) with the decal's nodes: the image through the decal UV map on base colour,
    its alpha (times the clip of the regular polygon of ``sides`` corners, 4: none, the rectangle is
    the unit square) on alpha; blended, no shadows. The UVs carry the decal's flip already."""
    nt = nodes.ensure_node_tree(mat)
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    out.location = (400, 0)
    bsdf = nt.nodes.new("ShaderNodeBsdfPrincipled")
    bsdf.inputs["Roughness"].default_value = 0.6
    uvn, tex = nodes.image_on_uv_map(nt, image, UV_NAME, "Surface Decal")
    tex.extension = "CLIP"  # outside the unit square (the rectangle) the image is transparent
    nt.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    alpha = tex.outputs["Alpha"]
    if int(sides) != 4:
        clip = materials.polygon_clip(nt, uvn.outputs["UV"], sides, 0.0, False, 1.0, (-2400, -500))
        mul = nt.nodes.new("ShaderNodeMath")
        mul.operation = "MULTIPLY"
        mul.location = (-200, -300)
        nt.links.new(alpha, mul.inputs[0])
        nt.links.new(clip, mul.inputs[1])
        alpha = mul.outputs[0]
    nt.links.new(alpha, bsdf.inputs["Alpha"])
    nt.links.new(bsdf.outputs[0], out.inputs["Surface"])
    for n in nt.nodes:
        n.select = False
    tex.select = True
    nt.nodes.active = tex  # Texture Paint and Workbench's Texture colour show the decal image
    if hasattr(mat, "surface_render_method"):
        mat.surface_render_method = "BLENDED"
    if hasattr(mat, "blend_method"):
        try:
            mat.blend_method = "BLEND"
        except TypeError:
            pass
    if hasattr(mat, "shadow_method"):
        mat.shadow_method = "NONE"
    mat.use_backface_culling = False
    mat[materials.DECAL_TAG] = True
    return mat


SUBDIVISION = "SurfaceDecal Subdivision"
SHRINKWRAP = "SurfaceDecal Shrinkwrap"


def follow_modifiers(ob, owner, offset) -> None:
    """Make the decal object ``ob`` follow the surface ``owner``'s modifiers show: a Subdivision as
    fine as the owner's (so that the decal bends with a smoothed surface), then a Shrinkwrap onto the
    owner at ``offset`` above it. None when the owner shows its mesh as it is."""
    for m in [m for m in ob.modifiers if m.name in (SUBDIVISION, SHRINKWRAP)]:
        ob.modifiers.remove(m)
    mods = [m for m in owner.modifiers if m.show_viewport]
    if not mods:
        return
    subs = [m for m in mods if m.type == "SUBSURF"]
    if subs:
        sub = ob.modifiers.new(SUBDIVISION, "SUBSURF")
        sub.levels = max(m.levels for m in subs)
        sub.render_levels = max(m.render_levels for m in subs)
    wrap = ob.modifiers.new(SHRINKWRAP, "SHRINKWRAP")
    wrap.target = owner
    wrap.wrap_method = "NEAREST_SURFACEPOINT"
    wrap.wrap_mode = "ABOVE_SURFACE"
    wrap.offset = offset


def _object_name(owner, k):
    return f"{owner.name}{names.HELPER_SUFFIX}{KIND}" + (f".{k}" if k else "")


def build(context, owner, geom, k, uv, has_uv, inside, image, sides, ready=None):
    """Make or update the mesh decal object of ``owner``'s decal ``k`` (see the module docstring).
    ``geom``: the target's ``meshdata.Geometry`` the coordinates were computed on; ``uv`` (M, 2),
    ``has_uv``, ``inside`` (M,) per target vertex; ``sides``: the decal's corners (4 for a rectangle);
    ``ready``: the decal's :func:`decal_arrays` computed beforehand (``.mesh``), or None.
    Returns (object, notes)."""
    notes = []
    if ready is None or ready.mesh is None:
        data = decal_geometry(geom, owner.data, uv, has_uv, inside)
    else:
        data = shaded(ready.mesh, face_smooth(owner.data))
    if data is None:
        raise UserError(NO_WHOLE_FACE)
    ob = find(owner, k)
    if ob is not None and (ob.type != "MESH" or not ownership.created_by_us(ob.data)):
        ob = None  # a user's mesh in our object: never refilled; the object is made again
    if ob is None:
        dm = bpy.data.meshes.new(_object_name(owner, k))
        ownership.tag_created(dm)
        ob = bpy.data.objects.new(_object_name(owner, k), dm)
        ob[names.HELPER_PROP] = KIND
        ob[names.DECAL_ID_PROP] = int(k)
        colls = owner.users_collection or (context.scene.collection,)
        colls[0].objects.link(ob)
        ob[names.OWNER_PROP] = owner
    mats = list(ob.data.materials)
    _fill_mesh(ob.data, data)
    # follows the target: its world matrix is the target's (the mesh is in the target's local space)
    ob.parent = owner
    ob.matrix_parent_inverse.identity()
    ob.matrix_basis.identity()
    if hasattr(ob, "visible_shadow"):
        ob.visible_shadow = False
    follow_modifiers(ob, owner, float(data[-1]))
    ob.data["surface_coords_offset"] = float(data[-1])
    mat = mats[0] if mats else None
    if mat is None:
        mat = bpy.data.materials.new(f"{names.DECAL_UV} {k} ({owner.name})")
        ownership.tag_created(mat)
        build_material(mat, image, sides)
    elif ownership.created_by_us(mat):
        build_material(mat, image, sides)
    else:
        notes.append(f"the decal's material '{mat.name}' is yours (renamed) and stays as it is")
    if not ob.data.materials:
        ob.data.materials.append(mat)
    return ob, notes


def remove(owner, k=None, keep=(), images=True) -> list:
    """Delete ``owner``'s mesh decal ``k`` (None: all of them) with its mesh, material and generated
    image once nothing else uses them: never one the user renamed, nor an image in ``keep``, nor any
    image with ``images`` False. Returns the removed objects' names."""
    obs = [
        o
        for o in scene_objects.find_helpers(owner, KIND)
        if k is None or int(o.get(names.DECAL_ID_PROP, -1)) == int(k)
    ]
    removed = []
    for ob in obs:
        dm = ob.data
        mats = list(getattr(dm, "materials", []) or [])
        removed.append(ob.name)
        bpy.data.objects.remove(ob, do_unlink=True)
        if dm is not None and dm.users == 0 and ownership.created_by_us(dm):
            bpy.data.meshes.remove(dm)
        for m in mats:
            if m is None or not ownership.created_by_us(m) or m.users:
                continue
            imgs = (
                [n.image for n in m.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage" and n.image]
                if m.node_tree
                else []
            )
            bpy.data.materials.remove(m)
            for img in imgs:
                if images and img not in keep and ownership.created_by_us(img) and img.users == 0:
                    bpy.data.images.remove(img)
    return removed
