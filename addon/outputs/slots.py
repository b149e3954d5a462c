# SPDX-License-Identifier: GPL-3.0-or-later
"""Showing our material through the object's material slots, and giving the slots back.

A material of ours (decal copies, the heat map) is shown through object-linked slots, so the mesh and
its materials are untouched; before, each slot's link and object-linked material are saved on the
object (a link|name list, and the materials by pointer: the user may rename one meanwhile), and a
slot we had to add to a mesh without any is marked.
"""

import bpy


def saved_material(obj, i, name, materials_prop):
    """The object-linked material slot ``i`` had before ours: by pointer (None when the user deleted it
    since), by name in files from before the pointers."""
    ptrs = obj.get(materials_prop)
    if ptrs is not None and hasattr(ptrs, "keys"):
        got = ptrs.get(str(i))
        return got if isinstance(got, bpy.types.Material) else None
    return bpy.data.materials.get(name) if name else None


def give_back(obj, tag, slots_prop, materials_prop, added_prop) -> dict:
    """Put back every slot that shows a material tagged ``tag`` as it was saved, forget what was saved,
    and remove the slot we added (if it is still the only, empty one). Returns {name: material} of the
    tagged materials the slots showed."""
    ours = {}
    saved = [str(s).split("|", 1) for s in obj.get(slots_prop, [])]
    for i, slot in enumerate(obj.material_slots):
        m = slot.material if slot.link == "OBJECT" else None
        if m is not None and m.get(tag):
            ours[m.name] = m
            link, name = saved[i] if i < len(saved) else ("DATA", "")
            slot.material = saved_material(obj, i, name, materials_prop) if link == "OBJECT" else None
            slot.link = link
    for key in (slots_prop, materials_prop):
        if key in obj:
            del obj[key]
    if obj.get(added_prop):
        me = obj.data
        if len(me.materials) == 1 and me.materials[0] is None:  # still only the slot we added
            # the operator (not Mesh.materials.pop) also shrinks the slot arrays of every object using
            # the mesh, so no empty slot is left on them
            with bpy.context.temp_override(object=obj, active_object=obj):
                obj.active_material_index = 0
                bpy.ops.object.material_slot_remove()
        del obj[added_prop]
    return ours
