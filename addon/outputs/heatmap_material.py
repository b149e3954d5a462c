# SPDX-License-Identifier: GPL-3.0-or-later
"""The heat-map material: one coordinate drawn per pixel, as in the paper's figures.

The material reads the coordinate attribute ``surface_coord_<i>`` (Attribute node) and draws
  * the paper's color map (dark blue low -> cyan -> green -> yellow -> dark red high) over the whole
    range the coordinate takes, negatives included (the Map Range node holds that range);
  * iso-lines at every multiple of 1/levels, of constant width *on screen* (``line_width`` pixels),
    computed per pixel, not painted into vertex colors;
  * the object's gray outside the polygon (``surface_coord_inside``).

Shader nodes have no ``fwidth``; the image-space derivative of s = levels * b is built from what both
render engines give, exactly (no camera model, so perspective, orthographic and the viewport all work):
  1. Surface gradients. The Bump node evaluates its Height with the engine's own screen derivatives
     (Cycles: ray differentials; EEVEE: dFdx/dFdy) and returns N' = normalize(N - D g), g the surface
     gradient of the height in world units (Blender's bump formula, ``svm_node_set_bump`` /
     ``node_bump``: surfgrad / |det| is exactly that gradient, whatever the pixel footprint). Hence
     g = (N - N' / (N'.N)) / D. This gives g_s = grad s and, for the Window texture coordinate (the
     pixel's position on screen, 0..1), g_x = grad x_win and g_y = grad y_win.
  2. The chain rule in the tangent plane: g_s = (ds/dx) g_x + (ds/dy) g_y, solved with cross products
     (ds/dx = (g_s x g_y).N / (g_x x g_y).N, ds/dy = (g_x x g_s).N / (g_x x g_y).N), then divided by
     the resolution in pixels (a driver on the scene's render settings keeps it current).
So fwidth(s) = |(ds/dx / res_x, ds/dy / res_y)| per pixel, and a pixel is on a line where
|s - round(s)| < (line_width / 2) * fwidth(s) (with a one-pixel smooth edge: antialiased). In the 3D
viewport the window is the view's own, so lines keep a constant width on screen there too (in pixels
of the render resolution: scaled by the ratio of the view's width to the render's).

Data safety: the material is created by us (tagged), shown through object-linked slots (the mesh and
its materials are untouched) and :func:`remove` (called by Clear, and before a decal is laid) puts the
slots back exactly as they were.
"""

import bpy

from .. import names, ownership
from . import bake_material, heatmap, slots
from .nodes import ensure_node_tree

HEAT_TAG = "surface_coords_heat"
SLOTS_PROP = "surface_coords_heat_slots"
SLOT_MATERIALS_PROP = "surface_coords_heat_slot_materials"  # {slot: its object-linked material} (pointers)
ADDED_SLOT_PROP = "surface_coords_heat_added_slot"
MATERIAL_NAME = "SurfaceCoords Heat Map"
LINE_WIDTH = 2.0  # pixels (of the render resolution)
# jet knots (display space), the color map of heatmap.jet: piecewise linear between these
JET_KNOTS = (
    (0.0, (0.0, 0.0, 0.5)),
    (0.125, (0.0, 0.0, 1.0)),
    (0.375, (0.0, 1.0, 1.0)),
    (0.625, (1.0, 1.0, 0.0)),
    (0.875, (1.0, 0.0, 0.0)),
    (1.0, (0.5, 0.0, 0.0)),
)


def _math(nt, op, a=None, b=None, loc=(0, 0), label=""):
    n = nt.nodes.new("ShaderNodeMath")
    n.operation = op
    n.location = loc
    if label:
        n.label = label
    for k, v in enumerate((a, b)):
        if v is None:
            continue
        if isinstance(v, (int, float)):
            n.inputs[k].default_value = v
        else:
            nt.links.new(v, n.inputs[k])
    return n.outputs[0]


def _vmath(nt, op, a=None, b=None, loc=(0, 0), scale=None, out=0):
    n = nt.nodes.new("ShaderNodeVectorMath")
    n.operation = op
    n.location = loc
    for k, v in enumerate((a, b)):
        if v is not None:
            nt.links.new(v, n.inputs[k])
    if scale is not None:
        if isinstance(scale, (int, float)):
            n.inputs["Scale"].default_value = scale
        else:
            nt.links.new(scale, n.inputs["Scale"])
    return n.outputs[out]


def socket_of(sockets, name, kind="RGBA"):
    """The socket ``name`` of type ``kind`` (the Mix node has A/B/Result once per data type)."""
    for x in sockets:
        if x.name == name and x.type == kind and x.enabled:
            return x
    for x in sockets:
        if x.name == name and x.type == kind:
            return x
    raise KeyError(name)


