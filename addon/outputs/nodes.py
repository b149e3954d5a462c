# SPDX-License-Identifier: GPL-3.0-or-later
"""Shader node trees of the materials we make: the tree itself (made when missing) and the output node
Blender renders with."""


def ensure_node_tree(mat):
    """``mat``'s node tree, made first if it has none (``use_nodes`` is gone in newer Blenders, where
    every material has its tree)."""
    if mat.node_tree is None:
        try:
            mat.use_nodes = True
        except AttributeError:
            pass
    return mat.node_tree


def output_node(nt):
    """The active material output node of node tree ``nt``, else its first output node, else None."""
    outs = [n for n in nt.nodes if n.bl_idname == "ShaderNodeOutputMaterial"]
    return next((n for n in outs if getattr(n, "is_active_output", False)), outs[0] if outs else None)


def image_on_uv_map(nt, image, uv_name: str, label: str, x: float = -450.0):
    """(UV Map node, Image Texture node) in node tree ``nt``: ``image`` read through UV map
    ``uv_name``, the texture labelled ``label`` at ``x`` and the UV node left of it."""
    uv = nt.nodes.new("ShaderNodeUVMap")
    uv.uv_map = uv_name
    uv.location = (x - 250.0, -100.0)
    tex = nt.nodes.new("ShaderNodeTexImage")
    tex.image = image
    tex.label = label
    tex.location = (x, 0.0)
    nt.links.new(uv.outputs["UV"], tex.inputs["Vector"])
    return uv, tex
