# SPDX-License-Identifier: GPL-3.0-or-later
"""Materials of a bake: the temporary emission copies Cycles bakes, and the "(Baked)" result materials.

Cycles bakes Emit, so that lighting cannot leak into the texture: each material the object shows is
copied and its shader turned into the colour it stands for, fed to an Emission shader. A Mix Shader
becomes a colour mix with the same factor (our decal layers keep their per-pixel masks exactly as the
viewport shows them), a BSDF its Base Color (or Color) input, linked or not; a shader whose colour is
not an input (a node group, a volume) gives the material's viewport colour. Three looks:

* ``LOOK``: the object's colour with every decal laid over it;
* ``PREMULT``: the decals alone over black (colour times coverage);
* ``ALPHA``: the decals' coverage as grey (1 inside a decal, 0 outside; layers composite "over");
* ``OPACITY``: a mesh decal material's own alpha as grey (its BSDF's Alpha input).

The result material "<material> (Baked)" is a Principled BSDF whose Base Color is the baked image on
the bake's UV map: what glTF, FBX and game engines read. It goes into object-linked slots; the slots'
state before is kept by pointer and :func:`remove_baked` (Clear, or before a decal or heat map is laid
again) puts it back exactly. The mesh decals a baked material holds are hidden meanwhile (they would
show twice), and shown again with the slots.
"""

import bpy

from .. import names, ownership
from . import nodes

BAKED_TAG = "surface_coords_baked"
BAKED_SUFFIX = " (Baked)"
LAYER_PROP = "surface_coords_layer"  # on a decal layer's mix node (materials.LAYER_PROP)
SLOTS_PROP = "surface_coords_bake_slots"  # on the object: each slot's link before the baked material
SLOT_MATERIALS_PROP = "surface_coords_bake_slot_materials"  # on the object: {slot: object-level material}
ADDED_SLOT_PROP = "surface_coords_bake_added_slot"
HIDDEN_PROP = "surface_coords_bake_hidden"  # on a mesh decal hidden by Replace Material: (hidden, render)
LOOKS = ("LOOK", "PREMULT", "ALPHA", "OPACITY")


def _socket(sockets, name, kind):
    """The socket called ``name`` of type ``kind`` (Mix nodes have one per data type)."""
    return next(s for s in sockets if s.name == name and s.type == kind)


def _rgb(nt, color):
    node = nt.nodes.new("ShaderNodeRGB")
    node.outputs[0].default_value = tuple(color[:3]) + (1.0,)
    return node.outputs[0]


def _mix(nt, fac, a, b, blend="MIX"):
    """A colour mix node: ``fac`` a socket or a number, ``a`` and ``b`` colour sockets."""
    node = nt.nodes.new("ShaderNodeMix")
    node.data_type = "RGBA"
    node.blend_type = blend
    f = _socket(node.inputs, "Factor", "VALUE")
    if isinstance(fac, (int, float)):
        f.default_value = float(fac)
    else:
        nt.links.new(fac, f)
    nt.links.new(a, _socket(node.inputs, "A", "RGBA"))
    nt.links.new(b, _socket(node.inputs, "B", "RGBA"))
    return _socket(node.outputs, "Result", "RGBA")


def _input_value(nt, sock):
    """A linked input's source socket, else a new constant node holding its value."""
    if sock.is_linked:
        return sock.links[0].from_socket
    if sock.type == "VALUE":
        node = nt.nodes.new("ShaderNodeValue")
        node.outputs[0].default_value = float(sock.default_value)
        return node.outputs[0]
    return _rgb(nt, tuple(sock.default_value))


def _color_of(nt, mat, sock, look, depth=0):
    """The colour socket standing for shader output ``sock`` (None: nothing linked) in ``look``."""
    black = (0.0, 0.0, 0.0)
    if sock is None or depth > 64:
        return _rgb(nt, black if look != "LOOK" else tuple(mat.diffuse_color))
    node = sock.node
    if node.bl_idname == "ShaderNodeMixShader":
        ins = [s.links[0].from_socket if s.is_linked else None for s in node.inputs[1:3]]
        fac = _input_value(nt, node.inputs[0])
        if node.get(LAYER_PROP) is not None:  # a decal layer: under it, the decal on top
            under = _color_of(nt, mat, ins[0], look, depth + 1)
            top = (
                _rgb(nt, (1.0, 1.0, 1.0))
                if look == "ALPHA"
                else _color_of(nt, mat, ins[1], "LOOK", depth + 1)
            )
            return _mix(nt, fac, under, top)
        if look != "LOOK":
            return _rgb(nt, black)
        return _mix(nt, fac, *(_color_of(nt, mat, s, look, depth + 1) for s in ins))
    if look != "LOOK":
        return _rgb(nt, black)  # the user's look under the decals: not part of the decals alone
    if node.bl_idname == "ShaderNodeAddShader":
        ins = [s.links[0].from_socket if s.is_linked else None for s in node.inputs[:2]]
        return _mix(nt, 1.0, *(_color_of(nt, mat, s, look, depth + 1) for s in ins), blend="ADD")
    for name in ("Base Color", "Color"):
        got = node.inputs.get(name)
        if got is not None and got.type == "RGBA":
            return _input_value(nt, got)
    return _rgb(nt, tuple(mat.diffuse_color))


