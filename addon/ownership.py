# SPDX-License-Identifier: GPL-3.0-or-later
"""What on a mesh is ours: the layers we created, and the user's active layers we must give back.

Every attribute or UV map an operator writes is recorded by name in the mesh's ``surface_coords_owned``
ID property. A layer with one of our names that is not recorded (the user made it, or renamed theirs to
it) is the user's: operators refuse to write it and Clear leaves it alone. Before an operator makes one
of our layers the active UV map or color attribute, the user's active one is remembered in
``surface_coords_restore`` so that Clear can give it back.
"""

from . import names
from .errors import UserError

# (data_type, domain) each fixed name is written with; coordinates are FLOAT POINT
_KIND = {
    names.CORNER_ATTR: ("INT", "POINT"),
    names.INSIDE_ATTR: ("BOOLEAN", "POINT"),
    names.PREVIEW_ATTR: ("FLOAT_COLOR", "POINT"),
    names.CORR_VERTEX_ATTR: ("INT", "POINT"),
    names.CORR_POINT_ATTR: ("FLOAT_VECTOR", "POINT"),
    names.CORR_INSIDE_ATTR: ("BOOLEAN", "POINT"),
    names.DECAL_UV: ("FLOAT2", "CORNER"),
    names.DECAL_UV_ATTR: ("BOOLEAN", "POINT"),
    names.LAYOUT_UV: ("FLOAT2", "CORNER"),
}
LEGACY_OUTPUTS = "surface_coords_outputs"  # before the registry: outputs of Colors / Correspond


def owned(me) -> set:
    got = set(str(s) for s in me.get(names.OWNED_PROP, []))
    if names.OWNED_PROP not in me and names.STATE_PROP in me:
        # a file from before the registry: everything with our names and our types was ours
        got |= {a.name for a in me.attributes if names.is_reserved(a.name) or a.name == names.COLORS_ATTR}
        got |= set(str(s) for s in me.get(LEGACY_OUTPUTS, []))
    return got


def is_ours(me, name: str) -> bool:
    a = me.attributes.get(name)
    if a is None:
        return False
    if name == names.CORNER_ATTR and (a.data_type, a.domain) == _KIND[name]:
        return True  # the documented way to hand us a polygon from a script
    if name not in owned(me):
        return False
    kind = _KIND.get(name, ("FLOAT", "POINT") if names.COORD_RE.match(name) else None)
    if kind is None and names.DECAL_N_RE.match(name):
        kind = ("FLOAT2", "CORNER") if name.startswith(names.DECAL_UV) else ("BOOLEAN", "POINT")
    return kind is None or (a.data_type, a.domain) == kind


def claim(me, *layer_names: str) -> None:
    """Refuse (UserError, nothing written) if any of ``layer_names`` exists on ``me`` and is not ours."""
    for name in layer_names:
        if me.attributes.get(name) is not None and not is_ours(me, name):
            a = me.attributes[name]
            raise UserError(
                f"Rename your attribute '{name}' ({a.domain.lower()} {a.data_type.lower()}) in "
                f"Object Data > Attributes: Surface Coords writes a layer of that name"
            )


def record(me, *layer_names: str) -> None:
    me[names.OWNED_PROP] = sorted(owned(me) | set(layer_names))


def forget(me, *layer_names: str) -> None:
    me[names.OWNED_PROP] = sorted(owned(me) - set(layer_names))


def remove_ours(me, name: str) -> bool:
    """Remove layer ``name`` if it is ours; never touches the user's."""
    if not is_ours(me, name):
        return False
    a = me.attributes.get(name)
    uv = me.uv_layers.get(name)
    if uv is not None:
        me.uv_layers.remove(uv)
    elif a is not None:
        me.attributes.remove(a)
    forget(me, name)
    return True


def _restore(me) -> dict:
    got = me.get(names.RESTORE_PROP)
    return dict(got) if got is not None else {}


def activate_uv(me, layer) -> str:
    """Make ``layer`` (ours) the active UV map; returns the user's previous one ('' if none)."""
    prev = me.uv_layers.active
    prev_name = prev.name if prev is not None else ""
    r = _restore(me)
    if prev_name != layer.name and "uv" not in r:
        r["uv"] = prev_name
        me[names.RESTORE_PROP] = r
    me.uv_layers.active = layer
    return "" if prev_name in owned(me) else prev_name


def give_back_uv(me) -> str:
    """After the active UV map (ours) was removed while others of ours stay: make the map that was
    active before ours active again (still remembered for Clear). Returns its name ('' when gone)."""
    name = _restore(me).get("uv", "")
    uv = me.uv_layers.get(name) if name else None
    if uv is None:
        return ""
    me.uv_layers.active = uv
    return name


def activate_color(me, name: str) -> str:
    """Make color attribute ``name`` (ours) the active one; returns the previous active name."""
    ca = me.color_attributes
    prev = ca.active_color
    prev_name = prev.name if prev is not None else ""
    r = _restore(me)
    if prev_name != name and "color" not in r and prev_name not in owned(me):
        r["color"] = prev_name
        me[names.RESTORE_PROP] = r
    ca.active_color = ca[name]
    return "" if prev_name in owned(me) else prev_name


def restore_active(me) -> list:
    """Give back the user's active UV map and color attribute (after our layers were removed)."""
    r = _restore(me)
    said = []
    uv = me.uv_layers.get(r.get("uv", "")) if r.get("uv") else None
    if uv is not None:
        me.uv_layers.active = uv
        said.append(f"active UV map '{uv.name}'")
    ca = me.color_attributes
    col = r.get("color")
    if col and ca.get(col) is not None:
        ca.active_color = ca[col]
        said.append(f"active color attribute '{col}'")
    # Blender keeps the active / default color by name: do not leave it naming a layer we removed
    for prop in ("active_color_name", "default_color_name"):
        if hasattr(ca, prop) and getattr(ca, prop) and ca.get(getattr(ca, prop)) is None:
            try:
                setattr(ca, prop, "")
            except (AttributeError, TypeError):
                pass
    if names.RESTORE_PROP in me:
        del me[names.RESTORE_PROP]
    return said


def tag_created(idblock) -> None:
    """Mark a data-block (material, image) as ours, with the name it has now (call after naming it)."""
    idblock[names.CREATED_PROP] = True
    idblock[names.CREATED_NAME_PROP] = idblock.name


def renamed_by_user(idblock) -> bool:
    """Whether the user renamed a data-block we made: what the user renamed is theirs."""
    given = idblock.get(names.CREATED_NAME_PROP)
    return isinstance(given, str) and idblock.name != given


def created_by_us(idblock) -> bool:
    """Ours to reuse, recolor and delete: made by us and not renamed by the user since."""
    return bool(idblock is not None and idblock.get(names.CREATED_PROP)) and not renamed_by_user(idblock)


def release(idblock) -> str:
    """Hand a data-block we made (and the user renamed) over to the user: our tags go, and a fake
    user keeps it in the file when no slot uses it any more. Returns its name."""
    for key in [k for k in idblock.keys() if k.startswith("surface_coords")]:
        del idblock[key]
    idblock.use_fake_user = True
    return idblock.name
