# SPDX-License-Identifier: GPL-3.0-or-later
"""Glue between the mesh and :mod:`core`: resolve the polygon, compute or reuse coordinates, store them.

Computed coordinates are kept in two places: on the mesh (attributes + the ``surface_coords`` state, with
a checksum of the geometry they were computed on and one of the attributes themselves, so an edit of
either is detected), and in a small in-memory cache keyed by geometry checksum, corners and settings.
The cache outlives undo steps: a redo-panel tweak of Decal or Colors (the operator is undone and run
again) finds its coordinates there instead of recomputing them.
"""

import numpy as np

from .. import core
from . import cache, meshdata, names, ownership, selection
from .errors import UserError

#: coordinates computed lately, by (geometry, corners, settings): redo steps and Show reuse them
CACHE = cache.Recent(4)
stats = {"computed": 0, "cache_hits": 0}  # counters: whether a run computed or reused (the redo cache)


def corner_key(corners) -> tuple:
    """A hashable key of a corner list: vertex indices, or surface points (face, barycentrics)."""
    out = []
    for c in corners:
        if isinstance(c, (int, np.integer)):
            out.append(int(c))
        else:
            out.append((int(c.face),) + tuple(round(float(b), 12) for b in c.barycentric))
    return tuple(out)


def _state_corners(corners):
    """(state key, value) recording which polygon coordinates were computed for."""
    if selection.is_points(corners):
        return "corner_points", [float(x) for c in corners for x in (c.face, *c.barycentric)]
    return "corner_list", [int(c) for c in corners]


def state_matches(st, corners) -> bool:
    """Whether the stored state ``st`` was computed for ``corners``."""
    if st is None:
        return False
    k, want = _state_corners(corners)
    got = st.get(k)
    if got is None:
        return False
    got = list(got)
    if k == "corner_list":
        return got == want
    return len(got) == len(want) and bool(np.allclose(got, want, rtol=0.0, atol=1e-12))


def corner_values(res, geom, base: np.ndarray) -> np.ndarray:
    """(n, w) per-vertex values ``base`` (M, w) read at the polygon's corners: a vertex's own value, or
    interpolated linearly on the face a surface-point corner lies on."""
    if res.points is None:
        return base[res.corners]
    out = []
    for c in res.points:
        if isinstance(c, (int, np.integer)):
            out.append(base[int(c)])
        else:
            out.append(np.asarray(c.barycentric) @ base[geom.triangles[int(c.face)]])
    return np.asarray(out, np.float64)


class Coordinates:
    """Coordinates of one polygon on one mesh (dense per-vertex arrays ready to write).

    ``corners`` (n,) the vertex of every corner (-1 for a corner on a face); ``points`` the polygon's
    corners as given when they are surface points (else None). ``sides``: n polylines (k_i, 3) in
    world space, side i from corner i to corner i + 1, or None when not known; ``trace_sides``: a
    callable returning them, called once when they are first asked for (tracing costs a geodesic path
    per side, so a placement leaves it until the sides are drawn)."""

    @classmethod
    def of_core(cls, res, geom, corners, planar, tangent, exact, sides=None, trace_sides=None):
        """From core's result ``res`` for ``corners`` on ``geom``; ``sides``: the traced polylines, or None
        with ``trace_sides`` tracing them when they are first asked for."""
        return cls(
            res.corners,
            res.vertices,
            res.weights,
            planar,
            tangent,
            sides,
            geom.fingerprint(),
            geom.n_verts,
            exact,
            points=list(corners) if selection.is_points(corners) else None,
            ring_vertices=res.ring.vertices,
            ring_weights=res.ring.weights,
            trace_sides=trace_sides,
        )

    def __init__(
        self,
        corners,
        vertices,
        weights,
        planar,
        tangent,
        sides,
        fingerprint,
        n_verts,
        exact=False,
        points=None,
        ring_vertices=None,
        ring_weights=None,
        trace_sides=None,
    ):
        #: the ring of vertices just outside (core's outer_ring): (k,) and (k, n); None when not known
        #: (state written before the ring was kept)
        self.ring_vertices = None if ring_vertices is None else np.asarray(ring_vertices, np.int64)
        self.ring_weights = (
            None if ring_weights is None else np.asarray(ring_weights, np.float64).reshape(-1, len(corners))
        )
        self.corners = np.asarray(corners, np.int64)
        self.points = None if points is None else list(points)
        self.vertices = np.asarray(vertices, np.int64)
        self.weights = np.asarray(weights, np.float64)
        self.planar = planar
        self.tangent = tangent
        self.exact = bool(exact)
        self.traced_sides = sides  # the sides known so far (None: not traced yet)
        self._trace_sides = trace_sides
        self.fingerprint = fingerprint
        self.n_verts = n_verts

    @property
    def n(self):
        return len(self.corners)

    @property
    def sides_known(self) -> bool:
        """Whether the sides are known or can be traced (without tracing them)."""
        return bool(self.traced_sides) or self._trace_sides is not None

    @property
    def sides(self):
        """The sides (see the class), traced now if they are not known yet and can be; None when they
        cannot be known. A core error while tracing propagates (and is raised again on the next ask)."""
        if not self.traced_sides and self._trace_sides is not None:
            self.traced_sides = [np.asarray(s, np.float64).reshape(-1, 3) for s in self._trace_sides()]
            self._trace_sides = None
        return self.traced_sides

    @property
    def polygon(self):
        """The corners as the polygon is stored: surface points, or vertex indices."""
        return self.points if self.points is not None else self.corners

    def inside_mask(self):
        m = np.zeros(self.n_verts, bool)
        m[self.vertices] = True
        return m

    def dense(self, i):
        out = np.zeros(self.n_verts, np.float64)
        out[self.vertices] = self.weights[:, i]
        return out

    def key(self):
        return _key(self.fingerprint, self.polygon, self.planar, self.tangent, self.exact)

    def reordered(self, order):
        """The same coordinates for the corners taken in ``order`` (a rotation and/or reversal)."""
        order = np.asarray(order, np.int64)
        new = self.corners[order]
        sides, trace = None, None
        if self.traced_sides:
            sides = _reordered_sides(self.traced_sides, order)
        elif self.sides_known:

            def trace():
                return _reordered_sides(self.sides, order)

        points = None if self.points is None else [self.points[i] for i in order]
        return Coordinates(
            new,
            self.vertices,
            self.weights[:, order],
            self.planar,
            self.tangent,
            sides,
            self.fingerprint,
            self.n_verts,
            self.exact,
            points=points,
            ring_vertices=self.ring_vertices,
            ring_weights=None if self.ring_weights is None else self.ring_weights[:, order],
            trace_sides=trace,
        )


