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
