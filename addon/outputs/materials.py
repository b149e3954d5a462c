# SPDX-License-Identifier: GPL-3.0-or-later
"""Decal materials: the object's own look with the decal image laid over it inside the polygon only.

The user's materials are never edited: each is copied to "<name> (SurfaceDecal)" with the decal mixed
on top, and the copies are assigned through object-linked material slots (the mesh keeps its own).

The decal's edge is cut per pixel, so that it follows the geodesic sides rather than mesh edges: the
UV map carries the coordinates on the polygon's inside *and* on the ring of vertices just outside it
(``core`` ``outer_ring``), so inside a face that straddles a side the texture coordinates continue
across it, and the material keeps a pixel only where its UV lies in the target polygon (the unit
square, or the regular n-gon, undone from the decal's rotation, flip and scale). A face shows the
decal only where all its vertices carry decal UVs (``surface_coord_decal_uv``).
"""

import math

import bpy

from .. import names, ownership
from . import bake_material, heatmap_material, slots
from .nodes import ensure_node_tree, output_node

DECAL_TAG = "surface_coords_decal"
LAYER_PROP = "surface_coords_layer"  # on a layer's mix node: its UV map, mask and shape
SLOTS_PROP = "surface_coords_slots"  # on the object: each slot's link and object-linked material name
SLOT_MATERIALS_PROP = "surface_coords_slot_materials"  # on the object: {slot: its object-linked material}


CLIP_LABEL = "Surface Decal Clip"


def _math(nt, op, a, b=None, loc=(0, 0), c=None):
    n = nt.nodes.new("ShaderNodeMath")
    n.operation = op
    n.location = loc
    for k, v in enumerate((a, b, c)):
        if v is None:
            continue
        if isinstance(v, (int, float)):
            n.inputs[k].default_value = float(v)
        else:
            nt.links.new(v, n.inputs[k])
    return n.outputs[0]


def polygon_clip(nt, uv, sides, rotation=0.0, flip=False, scale=1.0, loc=(0, 0)):
    """A 0/1 socket: whether the UV ``uv`` (a vector socket) lies in the decal's target polygon, per pixel.

    The target (:func:`core.regular_polygon`: the unit square for 4 sides, else the regular n-gon inscribed
    in it, first side at the bottom) is where ``core.decal_uv`` puts the polygon before its rotation, flip
    and scale; they are undone in polar form about the center (0.5, 0.5): r -> r * scale, angle ->
    angle - rotation, mirrored (pi - angle) with flip. A regular polygon of apothem a whose side 0 faces
    angle -pi/2 holds the point (r, t) iff r cos(wrap(t + pi/2, -pi/n, pi/n)) <= a (a = 0.5 for the
    square, 0.5 cos(pi/n) for the n-gon)."""
    n = int(sides)
    x, y = loc
    sep = nt.nodes.new("ShaderNodeSeparateXYZ")
    sep.location = (x, y)
    sep.label = CLIP_LABEL
    nt.links.new(uv, sep.inputs[0])
    du = _math(nt, "SUBTRACT", sep.outputs[0], 0.5, (x + 180, y + 60))
    dv = _math(nt, "SUBTRACT", sep.outputs[1], 0.5, (x + 180, y - 60))
    r = _math(
        nt,
        "SQRT",
        _math(
            nt,
            "ADD",
            _math(nt, "MULTIPLY", du, du, (x + 360, y + 120)),
            _math(nt, "MULTIPLY", dv, dv, (x + 360, y)),
            (x + 540, y + 60),
        ),
        None,
        (x + 720, y + 60),
    )
    t = _math(
        nt, "SUBTRACT", _math(nt, "ARCTAN2", dv, du, (x + 360, y - 120)), float(rotation), (x + 540, y - 120)
    )
    if flip:
        t = _math(nt, "SUBTRACT", math.pi, t, (x + 720, y - 120))
    psi = _math(
        nt,
        "WRAP",
        _math(nt, "ADD", t, math.pi / 2, (x + 900, y - 120)),
        math.pi / n,
        (x + 1080, y - 120),
        c=-math.pi / n,
    )
    reach = _math(
        nt,
        "MULTIPLY",
        _math(nt, "MULTIPLY", r, float(scale), (x + 900, y + 60)),
        _math(nt, "COSINE", psi, None, (x + 1260, y - 120)),
        (x + 1440, y),
    )
    apothem = 0.5 if n == 4 else 0.5 * math.cos(math.pi / n)
    out = _math(nt, "LESS_THAN", reach, apothem, (x + 1620, y))
    out.node.label = CLIP_LABEL
    return out