def _surface_gradient(nt, height, N, D, loc, label):
    """The surface gradient (world units) of ``height``, from a Bump node of distance ``D``:
    N' = normalize(N - D g) for a tangent g, so g = (N - N' / (N'.N)) / D."""
    bump = nt.nodes.new("ShaderNodeBump")
    bump.label = label
    bump.location = loc
    bump.inputs["Strength"].default_value = 1.0
    bump.inputs["Distance"].default_value = D
    nt.links.new(height, bump.inputs["Height"])
    nt.links.new(N, bump.inputs["Normal"])
    n2 = bump.outputs["Normal"]
    x, y = loc
    inv = _math(nt, "DIVIDE", 1.0, _vmath(nt, "DOT_PRODUCT", n2, N, (x + 150, y), out=1), (x + 300, y))
    g = _vmath(nt, "SUBTRACT", N, _vmath(nt, "SCALE", n2, None, (x + 450, y), scale=inv), (x + 600, y))
    return _vmath(nt, "SCALE", g, None, (x + 750, y), scale=1.0 / D)


def _resolution_node(nt, label, prop, loc):
    """A Value node holding the render resolution in pixels, driven by the scene's render settings."""
    node = nt.nodes.new("ShaderNodeValue")
    node.name = node.label = label
    node.location = loc
    r = bpy.context.scene.render
    node.outputs[0].default_value = getattr(r, prop) * r.resolution_percentage / 100.0
    try:
        fc = node.outputs[0].driver_add("default_value")
        drv = fc.driver
        drv.type = "SCRIPTED"
        for name, path in (("res", "render." + prop), ("pct", "render.resolution_percentage")):
            v = drv.variables.new()
            v.name = name
            v.type = "SINGLE_PROP"
            v.targets[0].id_type = "SCENE"
            v.targets[0].id = bpy.context.scene
            v.targets[0].data_path = path
        drv.expression = "res * pct / 100"  # a simple expression: evaluated without Python
    except (TypeError, AttributeError, RuntimeError):
        pass  # the value set above stays
    return node.outputs[0]


def build_heat_material(
    obj,
    index,
    lo,
    hi,
    levels=names.ISO_LINES,
    line_width=LINE_WIDTH,
    size=1.0,
    attribute=None,
    outside_attribute=None,
):
    """A new material drawing coordinate ``index`` of ``obj`` (range [lo, hi]) with ``levels`` iso-lines
    per unit. ``size``: the object's size (sets the Bump distance so the recovered gradient is well
    conditioned). ``attribute``: another float point attribute to draw instead (an interpolated value);
    ``outside_attribute``: drawn the same way outside the polygon instead of gray (e.g. the function the
    interpolant inside approximates). Returns the material (tagged as ours)."""
    mat = _new_material(obj, index)
    nt = mat.node_tree
    b, inside = _value(nt, attribute or names.coord_attr(index), outside_attribute)
    color = _heat_color(nt, b, lo, hi)
    # s = levels * b and its image-space derivative (see the module docstring)
    s = _math(nt, "MULTIPLY", b, float(levels), (-1100, 0), "Levels")
    fw = _screen_derivative(nt, s, size, levels)
    line = _iso_line(nt, s, fw, line_width)
    if not outside_attribute:
        line = _math(nt, "MULTIPLY", line, inside, (1350, -100))
    shaded = _shade(nt, color, line, None if outside_attribute else inside)
    bsdf = nt.nodes.new("ShaderNodeBsdfPrincipled")
    bsdf.location = (1800, 300)
    bsdf.inputs["Roughness"].default_value = 0.8
    for name in ("Specular IOR Level", "Specular"):  # matte, as the paper's figures: a highlight
        if name in bsdf.inputs:  # would wash the lines out
            bsdf.inputs[name].default_value = 0.1
            break
    nt.links.new(shaded, bsdf.inputs["Base Color"])
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    out.location = (2100, 300)
    nt.links.new(bsdf.outputs[0], out.inputs["Surface"])
    return mat


def _new_material(obj, index):
    """An empty node material, tagged as ours and as the heat map of ``obj``'s coordinate ``index``."""
    mat = bpy.data.materials.new(MATERIAL_NAME)
    ensure_node_tree(mat)
    ownership.tag_created(mat)
    mat[HEAT_TAG] = True
    mat["surface_coords_object"] = obj.name
    mat["surface_coords_index"] = int(index)
    mat.diffuse_color = (0.8, 0.8, 0.8, 1.0)
    mat.node_tree.nodes.clear()
    return mat


def _attribute(nt, name, label, loc):
    node = nt.nodes.new("ShaderNodeAttribute")
    node.attribute_type = "GEOMETRY"
    node.attribute_name = name
    node.label = label
    node.location = loc
    return node.outputs["Fac"]


