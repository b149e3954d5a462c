# SPDX-License-Identifier: GPL-3.0-or-later
"""Place a decal by point, size and angle: ``mesh.surface_coords_place_decal``.

The decal's center is the closest surface point of the 3D cursor (or of a given world location),
moved by ``offset`` along the surface; its corners are shot from there along geodesics (a
rectangle whose geodesic sides are exactly width x height, or a regular n-gon), as surface points
anywhere on the faces (:mod:`.placing`). Its coordinates give the decal's UV map and the decal
material in one step. Everything is in world space, so sizes are scene units whatever the object's
scale.
"""

import time

import bpy
import numpy as np
from bpy.props import BoolProperty, FloatVectorProperty, IntProperty

from ... import core
from .. import arguments, coords, geometry_cache, meshdata, names, ownership
from ..errors import UserError
from ..outputs import decal_edge, decal_handle, decal_records, mesh_decal
from . import decal_image, placing
from .base import SCRIPT_ONLY, SKIP, SurfaceCoordsOperator, exact_directions_prop
from .decal_look import DecalLook, draw_look
from .decal_shape import DecalShape, MaxDistance, draw_max_distance


class MESH_OT_surface_coords_place_decal(
    decal_image.FileSelect, DecalShape, MaxDistance, DecalLook, SurfaceCoordsOperator, bpy.types.Operator
):
    bl_description = (
        "Place a decal of an exact size, measured along the surface, at the 3D cursor or a given location"
    )
    bl_idname = "mesh.surface_coords_place_decal"
    bl_label = "Place Decal"
    reads_selection = False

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
    offset: FloatVectorProperty(
        options=SKIP,
        name="Offset",
        size=2,
        default=(0.0, 0.0),
        subtype='XYZ',
        unit='LENGTH',
        description="Move the decal along the surface, along its own width and height",
    )
    use_cursor: BoolProperty(
        options=SKIP,
        name="At 3D Cursor",
        default=True,
        description="Place the decal at the 3D cursor, read once so that redo keeps the place "
        "(off: at Location)",
    )
    location: FloatVectorProperty(
        options=SKIP,
        name="Location",
        size=3,
        default=(0.0, 0.0, 0.0),
        subtype='TRANSLATION',
        unit='LENGTH',
        description="World-space point where the decal goes, moved onto the closest point of the surface",
    )
    cursor_read: BoolProperty(
        options=SCRIPT_ONLY,
        name="Cursor Read",
        default=False,
        description="Location holds the 3D cursor as the first run read it (a redo places there again)",
    )
    exact: exact_directions_prop("slower")
    decal: IntProperty(
        options=SCRIPT_ONLY,
        name="Decal",
        default=-1,
        soft_min=-1,
        description="Number of the decal to place again (-1: add a new decal and keep the others)",
    )
    handle: BoolProperty(
        options=SKIP,
        name="Control Empty",
        default=False,
        description="Add an image Empty that moves, turns and scales the decal on the surface "
        "with G, R and S",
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
        draw_max_distance(layout, self)
        layout.prop(self, "exact")
        layout.prop(self, "flip")
        layout.prop(self, "output")
        if self.output == "MESH":
            layout.prop_search(self, "image_name", bpy.data, "images")
            layout.prop(self, "image_path")
        else:
            draw_look(layout, self)
        layout.prop(self, "handle")

    def invoke(self, context, event):
        return decal_image.invoke(self, context, event)

    def run(self, context, progress):
        t0 = time.perf_counter()
        decal_image.take_picked_file(self)
        obj = context.active_object
        what = "the 3D cursor" if self.use_cursor else "Location"
        if self.use_cursor and not self.cursor_read:
            # read once: the redo panel then re-places at the same point even if the cursor moves
            self.location = tuple(context.scene.cursor.location)
            self.cursor_read = True
        m = np.array(obj.matrix_world, dtype=np.float64)
        reference = m[:3, 0] if np.linalg.norm(m[:3, 0]) > 0 else np.array([1.0, 0.0, 0.0])
        img = None
        if self.use_material or self.output == "MESH":
            img = self.image()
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
            max_distance=self.resolved_max_distance(),
            progress=progress,
            decal=None if self.decal < 0 else self.decal,
            what=what,
            workers=self.prefs.workers,
            output=self.output,
        )
        k = int(decal_records.placement_of(obj.data)["decal"])
        self.decal = k  # the redo panel re-places this same decal
        if self.from_panel:
            decal_image.remember(context, img)
        if self.handle:
            decal_handle.make_handle(context, obj, img, k, decal_records.decal_record(obj.data, k))
        self.created = []
        placing.stats["last_seconds"] = time.perf_counter() - t0
        size = (
            f"{self.width:.4g} wide, {self.sides} corners"
            if self.shape == "POLYGON"
            else f"{self.width:.4g} x {height:.4g}"
        )
        self.report(
            {'INFO'},
            f"Decal {k} ({size}) on {len(res.vertices)} vertices"
            + (" as a mesh decal" if self.output == "MESH" else "")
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
    workers=1,
    output="MATERIAL",
):
    """Place decal number ``decal`` of ``obj`` (None: a new one; the others are left as they are) and
    write its UV map and masks, and the decal material of all its decals (``rebuild_material``; a
    decal with ``use_material`` has a layer in it); returns (coordinates, notes for the report, the
    height used). ``what`` put the decal at ``location`` (named when that is off the surface);
    ``workers``: as core takes it; ``output``: 'MESH' writes a mesh decal object
    (:mod:`..outputs.mesh_decal`) and no layer on the object, 'MATERIAL' the object's UV map, masks and
    material layer. Nothing is written when it raises."""
    progress = progress or (lambda f: None)
    shot = checked_shot(shape, width, height, sides, rotation, offset, reference, exact)
    _, width, height, _, _, offset, _, _ = shot
    location = arguments.vector(location, f"the location of {what}")
    max_distance = arguments.length(max_distance, "max_distance", allow_zero=True)
    as_mesh = output == "MESH"
    k = claim_decal(obj, decal, as_mesh)
    geom, on_base = read_geometry(context, obj, as_mesh)
    if len(geom.triangles) == 0:
        raise UserError(f"'{obj.name}' has no faces to place a decal on")
    limit = max_distance or max(2 * max(width, height), 0.05 * geom.size())  # 0: automatic
    center = snapped_center(geom, location, limit, what, offset, obj.name)
    progress(0.1)
    corners, res, used_center = place_or_refuse(geom, center, shot, workers)
    coords.check_encloses_a_vertex(geom, res.vertices, res.corners, corners, decal=True)
    progress(0.8)
    uv, has_uv = decal_edge.decal_uvs(
        geom.n_verts, geom.edges, res.vertices, res.weights, res.ring.vertices, res.ring.weights, flip=flip
    )
    record = settings_record(shot, location, flip, image, use_material and not as_mesh)
    record["output"] = "MESH" if as_mesh else "MATERIAL"
    placed = (corners, res, used_center)
    notes = [on_base_note(obj)] if on_base else []
    notes += write_placed(
        context, obj, geom, k, placed, record, (uv, has_uv), image, set_active, rebuild_material
    )
    remember_placed(geom, corners, res)
    return res, notes, height


