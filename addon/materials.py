# SPDX-License-Identifier: GPL-3.0-or-later
"""Decal materials: the object's own look with the decal image laid over it inside the polygon only.

The user's materials are never edited: each is copied to "<name> (SurfaceDecal)" with the decal mixed
on top, and the copies are assigned through object-linked material slots (the mesh keeps its own).
"""
import bpy

from . import heatmap_material, names, ownership

DECAL_TAG = "surface_coords_decal"


def _output_node(nt):
    outs = [n for n in nt.nodes if n.bl_idname == "ShaderNodeOutputMaterial"]
    for n in outs:
        if getattr(n, "is_active_output", False):
            return n
    return outs[0] if outs else None


def _ensure_tree(mat):
    if mat.node_tree is None:
        try:
            mat.use_nodes = True
        except AttributeError:
            pass
    return mat.node_tree


def build_decal_material(base, image, name):
    """A copy of ``base`` (or a plain grey material when None) with the decal laid over it.

    Never replaces a material by name: another object's decal copy of the same material may be called
    so (Blender then numbers the new one).
    """
    if base is None:
        mat = bpy.data.materials.new(name)
        nt = _ensure_tree(mat)
    else:
        mat = base.copy()
        mat.name = name
        nt = _ensure_tree(mat)
    mat[DECAL_TAG] = True
    mat["surface_coords_base"] = base.name if base is not None else ""
    nodes, links = nt.nodes, nt.links
    out = _output_node(nt)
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
    x, y = out.location.x, out.location.y
    uv = nodes.new("ShaderNodeUVMap")
    uv.uv_map = names.DECAL_UV
    uv.location = (x - 1100, y + 300)
    tex = nodes.new("ShaderNodeTexImage")
    tex.image = image
    tex.extension = "CLIP"
    tex.interpolation = "Linear"
    tex.location = (x - 850, y + 300)
    tex.label = "Surface Decal"
    inside = nodes.new("ShaderNodeAttribute")
    inside.attribute_type = "GEOMETRY"
    inside.attribute_name = names.INSIDE_ATTR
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
    links.new(uv.outputs["UV"], tex.inputs["Vector"])
    links.new(tex.outputs["Color"], decal.inputs["Base Color"])
    links.new(tex.outputs["Alpha"], mask.inputs[0])
    links.new(inside.outputs["Fac"], mask.inputs[1])
    links.new(mask.outputs[0], mix.inputs["Fac"])
    links.new(under, mix.inputs[1])
    links.new(decal.outputs[0], mix.inputs[2])
    links.new(mix.outputs[0], surf)
    for n in nodes:
        n.select = False
    tex.select = True
    nodes.active = tex          # Workbench's Texture colour and Texture Paint show the decal image
    return mat


def has_decal(obj) -> bool:
    """Whether ``obj`` shows one of our decal materials through an object-linked slot."""
    return any(s.link == "OBJECT" and s.material is not None and s.material.get(DECAL_TAG)
               for s in obj.material_slots)


def apply_decal(obj, image):
    """Assign decal copies of every material slot of ``obj`` through object-linked slots.

    Returns (made materials, notes): notes say what changed beyond our own data (for the report).
    """
    heatmap_material.remove(obj)        # the decal goes over the user's look, not over a heat map
    remove_decal(obj, keep=image)
    me = obj.data
    notes = []
    if len(obj.material_slots) == 0:
        me.materials.append(None)       # a slot is needed; remove_decal takes it away again
        obj["surface_coords_added_slot"] = True
        others = [o.name for o in bpy.data.objects if o.data == me and o != obj]
        if others:
            notes.append(f"{', '.join(repr(o) for o in others[:3])} share the mesh and got an empty "
                         "material slot until Clear")
    saved = []
    made = []
    for slot in obj.material_slots:
        saved.append([slot.link, slot.material.name if (slot.link == "OBJECT" and slot.material) else ""])
        base = slot.material
        slot.link = "OBJECT"
        mat = build_decal_material(base, image, (base.name if base else obj.name) + names.DECAL_MATERIAL_SUFFIX)
        mat["surface_coords_object"] = obj.name
        slot.material = mat
        made.append(mat)
    obj["surface_coords_slots"] = [f"{link}|{name}" for link, name in saved]
    bases = [m.get("surface_coords_base") for m in made if m.get("surface_coords_base")]
    if bases:
        notes.append(f"its slots show decal copies of {', '.join(repr(b) for b in bases[:3])}: edit the "
                     "originals after Clear")
    return made, notes


def remove_decal(obj, keep=None):
    """Undo :func:`apply_decal`: slots go back to what they were, our material copies and the generated
    image are deleted once nothing uses them. Returns the names of the removed materials."""
    ours = []
    saved = [str(s).split("|", 1) for s in obj.get("surface_coords_slots", [])]
    for i, slot in enumerate(obj.material_slots):
        m = slot.material if slot.link == "OBJECT" else None
        if m is not None and m.get(DECAL_TAG):
            ours.append(m)
            link, name = saved[i] if i < len(saved) else ("DATA", "")
            slot.material = bpy.data.materials.get(name) if name else None
            slot.link = link
    if "surface_coords_slots" in obj:
        del obj["surface_coords_slots"]
    if obj.get("surface_coords_added_slot"):
        me = obj.data
        if len(me.materials) == 1 and me.materials[0] is None:   # still only the slot we added
            # the operator (not Mesh.materials.pop) also shrinks the slot arrays of every object using
            # the mesh, so no empty slot is left on them
            with bpy.context.temp_override(object=obj, active_object=obj):
                obj.active_material_index = 0
                bpy.ops.object.material_slot_remove()
        del obj["surface_coords_added_slot"]
    images = set()
    removed = []
    for m in ours:
        if m.node_tree is not None:
            images |= {n.image for n in m.node_tree.nodes if n.bl_idname == "ShaderNodeTexImage" and n.image}
        if m.users == 0:
            removed.append(m.name)
            bpy.data.materials.remove(m)
    for img in images:
        if img != keep and ownership.created_by_us(img) and img.users == 0:
            bpy.data.images.remove(img)
    return removed