def _value(nt, name, outside_attribute):
    """(the value drawn, the inside mask) sockets: attribute ``name`` inside the polygon, and
    ``outside_attribute`` (when given) outside it."""
    b = _attribute(nt, name, "Coordinate", (-1400, 200))
    inside = _attribute(nt, names.INSIDE_ATTR, "Inside", (-1400, 500))
    if not outside_attribute:
        return b, inside
    other = _attribute(nt, outside_attribute, "Outside", (-1600, 200))
    pick = nt.nodes.new("ShaderNodeMix")
    pick.data_type = "FLOAT"
    pick.location = (-1250, 250)
    nt.links.new(inside, socket_of(pick.inputs, "Factor", "VALUE"))
    nt.links.new(other, socket_of(pick.inputs, "A", "VALUE"))
    nt.links.new(b, socket_of(pick.inputs, "B", "VALUE"))
    return socket_of(pick.outputs, "Result", "VALUE"), inside


def _heat_color(nt, b, lo, hi):
    """The heat color socket: t = (b - lo) / (hi - lo) -> jet (display space) -> linear (gamma 2.2)."""
    rng = nt.nodes.new("ShaderNodeMapRange")
    rng.label = "Coordinate Range"
    rng.location = (-1100, 400)
    rng.inputs["From Min"].default_value = float(lo)
    rng.inputs["From Max"].default_value = float(hi)
    nt.links.new(b, rng.inputs["Value"])
    ramp = nt.nodes.new("ShaderNodeValToRGB")
    ramp.label = "Heat Colors"
    ramp.location = (-850, 400)
    els = ramp.color_ramp.elements
    while len(els) > 1:
        els.remove(els[-1])
    els[0].position = JET_KNOTS[0][0]
    els[0].color = (*JET_KNOTS[0][1], 1.0)
    for pos, col in JET_KNOTS[1:]:
        e = els.new(pos)
        e.color = (*col, 1.0)
    nt.links.new(rng.outputs["Result"], ramp.inputs["Fac"])
    gamma = nt.nodes.new("ShaderNodeGamma")
    gamma.location = (-550, 400)
    gamma.inputs["Gamma"].default_value = 2.2
    nt.links.new(ramp.outputs["Color"], gamma.inputs["Color"])
    return gamma.outputs["Color"]


def _ratio_along(nt, u, v, N, det, y, label):
    """((u x v) . N) / det: one coefficient of the chain rule in the tangent plane."""
    return _math(
        nt,
        "DIVIDE",
        _vmath(nt, "DOT_PRODUCT", _vmath(nt, "CROSS_PRODUCT", u, v, (200, y)), N, (350, y), out=1),
        det,
        (500, y),
        label,
    )


def _screen_derivative(nt, s, size, levels):
    """The socket of fwidth(s): |(ds/dx / res_x, ds/dy / res_y)| per pixel (see the module docstring)."""
    geo = nt.nodes.new("ShaderNodeNewGeometry")
    geo.location = (-1400, -300)
    N = geo.outputs["True Normal"]
    texco = nt.nodes.new("ShaderNodeTexCoord")
    texco.location = (-1400, -600)
    win = nt.nodes.new("ShaderNodeSeparateXYZ")
    win.location = (-1200, -600)
    nt.links.new(texco.outputs["Window"], win.inputs[0])
    D = max(float(size), 1e-6)
    g = _surface_gradient(nt, s, N, D / max(float(levels), 1.0), (-850, 0), "Gradient s")
    gx = _surface_gradient(nt, win.outputs["X"], N, D, (-850, -400), "Gradient x")
    gy = _surface_gradient(nt, win.outputs["Y"], N, D, (-850, -800), "Gradient y")
    # g = a gx + b gy in the tangent plane: a = ds/dx, b = ds/dy (window units)
    det = _vmath(nt, "DOT_PRODUCT", _vmath(nt, "CROSS_PRODUCT", gx, gy, (200, -700)), N, (350, -700), out=1)
    a = _ratio_along(nt, g, gy, N, det, -300, "ds/dx (window)")
    bb = _ratio_along(nt, gx, g, N, det, -500, "ds/dy (window)")
    # per pixel: divide by the resolution (drivers keep it current with the render settings)
    rx = _resolution_node(nt, "Resolution X", "resolution_x", (500, -850))
    ry = _resolution_node(nt, "Resolution Y", "resolution_y", (500, -1000))
    ax = _math(nt, "DIVIDE", a, rx, (650, -300))
    by = _math(nt, "DIVIDE", bb, ry, (650, -500))
    sq = _math(
        nt,
        "ADD",
        _math(nt, "MULTIPLY", ax, ax, (800, -300)),
        _math(nt, "MULTIPLY", by, by, (800, -500)),
        (950, -400),
    )
    return _math(
        nt, "MAXIMUM", _math(nt, "SQRT", sq, None, (1050, -400)), 1e-9, (1150, -400), "Screen Derivative"
    )


