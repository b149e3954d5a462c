"""Helpers for test bodies that run inside the Blender worker (imports bpy: never import from pytest)."""

import importlib

import bmesh
import bpy
import numpy as np
import sc_harness

PKG = "bl_ext.user_default.surface_coords"


def ext(sub=""):
    """A module of the INSTALLED extension, e.g. ext('core') or ext('addon.outputs.heatmap')."""
    return importlib.import_module(PKG + ("." + sub if sub else ""))


def reset_scene():
    if bpy.context.object is not None and bpy.context.object.mode != "OBJECT":
        bpy.ops.object.mode_set(mode="OBJECT")
    for coll in (
        bpy.data.objects,
        bpy.data.meshes,
        bpy.data.curves,
        bpy.data.materials,
        bpy.data.images,
        bpy.data.cameras,
        bpy.data.lights,
    ):
        for item in list(coll):
            coll.remove(item)
    bpy.context.view_layer.update()
    # new objects appear at the 3D cursor: a test that moved it must not move the next test's objects
    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    bpy.context.scene.cursor.rotation_euler = (0.0, 0.0, 0.0)
    prefs = bpy.context.preferences.addons[PKG].preferences
    for p in (
        "planar",
        "tangent",
        "workers_automatic",
        "workers",
        "iso_lines",
        "draw_sides",
        "decal_image_size",
        "marker_count",
        "marker_size",
    ):
        prefs.property_unset(p)


def activate(obj):
    for o in bpy.context.scene.objects:
        o.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj


def grid(x=20, y=20, size=2.0, name="Grid"):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=x, y_subdivisions=y, size=size)
    ob = bpy.context.active_object
    ob.name = name
    return ob


def uv_sphere(segments=32, rings=16, name="Sphere"):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=segments, ring_count=rings)
    ob = bpy.context.active_object
    ob.name = name
    return ob


def handle_turned(e, degrees, width_scale, move):
    """(4, 4) the Control Empty ``e``'s world matrix turned by ``degrees`` about its normal (its Z
    axis, Rodrigues), its width axis scaled by ``width_scale`` and moved by ``move`` (3,)."""
    import numpy as np

    m = np.array(e.matrix_world)
    n = m[:3, 2] / np.linalg.norm(m[:3, 2])
    t = np.radians(degrees)

    def turn(v):
        return v * np.cos(t) + np.cross(n, v) * np.sin(t) + n * (n @ v) * (1 - np.cos(t))

    m[:3, 0], m[:3, 1] = turn(m[:3, 0]) * width_scale, turn(m[:3, 1])
    m[:3, 3] += np.asarray(move, dtype=float)
    return m


def settle_live(U):
    """Run the live handle's timer function (``U``: addon.ops.update_decals) until it stops: the
    exact job started, finished and written."""
    import time

    for _ in range(600):
        nxt = U.settle()
        if nxt is None:
            return
        time.sleep(min(nxt, 0.02))
    raise AssertionError("the exact update never finished")


def nearest_vertex(obj, p):
    co = positions(obj)
    return int(np.argmin(np.linalg.norm(co - np.asarray(p, float), axis=1)))


def positions(obj, world=False):
    me = obj.data
    co = np.empty(len(me.vertices) * 3, np.float32)
    me.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3).astype(np.float64)
    if world:
        m = np.array(obj.matrix_world)
        co = co @ m[:3, :3].T + m[:3, 3]
    return co


def triangles(obj):
    me = obj.data
    me.calc_loop_triangles()
    t = np.empty(len(me.loop_triangles) * 3, np.int32)
    me.loop_triangles.foreach_get("vertices", t)
    return t.reshape(-1, 3).astype(np.int64)