def _reordered_sides(sides, order):
    """The n sides (side i from corner i to i + 1) of the polygon whose corners are taken in ``order``."""
    n = len(order)
    # by position: surface points have no vertex
    by_ends = {(i, (i + 1) % n): s for i, s in enumerate(sides)}
    out = []
    for j in range(n):
        a, b = int(order[j]), int(order[(j + 1) % n])
        s = by_ends.get((a, b))
        out.append(s if s is not None else by_ends[(b, a)][::-1].copy())
    return out


def _key(fingerprint, corners, planar, tangent, exact):
    return (fingerprint, corner_key(corners), planar, tangent, bool(exact))


def remember(res):
    """Put freshly computed coordinates into the cache (main thread)."""
    CACHE.put(res.key(), res)


def clear_cache():
    CACHE.clear()


def stored_or_error(obj, geom=None):
    """The polygon stored on ``obj`` (Object Mode): vertex indices, or surface points (from locations or
    a placed decal); a UserError saying how to make one when there is none."""
    corners = selection.stored_corners(obj.data)
    if corners is None:
        raise UserError(
            f"Select the polygon's corners first: '{obj.name}' has no polygon yet; " + selection.HOW_TO_SELECT
        )
    if geom is not None and selection.is_points(corners):
        bad = [k for k, c in enumerate(corners) if not 0 <= c.face < len(geom.triangles)]
        if bad:
            raise UserError(
                f"Give the polygon again: stored corner {bad[0]} lies on a face the mesh no longer has"
            )
    return corners


def compute(geom, corners, planar, tangent, progress=None, exact=False, workers=1):
    """Coordinates for ``corners`` on ``geom``: from the cache when these settings were computed before."""
    got = cached(geom, corners, planar, tangent, exact)
    if got is not None:
        return got
    out = compute_uncached(geom, corners, planar, tangent, progress, exact=exact, workers=workers)
    remember(out)
    return out


def cached(geom, corners, planar, tangent, exact=False):
    """The cached coordinates for these settings, or None (main thread: the cache is not locked)."""
    key = _key(geom.fingerprint(), corners, planar, tangent, exact)
    got = CACHE.get(key)
    if got is not None and got.n_verts == geom.n_verts:
        stats["cache_hits"] += 1
        return got
    return None