def _iso_line(nt, s, fw, line_width):
    """The iso-line mask socket (1 on a line, antialiased over one pixel): the distance to the nearest
    level in pixels, |s - round(s)| / fwidth(s), against half the line width."""
    frac = _math(
        nt,
        "ABSOLUTE",
        _math(nt, "SUBTRACT", s, _math(nt, "ROUND", s, None, (-900, 100)), (-700, 100)),
        None,
        (-500, 100),
    )
    dist_px = _math(nt, "DIVIDE", frac, fw, (1050, -100), "Distance (px)")
    edge = nt.nodes.new("ShaderNodeMapRange")
    edge.label = "Iso-line"
    edge.name = "Iso-line"
    edge.location = (1200, -100)
    edge.interpolation_type = "SMOOTHSTEP"
    edge.inputs["From Min"].default_value = 0.5 * line_width - 0.5
    edge.inputs["From Max"].default_value = 0.5 * line_width + 0.5
    edge.inputs["To Min"].default_value = 1.0
    edge.inputs["To Max"].default_value = 0.0
    nt.links.new(dist_px, edge.inputs["Value"])
    return edge.outputs["Result"]


def _mix_color(nt, loc, label=""):
    node = nt.nodes.new("ShaderNodeMix")
    node.data_type = "RGBA"
    node.location = loc
    if label:
        node.label = label
    return node


def _shade(nt, color, line, inside):
    """The base color socket: the heat color, darkened on lines; gray outside the polygon (``inside``:
    the mask socket, or None when the outside is drawn too)."""
    dark = _mix_color(nt, (-300, 400))
    dark.blend_type = "MULTIPLY"
    socket_of(dark.inputs, "Factor", "VALUE").default_value = 1.0
    nt.links.new(color, socket_of(dark.inputs, "A"))
    socket_of(dark.inputs, "B").default_value = (heatmap.LINE_SHADE,) * 3 + (1.0,)
    on_line = _mix_color(nt, (1450, 300), "Lines")
    nt.links.new(line, socket_of(on_line.inputs, "Factor", "VALUE"))
    nt.links.new(color, socket_of(on_line.inputs, "A"))
    nt.links.new(socket_of(dark.outputs, "Result"), socket_of(on_line.inputs, "B"))
    grey = _mix_color(nt, (1600, 450), "Inside")
    if inside is None:
        socket_of(grey.inputs, "Factor", "VALUE").default_value = 1.0
    else:
        nt.links.new(inside, socket_of(grey.inputs, "Factor", "VALUE"))
    socket_of(grey.inputs, "A").default_value = tuple(heatmap.srgb_to_linear(heatmap.OUTSIDE[:3])) + (1.0,)
    nt.links.new(socket_of(on_line.outputs, "Result"), socket_of(grey.inputs, "B"))
    return socket_of(grey.outputs, "Result")


def heat_materials(obj):
    return [
        s.material
        for s in obj.material_slots
        if s.link == "OBJECT" and s.material is not None and s.material.get(HEAT_TAG)
    ]


def apply(obj, mat):
    """Show ``mat`` on every material slot of ``obj`` through object-linked slots (after removing a
    previous heat map). The slots' state before is kept for :func:`remove`."""
    bake_material.remove_baked(obj)
    remove(obj)
    me = obj.data
    if len(obj.material_slots) == 0:
        me.materials.append(None)
        obj[ADDED_SLOT_PROP] = True
    obj[SLOTS_PROP] = [
        f"{s.link}|{s.material.name if (s.link == 'OBJECT' and s.material) else ''}"
        for s in obj.material_slots
    ]
    # given back by pointer: the user (or Place Decal) may rename the material meanwhile
    obj[SLOT_MATERIALS_PROP] = {
        str(i): s.material
        for i, s in enumerate(obj.material_slots)
        if s.link == "OBJECT" and s.material is not None
    }
    for slot in obj.material_slots:
        slot.link = "OBJECT"
        slot.material = mat


def remove(obj):
    """Undo :func:`apply`: slots as they were, our heat materials deleted once unused. Returns names."""
    ours = slots.give_back(obj, HEAT_TAG, SLOTS_PROP, SLOT_MATERIALS_PROP, ADDED_SLOT_PROP)
    removed = []
    for m in ours.values():
        if ownership.renamed_by_user(m):
            ownership.release(m)  # renamed: the user's now (kept, with a fake user)
        elif m.users == 0:
            removed.append(m.name)
            bpy.data.materials.remove(m)
    return removed
