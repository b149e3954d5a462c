# SPDX-License-Identifier: GPL-3.0-or-later
"""Place a decal by point, size and angle: ``mesh.surface_coords_place_decal``.

The decal's centre is the closest surface point of the 3D cursor (or of a given world location),
moved by ``offset`` along the surface; its corners are shot from there along geodesics (a
rectangle whose geodesic sides are exactly width x height, or a regular n-gon), as surface points
anywhere on the faces (:mod:`core.corners.placement`). Its coordinates give the UV map ``SurfaceDecal``
and the decal material in one step. Everything is in world space, so sizes are scene units
whatever the object's scale.

Redo-panel tweaks reuse what was computed: the mesh read and the cursor's snap are cached per
(geometry, location), the corners and coordinates per placement, so changing only the image,
flip or material settings costs no geodesics; size, rotation or offset re-place the corners and
recompute, starting from the last placement.
"""

import collections
import time

import bpy
import numpy as np
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    FloatVectorProperty,
    IntProperty,
    StringProperty,
)

from .. import core
from . import arguments, coords, decal_edge, materials, meshdata, names, operators, ownership, preferences
from .selection import UserError

_SKIP = {'SKIP_SAVE'}
PLACEMENT_PROP = names.PLACEMENT_PROP
CACHE_SIZE = 8
_SNAPS: "collections.OrderedDict" = collections.OrderedDict()
_PLACED: "collections.OrderedDict" = collections.OrderedDict()
_PLACERS: "collections.OrderedDict" = (
    collections.OrderedDict()
)  # geometry -> core.Placer (its regions, last solve)
stats = {"placed": 0, "reused": 0, "snapped": 0, "last_seconds": 0.0}  # counters: what a run placed or reused


def _remember(cache, key, value):
    cache[key] = value
    cache.move_to_end(key)
    while len(cache) > CACHE_SIZE:
        cache.popitem(last=False)


def clear_cache():
    _SNAPS.clear()
    _PLACED.clear()
    _PLACERS.clear()


def placer(geom):
    """The core.Placer of this geometry (kept across redo steps: the centre's region and the last
    rectangle's solution are reused, so a size or angle tweak starts next to its answer)."""
    key = geom.fingerprint()
    got = _PLACERS.get(key)
    if got is None:
        got = core.Placer(geom.vertices, geom.triangles)
        _PLACERS[key] = got
    _PLACERS.move_to_end(key)
    while len(_PLACERS) > 2:
        _PLACERS.popitem(last=False)
    return got


SHAPES = [
    (
        "RECTANGLE",
        "Rectangle",
        "A width x height rectangle whose geodesic sides are measured along the surface",
    ),
    ("POLYGON", "Regular Polygon", "A regular n-gon whose corners lie at half the width from the centre"),
]


def snap(geom, location, max_distance, what="the 3D cursor", hint=" (set Max Distance to allow more)"):
    """The closest surface point of a world location (cached per geometry and location); ``what``
    names what the user put there (the cursor, Location, a handle) in the refusal."""
    key = (geom.fingerprint(), tuple(round(float(x), 12) for x in location))
    got = _SNAPS.get(key)
    if got is None:
        got = core.closest_points(geom.vertices, geom.triangles, [location])
        _remember(_SNAPS, key, got)
        stats["snapped"] += 1
    if got.distance[0] > max_distance:
        raise UserError(
            f"Put {what} on the surface: it is {got.distance[0]:.4g} from the mesh, farther than "
            f"{max_distance:.4g}{hint}"
        )
    return got.points()[0]


