# SPDX-License-Identifier: GPL-3.0-or-later
"""The 3D view's shading that Visualize Coordinate switches (only the view it runs in, only when asked).

What the view showed before is kept here for this session (spaces cannot carry ID properties), keyed by
the space, so that Clear of the object puts back exactly that view's shading.
"""

import bpy

# space pointer -> (owner object pointer, shading type, color type before, (type, color type) we set)
_SWITCHED = {}


def _space_of(context):
    space = getattr(context, "space_data", None)
    return space if space is not None and getattr(space, "type", "") == "VIEW_3D" else None


def show_coordinate(context, obj, through_material) -> bool:
    """Switch the 3D view of ``context`` to show a coordinate: Material Preview when it shows through
    the heat map material (``through_material``), else Solid with attribute colors; False if there is
    no 3D view there."""
    space = _space_of(context)
    if space is None:
        return False
    sh = space.shading
    key = space.as_pointer()
    before = _SWITCHED.get(key, (None, sh.type, sh.color_type))[1:3]
    if through_material:
        sh.type = "MATERIAL"
    else:
        sh.type = "SOLID"
        sh.color_type = "VERTEX"
    _SWITCHED[key] = (obj.as_pointer(), *before, (sh.type, sh.color_type))
    return True


def _spaces():
    wm = bpy.context.window_manager
    for win in wm.windows:
        for area in win.screen.areas:
            for space in area.spaces:
                if space.type == "VIEW_3D":
                    yield space
    for screen in bpy.data.screens:
        for area in screen.areas:
            for space in area.spaces:
                if space.type == "VIEW_3D":
                    yield space


def restore(obj) -> bool:
    """Put back the shading of every view switched for ``obj`` (if the user did not change it since)."""
    mine = {k for k, v in _SWITCHED.items() if v[0] == obj.as_pointer()}
    if not mine:
        return False
    done = False
    for space in _spaces():
        key = space.as_pointer()
        if key in mine:
            _, typ, color, ours = _SWITCHED.pop(key)
            mine.discard(key)
            sh = space.shading
            if (sh.type, sh.color_type) == ours:  # the user did not change it since
                sh.type = typ
                sh.color_type = color
                done = True
    for key in mine:
        _SWITCHED.pop(key, None)
    return done