def _opacity_of(nt, sock):
    """A grey socket for the alpha of shader output ``sock``: its BSDF's Alpha input, else opaque."""
    got = sock.node.inputs.get("Alpha") if sock is not None else None
    if got is None or got.type != "VALUE":
        return _rgb(nt, (1.0, 1.0, 1.0))
    return _input_value(nt, got)


def _new_material(name):
    mat = bpy.data.materials.new(name)
    nodes.ensure_node_tree(mat)
    return mat


def emission_copy(source, image, look="LOOK", attribute="", uv_maps=None):
    """A temporary material that emits the colour ``source`` shows (a copy: ``source`` is not edited),
    with an Image Texture node of ``image`` active (Cycles bakes into the active image node).

    ``source``: a material, or None with ``attribute``: the colour attribute ``attribute`` emitted.
    ``uv_maps``: {UV map: UV map} the copy's UV Map nodes read instead (a mesh decal's material read
    on the target)."""
    if source is not None and source.node_tree is not None:
        mat = source.copy()
    else:
        mat = _new_material(".SurfaceBake")
    mat.name = ".SurfaceBake"
    nt = mat.node_tree
    out = nodes.output_node(nt)
    if out is None:
        out = nt.nodes.new("ShaderNodeOutputMaterial")
    surf = out.inputs["Surface"]
    for n in nt.nodes:
        if n.bl_idname == "ShaderNodeUVMap" and uv_maps and n.uv_map in uv_maps:
            n.uv_map = uv_maps[n.uv_map]
    if attribute:
        node = nt.nodes.new("ShaderNodeAttribute")
        node.attribute_type = "GEOMETRY"
        node.attribute_name = attribute
        color = node.outputs["Color"]
    elif source is None or source.node_tree is None:
        color = _rgb(nt, tuple(source.diffuse_color) if source is not None else (0.8, 0.8, 0.8))
    elif look == "OPACITY":
        color = _opacity_of(nt, surf.links[0].from_socket if surf.is_linked else None)
    else:
        color = _color_of(nt, source, surf.links[0].from_socket if surf.is_linked else None, look)
    emit = nt.nodes.new("ShaderNodeEmission")
    emit.inputs["Strength"].default_value = 1.0
    nt.links.new(color, emit.inputs["Color"])
    nt.links.new(emit.outputs[0], surf)
    for n in nt.nodes:
        n.select = False
    tex = nt.nodes.new("ShaderNodeTexImage")
    tex.image = image
    tex.select = True
    nt.nodes.active = tex
    return mat


def baked_material(base_name, image, uv_name, transparent=False):
    """A new material "<base_name> (Baked)": a Principled BSDF whose Base Color (and Alpha, when
    ``transparent``) is ``image`` on UV map ``uv_name``; tagged as ours."""
    mat = _new_material(base_name + BAKED_SUFFIX)
    nt = mat.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    out.location = (400, 0)
    bsdf = nt.nodes.new("ShaderNodeBsdfPrincipled")
    bsdf.location = (100, 0)
    _uv, tex = nodes.image_on_uv_map(nt, image, uv_name, "Surface Bake", x=-300.0)
    nt.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    if transparent:
        nt.links.new(tex.outputs["Alpha"], bsdf.inputs["Alpha"])
        for prop, value in (("surface_render_method", "BLENDED"), ("blend_method", "BLEND")):
            if hasattr(mat, prop):
                try:
                    setattr(mat, prop, value)
                except (TypeError, AttributeError):
                    pass
    nt.links.new(bsdf.outputs[0], out.inputs["Surface"])
    nt.nodes.active = tex
    mat[BAKED_TAG] = True
    ownership.tag_created(mat)
    return mat