def place(geom, center, shape, width, height, sides, rotation, offset, reference, exact=False, workers=1):
    """Corners (surface points), their coordinates and the centre actually used, for one placement
    (cached: the same placement on the same geometry is not recomputed)."""
    key = (
        geom.fingerprint(),
        center.face,
        center.barycentric,
        shape,
        round(width, 12),
        round(height, 12),
        int(sides),
        round(rotation, 12),
        tuple(round(float(o), 12) for o in offset),
        tuple(round(float(r), 9) for r in reference),
        bool(exact),
    )
    got = _PLACED.get(key)
    if got is not None:
        stats["reused"] += 1
        return got
    V, F = geom.vertices, geom.triangles
    pl = placer(geom)
    pl.workers = workers  # the rectangle's side measurements run on the pool too
    c = center
    off = np.asarray(offset, dtype=np.float64)
    if np.hypot(*off) > 0:
        # the offset is a geodesic step from the snapped point, in the decal's own axes
        ang = rotation + np.arctan2(off[1], off[0])
        c = pl.shoot(center, [ang], [float(np.hypot(*off))], reference=reference)[0]
    if shape == "RECTANGLE":
        corners = pl.rectangle(c, width, height, rotation, reference=reference)
    else:  # a regular n-gon: corners at half the width (exact)
        a = rotation + 2 * np.pi * np.arange(int(sides)) / int(sides)
        corners = pl.shoot(c, a, np.full(int(sides), width / 2), reference=reference)
    res = core.surface_coordinates(V, F, corners, exact=exact, workers=workers, outer_ring=2)
    got = (corners, res, c)
    _remember(_PLACED, key, got)
    stats["placed"] += 1
    return got


#: sizes tried, as fractions of the refused one, for the size that fits (each a whole placement)
FIT_SCALES = (0.75, 0.5, 0.35, 0.25)


def _size_text(x: float) -> float:
    """``x`` rounded down to 3 significant digits, as the number the message prints (and a script or
    the redo panel types back: the same float, so the placement it was checked with is reused)."""
    e = np.floor(np.log10(x)) - 2
    return float(f"{np.floor(x / 10.0**e) * 10.0**e:.3g}")


def fitting_size(
    geom, center, shape, width, height, sides, rotation, offset, reference, exact=False, workers=1
):
    """After a refusal: the largest of :data:`FIT_SCALES` times the decal's size that places here
    (corners and coordinates, checked by placing it), as (width, height), or None."""
    for s in FIT_SCALES:
        w, h = _size_text(s * width), _size_text(s * height)
        try:
            place(geom, center, shape, w, h, sides, rotation, offset, reference, exact, workers=workers)
        except (core.PolygonError, core.MeshError):
            continue
        return w, h
    return None


def decal_error_text(ex, fits=None) -> str:
    """A placement's refusal for the status bar: what to change about the decal first (its size, its
    place, or the mesh), then the engine's own words (which speak of corners and polygons). ``fits``:
    (width, height) that was placed here instead."""
    text = str(ex)
    text = text[:1].lower() + text[1:]
    size = f"at most {fits[0]:g} x {fits[1]:g} (that size fits here)" if fits else "smaller"
    if isinstance(ex, core.MeshError):
        return (
            f"Repair the mesh near the decal, or move the decal or make it {size} so that it stays away "
            f"from the defect: {text}"
        )
    return f"Make the decal {size} or move it: {text}"


def side_lengths(res):
    """Lengths of the polygon's geodesic sides (the exact polylines, world units)."""
    return [float(np.linalg.norm(np.diff(s, axis=0), axis=1).sum()) for s in res.sides]