def build_decal_material(base, image, name, shape=None, layers=None):
    """A copy of ``base`` (or a plain gray material when None) with the decal laid over it.

    ``shape`` (sides, rotation, flip, scale) of the decal's UVs: the material then clips per pixel at
    the target polygon (:func:`polygon_clip`) and shows the decal only on faces whose vertices all carry
    decal UVs (``surface_coord_decal_uv``); None: masked by the inside attribute per vertex (the edge
    follows the mesh).

    ``layers``: several decals, [(image, UV map, mask attribute, shape), ...] laid on in that order (the
    last on top; each placed decal has its own UV map and masks); None: the one decal above.

    Never replaces a material by name: another object's decal copy of the same material may be called
    so (Blender then numbers the new one).
    """
    if layers is None:
        layers = [(image, names.DECAL_UV, names.INSIDE_ATTR if shape is None else names.DECAL_UV_ATTR, shape)]
    if base is None:
        mat = bpy.data.materials.new(name)
        nt = ensure_node_tree(mat)
    else:
        mat = base.copy()
        mat.name = name
        nt = ensure_node_tree(mat)
    mat[DECAL_TAG] = True
    ownership.tag_created(mat)  # with the name it got: renamed, it is the user's
    mat["surface_coords_base"] = base.name if base is not None else ""
    nodes = nt.nodes
    out = output_node(nt)
    if out is None:
        out = nodes.new("ShaderNodeOutputMaterial")
        out.location = (600, 0)
    surf = out.inputs["Surface"]
    under = surf.links[0].from_socket if surf.is_linked else None
    if under is None:
        bsdf = nodes.new("ShaderNodeBsdfPrincipled")
        bsdf.location = (out.location.x - 700, out.location.y - 300)
        if base is not None:
            bsdf.inputs["Base Color"].default_value = base.diffuse_color
        under = bsdf.outputs[0]
    texs = []
    for i, (img, uv_name, mask_attr, shp) in enumerate(layers):
        under, tex = _decal_layer(
            nt, under, img, uv_name, mask_attr, shp, (out.location.x, out.location.y - 1200 * i)
        )
        texs.append(tex)
    nt.links.new(under, surf)
    for n in nodes:
        n.select = False
    if texs:
        texs[-1].select = True
        nodes.active = texs[-1]  # Workbench's Texture color and Texture Paint show the decal image
    return mat


def _decal_layer(nt, under, image, uv_name, mask_attr, shape, loc):
    """One decal mixed over the shader socket ``under``: (the mix's output socket, its image node)."""
    nodes, links = nt.nodes, nt.links
    x, y = loc
    uv = nodes.new("ShaderNodeUVMap")
    uv.uv_map = uv_name
    uv.location = (x - 1100, y + 300)
    tex = nodes.new("ShaderNodeTexImage")
    tex.image = image
    tex.extension = "CLIP"
    tex.interpolation = "Linear"
    tex.location = (x - 850, y + 300)
    tex.label = "Surface Decal"
    inside = nodes.new("ShaderNodeAttribute")
    inside.attribute_type = "GEOMETRY"
    inside.attribute_name = mask_attr
    inside.location = (x - 850, y - 50)
    mask = nodes.new("ShaderNodeMath")
    mask.operation = "MULTIPLY"
    mask.use_clamp = True
    mask.location = (x - 550, y + 150)
    decal = nodes.new("ShaderNodeBsdfPrincipled")
    decal.location = (x - 550, y + 600)
    decal.inputs["Roughness"].default_value = 0.6
    mix = nodes.new("ShaderNodeMixShader")
    mix.location = (x - 200, y + 100)
    mix.label = "Surface Decal Mix"
    # what the layer shows, read back when the material is rebuilt (Surface Decal's layer has no
    # placement record to rebuild it from)
    sides, rotation, flip, scale = shape if shape is not None else (0, 0.0, False, 1.0)
    mix[LAYER_PROP] = {
        "uv": uv_name,
        "mask": mask_attr,
        "sides": int(sides),
        "rotation": float(rotation),
        "flip": bool(flip),
        "scale": float(scale),
    }
    links.new(uv.outputs["UV"], tex.inputs["Vector"])
    links.new(tex.outputs["Color"], decal.inputs["Base Color"])
    links.new(tex.outputs["Alpha"], mask.inputs[0])
    if shape is None:
        links.new(inside.outputs["Fac"], mask.inputs[1])
    else:
        sides, rotation, flip, scale = shape
        # every vertex of the face carries decal UVs: 1 exactly (0.9999: the interpolation's rounding)
        face = _math(nt, "GREATER_THAN", inside.outputs["Fac"], 0.9999, (x - 700, y - 50))
        clip = polygon_clip(nt, uv.outputs["UV"], sides, rotation, flip, scale, (x - 2900, y - 400))
        links.new(_math(nt, "MULTIPLY", face, clip, (x - 700, y - 200)), mask.inputs[1])
    links.new(mask.outputs[0], mix.inputs["Fac"])
    links.new(under, mix.inputs[1])
    links.new(decal.outputs[0], mix.inputs[2])
    return mix.outputs[0], tex