def edit_select(obj, verts=(), history=True, edges=()):
    """Enter Edit Mode on ``obj`` and select ``verts`` (clicked in that order when ``history``) and
    the edges between consecutive pairs in ``edges``."""
    activate(obj)
    if obj.mode != "EDIT":
        bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_mode(type="VERT")
    bpy.ops.mesh.select_all(action="DESELECT")
    bm = bmesh.from_edit_mesh(obj.data)
    bm.verts.ensure_lookup_table()
    bm.edges.ensure_lookup_table()
    bm.select_history.clear()
    for i in verts:
        v = bm.verts[int(i)]
        v.select = True
        if history:
            bm.select_history.add(v)
    for a, b in edges:
        e = bm.edges.get((bm.verts[int(a)], bm.verts[int(b)]))
        assert e is not None, f"no edge {a}-{b}"
        e.select = True
    bmesh.update_edit_mesh(obj.data)
    return obj


def set_polygon(obj, corners):
    """Click ``corners`` in order in Edit Mode and return to Object Mode (stores nothing by itself)."""
    edit_select(obj, corners)


def attr(obj, name):
    """(values, data_type, domain) of an attribute, values shaped (len, width)."""
    me = obj.data
    a = me.attributes[name]
    w = {
        "FLOAT": 1,
        "INT": 1,
        "BOOLEAN": 1,
        "FLOAT_VECTOR": 3,
        "FLOAT_COLOR": 4,
        "BYTE_COLOR": 4,
        "FLOAT2": 2,
    }[a.data_type]
    key = {"FLOAT_VECTOR": "vector", "FLOAT_COLOR": "color", "BYTE_COLOR": "color", "FLOAT2": "vector"}.get(
        a.data_type, "value"
    )
    dt = {"INT": np.int32, "BOOLEAN": bool}.get(a.data_type, np.float32)
    buf = np.empty(len(a.data) * w, dt)
    a.data.foreach_get(key, buf)
    return buf.reshape(-1, w), a.data_type, a.domain


def snapshot(obj):
    """Everything of the user's that our operators must leave alone (attributes other than ours)."""
    me = obj.data
    ours = ext("addon.names")
    snap = {
        "co": positions(obj).copy(),
        "n_faces": len(me.polygons),
        "n_edges": len(me.edges),
        "matrix": np.array(obj.matrix_world).copy(),
        "attrs": {},
    }
    for a in me.attributes:
        if (
            a.name.startswith(("surface_coord", "surface_corr"))
            or a.name in (ours.DECAL_UV, ours.COLORS_ATTR, ours.PREVIEW_ATTR)
            or a.name.startswith(".")
        ):
            continue
        try:
            snap["attrs"][a.name] = attr(obj, a.name)[0].copy()
        except KeyError:
            pass
    return snap


def assert_untouched(obj, snap):
    now = snapshot(obj)
    assert np.array_equal(now["co"], snap["co"]), "vertex positions changed"
    assert now["n_faces"] == snap["n_faces"] and now["n_edges"] == snap["n_edges"], "topology changed"
    assert np.allclose(now["matrix"], snap["matrix"]), "object transform changed"
    assert set(now["attrs"]) == set(snap["attrs"]), (
        f"user attributes changed: {set(now['attrs']) ^ set(snap['attrs'])}"
    )
    for k, v in snap["attrs"].items():
        assert np.array_equal(now["attrs"][k], v), f"user attribute {k!r} changed"


def expect_error(fn, *fragments):
    """Call ``fn``; it must raise RuntimeError carrying every fragment of our message."""
    try:
        fn()
    except RuntimeError as ex:
        msg = str(ex)
        for f in fragments:
            assert f.lower() in msg.lower(), f"{f!r} not in error message {msg!r}"
        return msg
    raise AssertionError(f"no RuntimeError raised (expected one mentioning {fragments})")


def read_mesh_file(path):
    """vertices (M,3), faces (list of index lists) from an OBJ or OFF file."""
    path = str(path)
    verts, faces = [], []
    with open(path, "r", errors="replace") as fh:
        if path.endswith(".off"):
            tokens = fh.read().split()
            assert tokens[0].upper().endswith("OFF")
            nv, nf = int(tokens[1]), int(tokens[2])
            vals = tokens[4:]
            verts = np.array(vals[: 3 * nv], float).reshape(nv, 3)
            pos = 3 * nv
            for _ in range(nf):
                k = int(vals[pos])
                faces.append([int(x) for x in vals[pos + 1 : pos + 1 + k]])
                pos += 1 + k
            return verts, faces
        for line in fh:
            if line.startswith("v "):
                verts.append([float(x) for x in line.split()[1:4]])
            elif line.startswith("f "):
                faces.append([int(t.split("/")[0]) - 1 for t in line.split()[1:]])
    return np.array(verts, float), faces