class MESH_OT_surface_coords_place_decal(operators.SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Place a decal of an exact size, measured along the surface, at the 3D cursor or a given location"
    )
    bl_idname = "mesh.surface_coords_place_decal"
    bl_label = "Place Decal"
    reads_selection = False

    shape: EnumProperty(
        options=_SKIP, name="Shape", items=SHAPES, default="RECTANGLE", description="Outline of the decal"
    )
    checked = (
        ("sides", "whole", 3, 64),
        ("width", "length"),
        ("height", "length"),
        ("rotation", "angle"),
        ("offset", "vector"),
        ("location", "vector"),
        ("max_distance", "distance"),
        ("decal", "whole", -1),
    )
    sides: IntProperty(
        name="Corners", default=6, soft_min=3, soft_max=64, description="Corners of a regular polygon decal"
    )
    width: FloatProperty(
        name="Width",
        default=0.2,
        soft_min=1e-6,
        soft_max=10.0,
        subtype='DISTANCE',
        unit='LENGTH',
        description="Width of the decal measured along the surface (a regular polygon's diameter)",
    )
    height: FloatProperty(
        name="Height",
        default=0.2,
        soft_min=1e-6,
        soft_max=10.0,
        subtype='DISTANCE',
        unit='LENGTH',
        description="Height of the decal measured along the surface",
    )
    rotation: FloatProperty(
        options=_SKIP,
        name="Rotation",
        default=0.0,
        subtype='ANGLE',
        description="Angle of the decal about the surface normal, from the object's X axis",
    )
    offset: FloatVectorProperty(
        options=_SKIP,
        name="Offset",
        size=2,
        default=(0.0, 0.0),
        subtype='XYZ',
        unit='LENGTH',
        description="Move the decal along the surface, along its own width and height",
    )
    use_cursor: BoolProperty(
        options=_SKIP,
        name="At 3D Cursor",
        default=True,
        description="Place the decal at the 3D cursor, read once so that redo keeps the place "
        "(off: at Location)",
    )
    location: FloatVectorProperty(
        options=_SKIP,
        name="Location",
        size=3,
        default=(0.0, 0.0, 0.0),
        subtype='TRANSLATION',
        unit='LENGTH',
        description="World-space point where the decal goes, moved onto the closest point of the surface",
    )
    max_distance: FloatProperty(
        options=_SKIP,
        name="Max Distance",
        default=0.0,
        soft_min=0.0,
        subtype='DISTANCE',
        unit='LENGTH',
        description="Refuse a point farther than this from the surface "
        "(0: twice the decal's larger side, at least 5% of the object's size)",
    )
    exact: BoolProperty(
        options=_SKIP,
        name="Exact Directions",
        default=False,
        description="Shoot every geodesic onto its corner so that each direction is exact (slower)",
    )
    flip: BoolProperty(options=_SKIP, name="Flip", default=False, description="Mirror the decal")
    image_name: StringProperty(
        options=_SKIP, name="Image", default="", description="Image to show (empty: a generated color grid)"
    )
    image_path: StringProperty(
        options=_SKIP,
        name="Image File",
        subtype='FILE_PATH',
        default="",
        description="Image file to load when no image is chosen",
    )
    use_material: BoolProperty(
        options=_SKIP,
        name="Material",
        default=True,
        description="Show the image through decal copies of the object's materials",
    )
    decal: IntProperty(
        options=_SKIP,
        name="Decal",
        default=-1,
        soft_min=-1,
        description="Number of the decal to place again (-1: add a new decal and keep the others)",
    )
    handle: BoolProperty(
        options=_SKIP,
        name="Handle",
        default=False,
        description="Add an image Empty that moves, turns and scales the decal on the surface "
        "with G, R and S",
    )
    set_active: BoolProperty(
        options=_SKIP,
        name="Make UV Map Active",
        default=True,
        description="Make the decal's UV map the active one, for texture painting and the viewport",
    )

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "shape")
        if self.shape == "POLYGON":
            layout.prop(self, "sides")
            layout.prop(self, "width", text="Diameter")
        else:
            layout.prop(self, "width")
            layout.prop(self, "height")
        layout.prop(self, "rotation")
        layout.prop(self, "offset")
        layout.prop(self, "use_cursor")
        row = layout.row()
        row.active = not self.use_cursor
        row.prop(self, "location")
        layout.prop(self, "max_distance")
        layout.prop(self, "exact")
        layout.prop(self, "flip")
        operators.draw_decal_look(layout, self)
        layout.prop(self, "handle")
        layout.prop(self, "decal")

    def image(self, context):
        return operators.MESH_OT_surface_coords_decal.image(self, context)

    def run(self, context, progress):
        t0 = time.perf_counter()
        obj = context.active_object
        what = "the 3D cursor" if self.use_cursor else "Location"
        if self.use_cursor:
            # read once: the redo panel then re-places at the same point even if the cursor moves
            self.location = tuple(context.scene.cursor.location)
            self.use_cursor = False
        m = np.array(obj.matrix_world, dtype=np.float64)
        reference = m[:3, 0] if np.linalg.norm(m[:3, 0]) > 0 else np.array([1.0, 0.0, 0.0])
        img = None
        if self.use_material:
            img = self.image(context)
        res, notes, height = apply(
            context,
            obj,
            location=self.location,
            shape=self.shape,
            sides=self.sides,
            width=self.width,
            height=self.height,
            rotation=self.rotation,
            offset=self.offset,
            reference=reference,
            exact=self.exact,
            flip=self.flip,
            image=img,
            use_material=self.use_material,
            set_active=self.set_active,
            max_distance=self.max_distance,
            progress=progress,
            decal=None if self.decal < 0 else self.decal,
            what=what,
        )
        k = int(placement_of(obj.data)["decal"])
        self.decal = k  # the redo panel re-places this same decal
        if self.handle:
            from . import decal_handle

            decal_handle.make_handle(context, obj, img, k)
        self.created = []
        stats["last_seconds"] = time.perf_counter() - t0
        size = (
            f"{self.width:.4g} wide, {self.sides} corners"
            if self.shape == "POLYGON"
            else f"{self.width:.4g} x {height:.4g}"
        )
        self.report(
            {'INFO'},
            f"Decal {k} ({size}) on {len(res.vertices)} vertices"
            + (f" with image '{img.name}'" if img else "")
            + "".join(f"; {n}" for n in notes),
        )
        return {'FINISHED'}