def shown_layers(obj) -> list:
    """The layers ((image, UV map, mask, shape), see :func:`build_decal_material`) that ``obj``'s decal
    material shows now, bottom first (read from its first decal copy; a copy made before the layers
    were tagged gives none)."""
    mat = next(
        (
            s.material
            for s in obj.material_slots
            if s.link == "OBJECT"
            and s.material is not None
            and s.material.get(DECAL_TAG)
            and s.material.node_tree is not None
        ),
        None,
    )
    if mat is None:
        return []
    nodes = mat.node_tree.nodes
    images = {}
    for n in nodes:
        if n.bl_idname == "ShaderNodeTexImage" and n.image is not None and n.inputs["Vector"].is_linked:
            src = n.inputs["Vector"].links[0].from_node
            if src.bl_idname == "ShaderNodeUVMap":
                images[src.uv_map] = n.image
    layers = []
    out = output_node(mat.node_tree)
    surf = out.inputs["Surface"] if out is not None else None
    node = surf.links[0].from_node if surf is not None and surf.is_linked else None
    while node is not None and node.get(LAYER_PROP) is not None:  # the mix chain, top layer first
        t = node[LAYER_PROP].to_dict()
        img = images.get(t.get("uv"))
        if img is not None:
            shape = (t["sides"], t["rotation"], bool(t["flip"]), t["scale"]) if t.get("sides") else None
            layers.append((img, t["uv"], t["mask"], shape))
        under = node.inputs[1]
        node = under.links[0].from_node if under.is_linked else None
    return layers[::-1]


def has_decal(obj) -> bool:
    """Whether ``obj`` shows one of our decal materials through an object-linked slot."""
    return any(
        s.link == "OBJECT" and s.material is not None and s.material.get(DECAL_TAG)
        for s in obj.material_slots
    )


def apply_decal(obj, image, shape=None, layers=None):
    """Assign decal copies of every material slot of ``obj`` through object-linked slots (``shape``,
    ``layers``: see :func:`build_decal_material`).

    Returns (made materials, notes): notes say what changed beyond our own data (for the report).
    """
    bake_material.remove_baked(obj)  # a new decal goes over the materials the bake stood in for
    heatmap_material.remove(obj)  # the decal goes over the user's look, not over a heat map
    notes = []
    remove_decal(obj, keep={image} if layers is None else {lay[0] for lay in layers}, notes=notes)
    me = obj.data
    if len(obj.material_slots) == 0:
        me.materials.append(None)  # a slot is needed; remove_decal takes it away again
        obj["surface_coords_added_slot"] = True
        others = [o.name for o in bpy.data.objects if o.data == me and o != obj]
        if others:
            notes.append(
                f"{', '.join(repr(o) for o in others[:3])} share the mesh and got an empty "
                "material slot until Clear"
            )
    saved = []
    made = []
    linked = {}
    for i, slot in enumerate(obj.material_slots):
        saved.append([slot.link, slot.material.name if (slot.link == "OBJECT" and slot.material) else ""])
        if slot.link == "OBJECT" and slot.material is not None:
            linked[str(i)] = slot.material  # given back by pointer: the user may rename it meanwhile
        base = slot.material
        slot.link = "OBJECT"
        mat = build_decal_material(
            base, image, (base.name if base else obj.name) + names.DECAL_MATERIAL_SUFFIX, shape, layers
        )
        mat["surface_coords_object"] = obj.name
        slot.material = mat
        made.append(mat)
    obj[SLOTS_PROP] = [f"{link}|{name}" for link, name in saved]
    obj[SLOT_MATERIALS_PROP] = linked
    bases = [m.get("surface_coords_base") for m in made if m.get("surface_coords_base")]
    if bases:
        notes.append(
            f"its slots show decal copies of {', '.join(repr(b) for b in bases[:3])}: edit the "
            "originals after Clear"
        )
    return made, notes


def renamed(mat) -> bool:
    """Whether the user renamed our decal material (one made before the name was recorded: when its
    name lost the decal suffix)."""
    if mat.get(names.CREATED_NAME_PROP) is not None:
        return ownership.renamed_by_user(mat)
    return names.DECAL_MATERIAL_SUFFIX not in mat.name


def remove_decal(obj, keep=(), notes=None):
    """Undo :func:`apply_decal`: slots go back to what they were, our material copies and the generated
    image are deleted once nothing uses them. A decal material the user renamed is theirs: it is kept
    (with a fake user, untagged) and said in ``notes`` (a list, when given). Returns the names of the
    removed materials."""
    ours = slots.give_back(obj, DECAL_TAG, SLOTS_PROP, SLOT_MATERIALS_PROP, "surface_coords_added_slot")
    images = set()
    removed = []
    for m in ours.values():
        if m.node_tree is not None:
            images |= {n.image for n in m.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage" and n.image}
        if renamed(m):
            kept = ownership.release(m)
            if notes is not None:
                notes.append(
                    f"'{kept}' (a decal material you renamed) is yours: kept, no longer in a slot "
                    "(it has a fake user, so it is saved)"
                )
        elif m.users == 0:
            removed.append(m.name)
            bpy.data.materials.remove(m)
    for img in images:
        if img not in keep and ownership.created_by_us(img) and img.users == 0:
            bpy.data.images.remove(img)
    return removed