def compute_uncached(geom, corners, planar, tangent, progress=None, exact=False, workers=1):
    """Run core on ``geom``'s arrays (no bpy: a modal job calls this in its thread); not cached yet."""
    res = core.surface_coordinates(
        geom.vertices,
        geom.triangles,
        corners,
        planar=planar,
        tangent=tangent,
        progress=progress,
        exact=exact,
        workers=workers,
        outer_ring=2,
    )
    stats["computed"] += 1
    check_encloses_a_vertex(geom, res.vertices, res.corners, corners)
    sides = [np.asarray(s, np.float64).reshape(-1, 3) for s in res.sides]
    return Coordinates.of_core(res, geom, corners, planar, tangent, exact, sides=sides)


def edge_length_near(geom, corners) -> float:
    """Median edge length (world units) of the triangles the corners lie on or touch (no bpy; the
    median, so that the diagonals splitting quads into triangles do not count)."""
    if selection.is_points(corners):
        tri = geom.triangles[[int(c.face) for c in corners]]
    else:
        tri = geom.triangles[np.isin(geom.triangles, np.asarray(corners, np.int64)).any(1)]
    if len(tri) == 0:
        return 0.0
    X = geom.vertices[tri]
    return float(np.median(np.linalg.norm(X - np.roll(X, 1, axis=1), axis=2)))


def check_encloses_a_vertex(geom, vertices, corner_vertices, corners, decal=False) -> None:
    """Refuse (UserError) a polygon whose inside ``vertices`` holds no mesh vertex besides its own
    corners (``corner_vertices``: each corner's vertex, -1 for one on a face; ``corners`` as given):
    its coordinates would be the corners' alone, so a decal or heat map would show nothing while
    reporting success (the mesh is too coarse for the polygon). No bpy (runs in a job's thread)."""
    if len(np.setdiff1d(np.asarray(vertices, np.int64), np.asarray(corner_vertices, np.int64))):
        return
    edge = f"; the mesh's edges there are about {edge_length_near(geom, corners):.3g} long"
    if decal:
        raise UserError(
            "The decal covers no vertex: subdivide or make it larger (a decal shows through the "
            f"vertices it covers{edge}); nothing was written"
        )
    raise UserError(
        "Pick corners farther apart or subdivide the mesh: the polygon encloses no vertex besides "
        f"its corners, so there is nothing to give coordinates to{edge}; nothing was written"
    )


def state(me):
    st = me.get(names.STATE_PROP)
    if st is None or not hasattr(st, "get"):
        return None
    return st


def attribute_checksum(me, n):
    """Checksum of our coordinate and inside attributes as stored (None if one is missing or not ours)."""
    arrays = []
    for name in [names.INSIDE_ATTR] + [names.coord_attr(i) for i in range(n)]:
        if not ownership.is_ours(me, name):
            return None
        got = meshdata.read_attribute(me, name)
        if got is None:
            return None
        arrays.append(got[0])
    return meshdata.checksum(*arrays)


def load(obj, geom, corners):
    """The stored coordinates, if they were computed for these corners on this very geometry and the
    attributes are still as written."""
    me = obj.data
    st = state(me)
    if st is None or st.get("fingerprint") != geom.fingerprint() or st.get("corners") != len(corners):
        return None
    if not state_matches(st, corners):
        return None
    stored = selection.stored_corners(me)
    if stored is None or corner_key(stored) != corner_key(corners):
        return None
    if st.get("checksum") != attribute_checksum(me, len(corners)):
        return None  # someone wrote into our attributes: do not trust them
    inside = meshdata.read_attribute(me, names.INSIDE_ATTR)
    vi = np.flatnonzero(inside[0].ravel())
    cols = [
        meshdata.read_attribute(me, names.coord_attr(i))[0].ravel()[vi].astype(np.float64)
        for i in range(len(corners))
    ]
    sides = None
    flat, lens = st.get("sides"), st.get("side_lengths")
    if flat is not None and lens is not None:
        flat = np.asarray(list(flat), np.float64).reshape(-1, 3)
        sides = np.split(flat, np.cumsum(list(lens))[:-1])
    points = list(corners) if selection.is_points(corners) else None
    vert = st.get("corner_vertices")
    vert = [int(v) for v in vert] if vert is not None and points is not None else corners
    ring_v, ring_w = st.get("ring"), st.get("ring_weights")
    if ring_v is not None and ring_w is not None:
        ring_v, ring_w = np.asarray(list(ring_v), np.int64), np.asarray(list(ring_w), np.float64)
        if ring_w.size != len(ring_v) * len(corners) or (len(ring_v) and ring_v.max() >= geom.n_verts):
            ring_v = ring_w = None
    return Coordinates(
        vert,
        vi,
        np.stack(cols, 1),
        st.get("planar"),
        st.get("tangent"),
        sides,
        geom.fingerprint(),
        geom.n_verts,
        st.get("exact", False),
        points=points,
        ring_vertices=ring_v,
        ring_weights=ring_w,
    )