def apply(
    context,
    obj,
    *,
    location,
    shape,
    sides,
    width,
    height,
    rotation,
    offset,
    reference,
    exact=False,
    flip=False,
    image=None,
    use_material=True,
    set_active=True,
    max_distance=0.0,
    progress=None,
    decal=None,
    rebuild_material=True,
    what="the 3D cursor",
):
    """Place decal number ``decal`` of ``obj`` (None: a new one; the others are left as they are) and
    write its UV map and masks, and the decal material of all its decals (``rebuild_material``; a
    decal with ``use_material`` has a layer in it); returns (coordinates, notes for the report, the
    height used). ``what`` put the decal at ``location`` (named when that is off the surface).
    Nothing is written when it raises."""
    progress = progress or (lambda f: None)
    sides = arguments.whole(sides, "sides", 3, 64)
    width = arguments.length(width, "width")
    if shape != "POLYGON":
        height = arguments.length(height, "height")
    rotation = arguments.angle(rotation, "rotation")  # a large one taken modulo 2 pi, as stored
    offset = arguments.vector(offset, "offset")
    location = arguments.vector(location, f"the location of {what}")
    reference = arguments.vector(reference, "the reference direction")
    max_distance = arguments.length(max_distance, "max_distance", allow_zero=True)
    me = obj.data
    recs = decals_of(me)
    k = int(decal) if decal is not None else min(set(range(len(recs) + 1)) - set(recs))
    uv_name, mask_name, has_name = names.decal_layers(k)
    ownership.claim(me, uv_name, mask_name, has_name, names.CORNER_ATTR)
    if me.uv_layers.get(uv_name) is None and len(me.uv_layers) >= names.MAX_UV_MAPS:
        raise UserError(
            f"Remove a decal (Remove Decal) or a UV map first: '{obj.name}' has {len(me.uv_layers)} UV "
            f"maps, Blender's most, and each placed decal needs its own"
        )
    geom = meshdata.Geometry(obj, context.evaluated_depsgraph_get())
    if len(geom.triangles) == 0:
        raise UserError(f"'{obj.name}' has no faces to place a decal on")
    height = width if shape == "POLYGON" else height
    limit = max_distance or max(2 * max(width, height), 0.05 * geom.size())
    cursor_like = what in ("the 3D cursor", "Location")
    center = snap(
        geom,
        np.array(location, dtype=np.float64),
        limit,
        what,
        " (set Max Distance to allow more)" if cursor_like else "",
    )
    reach = float(np.hypot(*offset))
    if reach > 0 and reach > placer(geom).extent(center):
        bound = placer(geom).extent(center)
        raise UserError(
            f"offset must be at most {bound:.4g} long (got {reach:.4g}): no two points of "
            f"'{obj.name}' are farther apart along its surface"
        )
    progress(0.1)
    try:
        corners, res, used_center = place(
            geom,
            center,
            shape,
            width,
            height,
            sides,
            rotation,
            offset,
            reference,
            exact,
            workers=preferences.get(context, "workers"),
        )
    except core.errors.CoincidentCornersError as ex:
        raise UserError(
            f"Make the decal larger: at {width:g} x {height:g} its corners fall on one point of the "
            f"mesh ({ex})"
        ) from None
    except core.errors.BeyondSurfaceError as ex:
        # no smaller size needs trying to say so (each try is a whole solve): the bound is the advice
        raise UserError(decal_error_text(ex)) from None
    except (core.PolygonError, core.MeshError) as ex:
        fits = fitting_size(
            geom,
            center,
            shape,
            width,
            height,
            sides,
            rotation,
            offset,
            reference,
            exact,
            workers=preferences.get(context, "workers"),
        )
        raise UserError(decal_error_text(ex, fits)) from None
    coords.check_encloses_a_vertex(geom, res.vertices, res.corners, corners, decal=True)
    progress(0.8)
    uv, has_uv = decal_edge.decal_uvs(
        geom.n_verts, geom.edges, res.vertices, res.weights, res.ring.vertices, res.ring.weights, flip=flip
    )
    known = np.zeros(geom.n_verts, bool)
    known[res.vertices] = True
    notes = []
    with operators.object_mode(obj):
        ownership.record(me, uv_name, mask_name, has_name)
        layer = meshdata.write_uv_map(me, uv_name, uv[meshdata.loop_vertices(me)])
        # the decal's own inside mask: the coordinates' mask (surface_coord_inside) belongs to the
        # stored polygon's computed coordinates, which a placement leaves alone
        meshdata.write_point_attribute(me, mask_name, "BOOLEAN", known)
        meshdata.write_point_attribute(me, has_name, "BOOLEAN", has_uv)
        if set_active:
            prev = ownership.activate_uv(me, layer)
            if prev and prev != uv_name:
                notes.append(f"'{uv_name}' is now the active UV map (was '{prev}')")
        record = {
            "shape": shape,
            "sides": int(sides),
            "width": float(width),
            "height": float(height),
            "rotation": float(rotation),
            "offset": [float(o) for o in offset],
            "location": [float(x) for x in location],
            "reference": [float(x) for x in reference],
            "flip": bool(flip),
            "exact": bool(exact),
            "center": [int(used_center.face)] + [float(b) for b in used_center.barycentric],
            "center_xyz": [float(x) for x in used_center.position(geom.vertices, geom.triangles)],
            "normal": [float(x) for x in _face_normal(geom, used_center.face)],
            "corners": [[int(p.face)] + [float(b) for b in p.barycentric] for p in corners],
            "corner_xyz": [float(x) for p in corners for x in p.xyz],
            "inside": int(len(res.vertices)),
            "fingerprint": geom.fingerprint(),
            "decal": k,
            "uv": uv_name,
            "mask": mask_name,
            "has_uv": has_name,
            "n": len(corners),
            "image": image.name if image is not None else "",
            "material": bool(use_material and image is not None),
        }
        recs[k] = record
        me[names.DECALS_PROP] = {str(j): r for j, r in sorted(recs.items())}
        me[PLACEMENT_PROP] = record
        if rebuild_material:
            notes += rebuild_decal_material(obj, recs, {k: image})
        # the decal's corners become the stored polygon (surface points, source Place Decal): Show, Colors,
        # Decal and Correspond work on it, and find its coordinates in the cache instead of recomputing
        coords.store_corners(obj, corners, "PLACEMENT")
    # the sides are traced when first drawn (Show), not for every placement and redo step
    coords.remember(
        coords.Coordinates(
            res.corners,
            res.vertices,
            res.weights,
            res.planar,
            res.tangent,
            None,
            geom.fingerprint(),
            geom.n_verts,
            res.exact,
            points=corners,
            ring_vertices=res.ring.vertices,
            ring_weights=res.ring.weights,
            trace_sides=lambda: res.sides,
        )
    )
    return res, notes, height