def baked_materials(obj) -> list:
    return [
        s.material
        for s in obj.material_slots
        if s.link == "OBJECT" and s.material is not None and s.material.get(BAKED_TAG)
    ]


def slot_state(obj) -> list:
    """Each slot's (link, object-level material) — what the slot shows is restored from these."""
    state = []
    for slot in obj.material_slots:
        link = slot.link
        slot.link = "OBJECT"
        state.append((link, slot.material))
        slot.link = link
    return state


def set_slot_state(obj, state) -> None:
    for slot, (link, mat) in zip(obj.material_slots, state, strict=False):
        slot.link = "OBJECT"
        slot.material = mat
        slot.link = link


def replace_with_baked(obj, image, uv_name, transparent=False) -> list:
    """Show ``image`` through "<material> (Baked)" materials on object-linked slots (each slot's state
    before is kept for :func:`remove_baked`). Returns the new materials."""
    remove_baked(obj)
    if len(obj.material_slots) == 0:
        obj.data.materials.append(None)
        obj[ADDED_SLOT_PROP] = True
    state = slot_state(obj)
    obj[SLOTS_PROP] = [link for link, _ in state]
    obj[SLOT_MATERIALS_PROP] = {str(i): m for i, (_, m) in enumerate(state) if m is not None}
    made = {}
    for slot in obj.material_slots:
        shown = slot.material
        base = (shown.get("surface_coords_base") or shown.name) if shown is not None else obj.name
        key = shown.name if shown is not None else ""
        if key not in made:  # slots showing one material share one baked material
            made[key] = baked_material(base, image, uv_name, transparent)
            made[key]["surface_coords_object"] = obj.name
        slot.link = "OBJECT"
        slot.material = made[key]
    return list(made.values())


def hide_baked_decals(obs) -> list:
    """Hide the mesh decal objects ``obs`` (viewport and render) that a baked material now shows, each
    one's visibility before kept for :func:`show_baked_decals`. Returns their names."""
    for ob in obs:
        if HIDDEN_PROP not in ob:
            ob[HIDDEN_PROP] = [int(ob.hide_get()), int(ob.hide_render)]
        try:
            ob.hide_set(True)
        except RuntimeError:  # not in the view layer: its render visibility still goes
            pass
        ob.hide_render = True
    return [ob.name for ob in obs]


def show_baked_decals(owner) -> None:
    """Give ``owner``'s mesh decals hidden by :func:`hide_baked_decals` their visibility back."""
    for ob in bpy.data.objects:
        if HIDDEN_PROP in ob and ob.get(names.OWNER_PROP) == owner:
            hidden, render = (bool(v) for v in ob[HIDDEN_PROP])
            del ob[HIDDEN_PROP]
            try:
                ob.hide_set(hidden)
            except RuntimeError:
                pass
            ob.hide_render = render


def remove_baked(obj) -> list:
    """Undo :func:`replace_with_baked`: slots as they were, the mesh decals shown again, our baked
    materials deleted once unused (one the user renamed is theirs: kept). Returns the names of the
    removed materials."""
    show_baked_decals(obj)
    ours = baked_materials(obj)
    if SLOTS_PROP not in obj:
        return []
    links = [str(s) for s in obj.get(SLOTS_PROP, [])]
    ptrs = obj.get(SLOT_MATERIALS_PROP)
    ptrs = {k: v for k, v in ptrs.items()} if ptrs is not None else {}
    state = []
    for i in range(len(obj.material_slots)):
        got = ptrs.get(str(i))
        state.append(
            (links[i] if i < len(links) else "DATA", got if isinstance(got, bpy.types.Material) else None)
        )
    set_slot_state(obj, state)
    for key in (SLOTS_PROP, SLOT_MATERIALS_PROP):
        if key in obj:
            del obj[key]
    if obj.get(ADDED_SLOT_PROP):
        me = obj.data
        if len(me.materials) == 1 and me.materials[0] is None:
            with bpy.context.temp_override(object=obj, active_object=obj):
                obj.active_material_index = 0
                bpy.ops.object.material_slot_remove()
        del obj[ADDED_SLOT_PROP]
    removed = []
    for m in {id(m): m for m in ours}.values():
        if ownership.renamed_by_user(m):
            ownership.release(m)
        elif m.users == 0:
            removed.append(m.name)
            bpy.data.materials.remove(m)
    return removed