def ensure(obj, geom, corners, planar, tangent, progress=None, workers=1):
    """Reuse the stored (or cached) coordinates when valid for (corners, planar, tangent), else compute.

    Returns (coordinates, fresh): ``fresh`` when they still have to be written on the mesh.
    """
    got = load(obj, geom, corners)
    if (
        got is not None
        and (planar is None or got.planar == planar)
        and (tangent is None or got.tangent == tangent)
    ):
        return got, False
    st = state(obj.data)
    same_polygon = state_matches(st, corners)
    planar = planar or (st.get("planar") if st else None) or "mean_value"
    tangent = tangent or (st.get("tangent") if st else None) or "project"
    exact = bool(st.get("exact", False)) if same_polygon else False
    return compute(geom, corners, planar, tangent, progress, exact=exact, workers=workers), True


def layers_written(n, points=False):
    return (
        ([] if points else [names.CORNER_ATTR])
        + [names.INSIDE_ATTR]
        + [names.coord_attr(i) for i in range(n)]
    )


def check_writable(me, n):
    """Refuse before anything is written if one of the layers ``write`` needs is the user's."""
    ownership.claim(me, *layers_written(n))


def write(obj, coords, source=None):
    """Store corners, coordinates, inside flags and the state on the mesh (Object Mode only); ``source``
    where the polygon came from (a key of ``selection.SOURCES``; None: as stored before)."""
    me = obj.data
    check_writable(me, coords.n)
    ownership.record(me, *layers_written(coords.n, coords.points is not None))
    store_corners(obj, coords.polygon, source)
    for i in range(coords.n):
        meshdata.write_point_attribute(me, names.coord_attr(i), "FLOAT", coords.dense(i))
    for k, name in meshdata.coordinate_attribute_names(me):
        if k >= coords.n:
            ownership.remove_ours(me, name)
    meshdata.write_point_attribute(me, names.INSIDE_ATTR, "BOOLEAN", coords.inside_mask())
    key, value = _state_corners(coords.polygon)
    st = {
        "corners": coords.n,
        key: value,
        "corner_vertices": [int(c) for c in coords.corners],
        "planar": coords.planar,
        "tangent": coords.tangent,
        "exact": coords.exact,
        "inside": int(len(coords.vertices)),
        "fingerprint": coords.fingerprint,
        "checksum": attribute_checksum(me, coords.n),
    }
    if coords.ring_vertices is not None:
        # the outer ring's coordinates (decal UVs across the sides): not attributes of their own, the
        # coordinate attributes stay 0 outside the polygon
        st["ring"] = [int(v) for v in coords.ring_vertices]
        st["ring_weights"] = coords.ring_weights.ravel().tolist()
    if coords.traced_sides:  # stored when known (a placement's are traced only when drawn)
        st["sides"] = np.concatenate(coords.traced_sides).ravel().tolist()
        st["side_lengths"] = [int(len(s)) for s in coords.traced_sides]
    me[names.STATE_PROP] = st
    remember(coords)


def store_corners(obj, corners, source=None):
    """Store the polygon: vertex corners in ``surface_coord_corner``, surface points in the mesh's
    ``surface_coords_corner_points`` (face, barycentrics; the corner attribute is removed then, so one
    polygon is stored at a time). ``source``: a key of ``selection.SOURCES`` (None: keep the stored one
    when it is of the same kind)."""
    me = obj.data
    points = selection.is_points(corners)
    if source is None:
        cur = selection.polygon_source(me)
        kind = ("LOCATIONS", "PLACEMENT") if points else ("SELECTION", "VERTICES")
        source = cur if cur in kind else kind[0]
    ownership.claim(me, names.CORNER_ATTR)
    if points:
        ownership.remove_ours(me, names.CORNER_ATTR)
        me[names.CORNER_POINTS_PROP] = {
            "points": [float(x) for c in corners for x in (c.face, *c.barycentric)],
            "topology": selection.topology_key(me),
        }
        if names.POLYGON_PROP in me:
            del me[names.POLYGON_PROP]
    else:
        ownership.record(me, names.CORNER_ATTR)
        meshdata.write_point_attribute(
            me, names.CORNER_ATTR, "INT", selection.corner_attribute_values(len(me.vertices), corners)
        )
        me[names.POLYGON_PROP] = [int(c) for c in corners]
        if names.CORNER_POINTS_PROP in me:
            del me[names.CORNER_POINTS_PROP]
    me[names.POLYGON_SOURCE_PROP] = source