def _face_normal(geom, face):
    a, b, c = geom.vertices[geom.triangles[face]]
    n = np.cross(b - a, c - a)
    return n / (np.linalg.norm(n) or 1.0)


def placement_of(me):
    """The last placement stored on a mesh (dict) or None."""
    st = me.get(PLACEMENT_PROP)
    return st.to_dict() if hasattr(st, "to_dict") else None


def decals_of(me) -> dict:
    """Every placed decal of a mesh: {number: record} (the record as :func:`placement_of` gives it)."""
    st = me.get(names.DECALS_PROP)
    if st is None or not hasattr(st, "to_dict"):
        last = placement_of(me)  # a file from before several decals
        return {} if last is None else {int(last.get("decal", 0)): last}
    return {int(k): v for k, v in st.to_dict().items()}


def decal_record(me, k):
    return decals_of(me).get(int(k))


def material_layers(recs, images=None) -> list:
    """The decal material's layers ((image, UV map, mask, shape), see ``materials.build_decal_material``)
    of the decals in ``recs`` that show an image, in decal order (a later decal lies over an earlier
    one where they overlap). ``images``: {decal: image} for images not looked up by name."""
    images = images or {}
    layers = []
    for j, r in sorted(recs.items()):
        img = images.get(j) or bpy.data.images.get(r.get("image", ""))
        if r.get("material") and img is not None:
            uv_name, _, has_name = names.decal_layers(j)
            layers.append(
                (
                    img,
                    r.get("uv", uv_name),
                    r.get("has_uv", has_name),
                    (int(r.get("n", len(r.get("corners", [])))), 0.0, bool(r.get("flip")), 1.0),
                )
            )
    return layers