def checked_shot(shape, width, height, sides, rotation, offset, reference, exact) -> tuple:
    """The placement asked for, its arguments checked: (shape, width, height (the width for a
    polygon), sides, rotation (modulo 2 pi, as stored), offset, reference, exact)."""
    sides = arguments.whole(sides, "sides", 3, 64)
    width = arguments.length(width, "width")
    height = width if shape == "POLYGON" else arguments.length(height, "height")
    rotation = arguments.angle(rotation, "rotation")  # a large one taken modulo 2 pi, as stored
    offset = arguments.vector(offset, "offset")
    reference = arguments.vector(reference, "the reference direction")
    return (shape, width, height, sides, rotation, offset, reference, exact)


def write_placed(
    context, obj, geom, k, placed, record, uvs, image, set_active, rebuild_material, ready=None
) -> list:
    """Write decal ``k`` of ``obj`` (Object Mode): a mesh decal when the ``record`` says "MESH", else
    its UV map, masks and material layer (the material of all its decals rebuilt with
    ``rebuild_material``), and its corners as the stored polygon. ``placed``: (corners, coordinates,
    centre used); ``uvs``: (uv (V, 2), has_uv (V,)) per vertex; ``ready``: the write's arrays computed
    beforehand (``decal_arrays.ReadyArrays``), or None. Returns report notes."""
    uv, has_uv = uvs
    with meshdata.object_mode(obj):
        if record["output"] == "MESH":
            notes = write_mesh_decal(context, obj, geom, k, placed, record, uv, has_uv, image, ready)
        else:
            mesh_decal.remove(obj, k, keep={image})  # re-placed as a material layer
            notes = decal_records.write_decal(obj, geom, k, *placed, record, uv, has_uv, set_active, ready)
        if rebuild_material:
            notes += decal_records.rebuild_decal_material(obj, decal_records.decals_of(obj.data), {k: image})
        # the decal's corners become the stored polygon (surface points, source Place Decal): Show, Colors,
        # Decal and Correspond work on it, and find its coordinates in the cache instead of recomputing
        coords.store_corners(obj, placed[0], "PLACEMENT")
    return notes


def settings_record(shot, location, flip, image, layered) -> dict:
    """The settings a decal's record keeps: the ``shot`` (shape, width, height, sides, rotation, offset,
    reference, exact), where it was asked for, and its look (``layered``: a layer in the material)."""
    shape, width, height, sides, rotation, offset, reference, exact = shot
    return {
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
        "image": image.name if image is not None else "",
        "material": bool(layered and image is not None),
    }


