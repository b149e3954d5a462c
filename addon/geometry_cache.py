# SPDX-License-Identifier: GPL-3.0-or-later
"""A mesh object's :class:`.meshdata.Geometry` kept while its mesh does not change.

A live decal handle reads its object's geometry at every rest and again for the write: on a large
mesh a full read (the loop triangles, their copy to NumPy) costs far more than the check that
nothing changed. The check compares, by bulk copies of the mesh's own arrays, everything the
geometry is made of: the vertex positions, the face corners' vertices and edges, the edges, the
face count and the world matrix. An object whose shape the viewport changes (shape keys, modifiers)
is always read again: its shown shape cannot be compared without evaluating it. A live decal's
exact update checks with :func:`is_current` that the mesh its job worked on is still the one shown
before it writes the job's arrays. Main thread only.
"""

import numpy as np

from . import meshdata

_KEPT = {}  # object pointer -> (what the geometry was read from, the Geometry); one object at a time


def _array(me, name, dtype, width, count):
    a = me.attributes.get(name)
    if a is None or len(a.data) != count:
        return None
    out = np.empty(count * width, dtype)
    a.data.foreach_get("value", out)
    return out


def _key(obj):
    """What the geometry of ``obj`` is made of, or None when it cannot be read in bulk (then never kept)."""
    me = obj.data
    if me.shape_keys is not None or any(m.show_viewport for m in obj.modifiers):
        return None
    parts = (
        meshdata.positions(me),
        _array(me, ".corner_vert", np.int32, 1, len(me.loops)),
        _array(me, ".corner_edge", np.int32, 1, len(me.loops)),
        _array(me, ".edge_verts", np.int32, 2, len(me.edges)),
    )
    if any(p is None for p in parts):
        return None
    counts = np.array([len(me.vertices), len(me.loops), len(me.edges), len(me.polygons)])
    return (*parts, counts, np.array(obj.matrix_world, np.float64))


def _same(a, b) -> bool:
    return all(x.shape == y.shape and np.array_equal(x, y) for x, y in zip(a, b))


def read(obj, depsgraph=None) -> meshdata.Geometry:
    """The geometry of ``obj`` as the viewport shows it: the kept one when its mesh and place did not
    change since it was read, else read now (and kept); raises as :class:`.meshdata.Geometry` does."""
    key = _key(obj)
    if key is not None:
        got = _KEPT.get(obj.as_pointer())
        if got is not None and _same(got[0], key):
            got[1].obj = obj  # the same data; the object's Python wrapper may be a new one (undo)
            return got[1]
    geom = meshdata.Geometry(obj, depsgraph)
    _KEPT.clear()
    if key is not None:
        _KEPT[obj.as_pointer()] = (key, geom)
    return geom


def forget() -> None:
    """Drop the kept geometry (a new file, or the add-on unregistered)."""
    _KEPT.clear()


def is_kept(obj, geom) -> bool:
    """Whether ``geom`` is the geometry kept for ``obj`` (as :func:`read` last returned it)."""
    got = _KEPT.get(obj.as_pointer())
    return got is not None and got[1] is geom


def is_current(obj, geom) -> bool:
    """Whether ``geom`` is kept for ``obj`` and its mesh and place are still what it was read from
    (the check :func:`read` makes, without reading anything again when they are not)."""
    key = _key(obj)
    got = _KEPT.get(obj.as_pointer())
    return key is not None and got is not None and got[1] is geom and _same(got[0], key)


def kept(obj):
    """The geometry kept for ``obj`` checked only cheaply (its counts, world matrix, no shape keys or
    modifiers shown), or None: for a caller that checks it with :func:`is_current` before anything
    computed from it is written (and :func:`forget` s it when it was not)."""
    got = _KEPT.get(obj.as_pointer())
    me = obj.data
    if got is None or me.shape_keys is not None or any(m.show_viewport for m in obj.modifiers):
        return None
    counts = np.array([len(me.vertices), len(me.loops), len(me.edges), len(me.polygons)])
    if not _same(got[0][-2:], (counts, np.array(obj.matrix_world, np.float64))):
        return None
    got[1].obj = obj
    return got[1]