def forget_decal(obj, k):
    """Drop placed decal ``k``'s record and handle (its layers were taken over: Surface Decal writes
    decal 0's UV map from the stored polygon)."""
    me = obj.data
    recs = decals_of(me)
    if k not in recs:
        return
    del recs[k]
    me[names.DECALS_PROP] = {str(j): r for j, r in sorted(recs.items())}
    last = placement_of(me)
    if last is not None and int(last.get("decal", 0)) == k:
        del me[PLACEMENT_PROP]
    from . import decal_handle

    decal_handle._remove_handle(obj, k)


def rebuild_decal_material(obj, recs, images=None, drop=()):
    """The decal material of ``obj`` with a layer for every decal in ``recs`` that shows an image, and
    Surface Decal's layer (decal 0 from the stored polygon) unless a placed decal 0 replaced it or its
    UV map is in ``drop``; removed when none is left. Returns notes for the report."""
    # Surface Decal's layer has no record to rebuild it from: it is taken as the material shows it
    # (a material from before the layers were tagged shows none, and the layer goes as it did then)
    kept = [
        lay
        for lay in materials.shown_layers(obj)
        if lay[1] == names.DECAL_UV
        and 0 not in recs
        and lay[1] not in drop
        and obj.data.uv_layers.get(lay[1]) is not None
    ]
    layers = kept + material_layers(recs, images)
    if not layers:
        materials.remove_decal(obj)
        return []
    return materials.apply_decal(obj, None, layers=layers)[1]


def last_decal(me):
    """The number of the decal placed last (the last placement, else the highest number), or None."""
    recs = decals_of(me)
    last = placement_of(me)
    if last is not None and int(last.get("decal", 0)) in recs:
        return int(last.get("decal", 0))
    return max(recs) if recs else None


def _numbers(ks) -> str:
    ks = [str(k) for k in sorted(ks)]
    return ks[0] if len(ks) == 1 else ", ".join(ks[:-1]) + " or " + ks[-1]


def _stores_polygon_of(me, rec) -> bool:
    """Whether the stored polygon is this placement's corners (Place Decal stored it, nothing since)."""
    st = me.get(names.CORNER_POINTS_PROP)
    if st is None or me.get(names.POLYGON_SOURCE_PROP) != "PLACEMENT":
        return False
    try:
        stored = np.asarray(list(st["points"]), np.float64)
    except (KeyError, TypeError, ValueError):
        return False
    return np.array_equal(stored, np.asarray(rec.get("corners", []), np.float64).ravel())