def write_mesh_decal(context, obj, geom, k, placed, record, uv, has_uv, image, ready=None) -> list:
    """The mesh decal output (Object Mode): decal ``k``'s object cut from the faces under it, and its
    record with what Update Decals needs to cut it again (the object's matrix, the mesh's checksum);
    the layers of a material decal placed again as a mesh decal go. ``placed``: (corners, coordinates,
    centre used); ``uv`` (V, 2), ``has_uv`` (V,) per vertex; ``ready`` as :func:`write_placed` takes
    it. Returns report notes."""
    corners, res, center = placed
    me = obj.data
    inside = np.zeros(geom.n_verts, bool)
    inside[res.vertices] = True
    sides = 4 if record["shape"] != "POLYGON" else int(record["sides"])
    notes = mesh_decal.build(context, obj, geom, k, uv, has_uv, inside, image, sides, ready)[1]
    was = decal_records.decal_record(me, k)
    if was is not None and was.get("output", "MATERIAL") != "MESH":
        decal_records.drop_layers(me, names.decal_layers(k))
    record.update(
        output="MESH",
        matrix=[float(x) for x in np.array(obj.matrix_world, dtype=np.float64).ravel()],
        local_fingerprint=getattr(ready, "checksum", None) or mesh_decal.mesh_checksum(me),
    )
    return notes + decal_records.write_decal(obj, geom, k, corners, res, center, record, None, None, False)


def claim_decal(obj, decal, as_mesh=False) -> int:
    """The number of the decal to place (``decal``, or None: the lowest free one), its layers claimed;
    refused when the mesh has no room for another UV map. A mesh decal (``as_mesh``) writes no layer
    on the object: only the stored polygon's is claimed."""
    me = obj.data
    recs = decal_records.decals_of(me)
    k = int(decal) if decal is not None else min(set(range(len(recs) + 1)) - set(recs))
    layers = () if as_mesh else names.decal_layers(k)
    ownership.claim(me, *layers, names.CORNER_ATTR)
    if not as_mesh and me.uv_layers.get(layers[0]) is None and len(me.uv_layers) >= names.MAX_UV_MAPS:
        raise UserError(
            f"Remove a decal (Remove Decal) or a UV map first: '{obj.name}' has {len(me.uv_layers)} UV "
            f"maps, Blender's most, and each placed decal needs its own"
        )
    return k


def read_geometry(context, obj, as_mesh):
    """(``meshdata.Geometry`` of ``obj`` as shown, False); for a mesh decal on an object whose modifiers
    change its faces (a Subdivision), (its mesh's own geometry, True): the decal is cut from those faces
    and follows the shown surface through its own modifiers (``mesh_decal.follow_modifiers``)."""
    try:
        return geometry_cache.read(obj, context.evaluated_depsgraph_get()), False
    except meshdata.TopologyError:
        if not as_mesh:
            raise
        return meshdata.Geometry(obj, base=True), True


def on_base_note(obj) -> str:
    return (
        f"placed on the mesh of '{obj.name}' without its modifiers (they change its faces); the decal "
        "follows their surface through its own Subdivision and Shrinkwrap"
    )


def snapped_center(geom, location, limit, what, offset, name):
    """The closest surface point of ``location`` (refused farther than ``limit``; ``what`` put it
    there), with an offset longer than any geodesic from it refused (it could not be walked)."""
    hint = (
        " (untick Automatic Max Distance and set a larger Max Distance to allow more)"
        if what in ("the 3D cursor", "Location")
        else ""
    )
    center = placing.snap(geom, np.array(location, dtype=np.float64), limit, what, hint)
    reach = float(np.hypot(*offset))
    if reach > 0 and reach > placing.placer(geom).extent(center):
        bound = placing.placer(geom).extent(center)
        raise UserError(
            f"offset must be at most {bound:.4g} long (got {reach:.4g}): no two points of "
            f"'{name}' are farther apart along its surface"
        )
    return center


def place_or_refuse(geom, center, shot, workers):
    """``placing.place`` for ``shot`` (shape, width, height, sides, rotation, offset, reference, exact),
    or a UserError saying what to change (a size that fits here, when one does)."""
    try:
        return placing.place(geom, center, *shot, workers=workers)
    except core.errors.CoincidentCornersError as ex:
        raise UserError(
            f"Make the decal larger: at {shot[1]:g} x {shot[2]:g} its corners fall on one point of the "
            f"mesh ({ex})"
        ) from None
    except core.errors.BeyondSurfaceError as ex:
        # no smaller size needs trying to say so (each try is a whole solve): the bound is the advice
        raise UserError(placing.decal_error_text(ex)) from None
    except (core.PolygonError, core.MeshError) as ex:
        fits = placing.fitting_size(geom, center, *shot, workers=workers)
        raise UserError(placing.decal_error_text(ex, fits)) from None


def remember_placed(geom, corners, res) -> None:
    """Put the placed decal's coordinates into the coordinates' cache (Show, Colors, Decal on the
    stored polygon find them there); the sides are traced when first drawn, not for every placement."""
    coords.remember(
        coords.Coordinates.of_core(
            res, geom, corners, res.planar, res.tangent, res.exact, trace_sides=lambda: res.sides
        )
    )


classes = (MESH_OT_surface_coords_place_decal,)