def mesh_object(name, verts, faces):
    """A mesh object built with foreach_set (no validation: defects stay as in the file)."""
    me = bpy.data.meshes.new(name)
    sizes = np.array([len(f) for f in faces], np.int32)
    loops = np.fromiter((i for f in faces for i in f), np.int32, count=int(sizes.sum()))
    me.vertices.add(len(verts))
    me.vertices.foreach_set("co", np.asarray(verts, np.float32).ravel())
    me.loops.add(len(loops))
    me.loops.foreach_set("vertex_index", loops)
    me.polygons.add(len(faces))
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int32)
    me.polygons.foreach_set("loop_start", starts)
    me.update(calc_edges=True)
    ob = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(ob)
    activate(ob)
    return ob


def shared_mesh(name):
    path = sc_harness.shared_meshes_dir() / name
    if not path.exists():
        import pytest

        pytest.skip(f"shared mesh {path} not found")
    v, f = read_mesh_file(path)
    return mesh_object(name.split(".")[0], v, f)


def ring_polygon(verts, tris, center, rings, n):
    """n corners around vertex ``center`` at graph distance ``rings``, in angular order."""
    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    import collections

    adj = collections.defaultdict(set)
    for a, b in e.tolist():
        adj[a].add(b)
        adj[b].add(a)
    dist = {center: 0}
    frontier = [center]
    for d in range(1, rings + 1):
        nxt = []
        for u in frontier:
            for w in adj[u]:
                if w not in dist:
                    dist[w] = d
                    nxt.append(w)
        frontier = nxt
    ring = np.array(frontier)
    p = verts[ring] - verts[center]
    _, _, vt = np.linalg.svd(p - p.mean(0))
    ang = np.arctan2(p @ vt[1], p @ vt[0])
    ring = ring[np.argsort(ang)]
    step = len(ring) / n
    return [int(ring[int(k * step)]) for k in range(n)]


def uv_by_vertex(obj, layer):
    """(M, 2) the UV map ``layer`` of ``obj``'s mesh per vertex, NaN where a vertex has no loop
    (our maps give every loop of a vertex the same UV)."""
    me = obj.data
    uv = np.empty(len(me.loops) * 2, np.float32)
    me.uv_layers[layer].uv.foreach_get("vector", uv)
    lv = np.empty(len(me.loops), np.int32)
    me.loops.foreach_get("vertex_index", lv)
    out = np.full((len(me.vertices), 2), np.nan)
    out[lv] = uv.reshape(-1, 2)
    return out


def use_eevee(sc, samples):
    """EEVEE for a headless render: it runs here on Mesa's software OpenGL (llvmpipe, through EGL) once
    shadows and ray tracing are off; the first render compiles the shaders (~20 s)."""
    items = [e.identifier for e in sc.render.bl_rna.properties["engine"].enum_items]
    sc.render.engine = "BLENDER_EEVEE" if "BLENDER_EEVEE" in items else "BLENDER_EEVEE_NEXT"  # 4.5: _NEXT
    sc.eevee.taa_render_samples = samples
    for k in ("use_shadows", "use_raytracing", "use_gtao"):
        if hasattr(sc.eevee, k):
            setattr(sc.eevee, k, False)


def use_engine(sc, engine, samples):
    """A test render's engine: ``"EEVEE"`` (:func:`use_eevee`) or Cycles on the CPU, no denoising."""
    if engine == "EEVEE":
        use_eevee(sc, samples)
    else:
        sc.render.engine = "CYCLES"
        sc.cycles.device = "CPU"
        sc.cycles.samples = samples
        sc.cycles.use_denoising = False