def remove_decal(obj, k=None):
    """Remove placed decal ``k`` of ``obj`` (None: the last placed): its UV map and masks (when ours),
    record, handle and material layer; the other decals stay bit for bit. Returns (k, report text).
    Raises UserError, nothing written, when there is no such decal."""
    me = obj.data
    recs = decals_of(me)
    if k is None:
        k = last_decal(me)
    if not recs:
        raise UserError(f"Place a decal first: '{obj.name}' has no placed decal to remove")
    if k not in recs:
        raise UserError(f"Pick decal {_numbers(recs)}: '{obj.name}' has no decal {k}")
    rec = recs.pop(k)
    uv_name, mask_name, has_name = names.decal_layers(k)
    uv_name, mask_name, has_name = (
        rec.get("uv", uv_name),
        rec.get("mask", mask_name),
        rec.get("has_uv", has_name),
    )
    said, notes = [], []
    uvs = me.uv_layers
    active = uvs.active.name if uvs.active is not None else ""
    render = next((u.name for u in uvs if u.active_render), "")
    with operators.object_mode(obj):
        for name in (uv_name, mask_name, has_name):
            if ownership.remove_ours(me, name):
                said.append(f"'{name}'")
            elif me.attributes.get(name) is not None:
                notes.append(f"'{name}' is yours (not made by Surface Coords) and stays")
        forget_decal(obj, k)  # its record (and the last placement, if it was this one) and handle
        if rec.get("material") or any(lay[1] == uv_name for lay in materials.shown_layers(obj)):
            notes += rebuild_decal_material(obj, recs, drop={uv_name})
        # whatever Blender makes active or render when a layer goes: the ones that were stay so
        if uvs.get(active) is not None:
            uvs.active = uvs[active]
        elif active:  # the removed map was active: the user's own map, as before ours
            back = ownership.give_back_uv(me)
            if back:
                notes.append(f"'{back}' is the active UV map again")
        if uvs.get(render) is not None:
            uvs[render].active_render = True
    if _stores_polygon_of(me, rec):
        # The stored polygon is what Compute, Show, Colors, Surface Decal and Correspond work on, not
        # part of the decal: it stays, and so do coordinates computed on it (still right for it, and
        # Colors or Correspond results may have been made from them). Clear or Set Polygon replaces it.
        notes.append(
            f"the stored polygon is still decal {k}'s corners (Show, Colors, Decal use it; "
            "Set Polygon or Clear replaces it)"
        )
    left = (
        f"decals {', '.join(str(j) for j in sorted(recs))} stay"
        if len(recs) > 1
        else (f"decal {next(iter(recs))} stays" if recs else "no decal left")
    )
    text = (
        f"Decal {k} removed from '{obj.name}'"
        + (f" ({', '.join(said)})" if said else "")
        + f"; {left}"
        + "".join(f"; {n}" for n in notes)
    )
    return k, text


class MESH_OT_surface_coords_remove_decal(operators.SurfaceCoordsOperator, bpy.types.Operator):
    bl_description = (
        "Remove one placed decal with its UV map, masks, material layer and handle, keeping the others"
    )
    bl_idname = "mesh.surface_coords_remove_decal"
    bl_label = "Remove Decal"
    reads_selection = False
    needs_geodesics = False

    checked = (("decal", "whole", -1),)
    decal: IntProperty(
        options=_SKIP,
        name="Decal",
        default=-1,
        soft_min=-1,
        description="Number of the decal to remove, as listed in the Place Decal panel (-1: the one placed last)",
    )

    def run(self, context, progress):
        obj = context.active_object
        k, text = remove_decal(obj, None if self.decal < 0 else self.decal)
        self.decal = k  # the redo panel removes this same decal
        self.report({'INFO'}, text)
        return {'FINISHED'}


class VIEW3D_PT_surface_coords_placement(bpy.types.Panel):
    """Where the decal came from: the last placement (centre, size, angle) and its button."""

    bl_label = "Place Decal"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Surface Coords"
    bl_parent_id = "VIEW3D_PT_surface_coords"

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == "MESH"

    def draw(self, context):
        layout = self.layout
        obj = context.active_object
        layout.operator(
            MESH_OT_surface_coords_place_decal.bl_idname, text="Place Decal at 3D Cursor", icon='PIVOT_CURSOR'
        )
        recs = decals_of(obj.data)
        if not recs:
            layout.label(text="No decal placed by size yet")
            return
        for k, st in sorted(recs.items()):
            col = layout.column(align=True)
            row = col.row(align=True)
            if st.get("shape") == "POLYGON":
                row.label(text=f"Decal {k}: {st.get('sides')}-gon, {st.get('width', 0):.4g} wide")
            else:
                row.label(text=f"Decal {k}: {st.get('width', 0):.4g} x {st.get('height', 0):.4g}")
            row.operator(MESH_OT_surface_coords_remove_decal.bl_idname, text="", icon='X').decal = k
            col.label(
                text=f"Rotation {np.degrees(st.get('rotation', 0.0)):.1f} deg, {st.get('inside', 0)} vertices, "
                f"UV map '{st.get('uv', names.DECAL_UV)}'"
            )
            loc = st.get("location", [0, 0, 0])
            col.label(text="At ({:.3g}, {:.3g}, {:.3g}), corners on faces".format(*loc))


classes = (
    MESH_OT_surface_coords_place_decal,
    MESH_OT_surface_coords_remove_decal,
    VIEW3D_PT_surface_coords_placement,
)
