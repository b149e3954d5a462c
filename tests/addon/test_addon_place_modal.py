"""Place Decal (click on the surface), the interactive operator, driven headless with fake events.

Headless Blender has no window, no mouse and no 3D Viewport, so the tests register a copy of the
installed operator whose ``execute`` calls its own ``invoke`` and ``modal`` with fake events, through a
stand-in context: a window manager and area that record the modal handler and header calls, and a
stand-in region and view (``RegionView3D``'s view and perspective matrices of a camera 5 above the grid
looking straight down, 90 degrees wide). The ray cast itself is the operator's own (``view3d_utils`` and
``Scene.ray_cast`` on the real scene): the pixel (x, y) of the 200 x 200 region must hit the grid at
(5 (x / 100 - 1), 5 (y / 100 - 1), 0), the closed form of that camera.
"""

import contextlib

from sc_harness import in_blender

SIZE = 200  # the stand-in region's width and height, pixels
EYE = 5.0  # the stand-in camera's height above the grid


def _expected_hit(x, y):
    return (EYE * (2 * x / SIZE - 1), EYE * (2 * y / SIZE - 1), 0.0)


class _Recorder:
    def __init__(self, calls, real=None, methods=(), **attrs):
        self._calls, self._real, self._methods = calls, real, set(methods)
        self.__dict__.update(attrs)

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        if name in self._methods:
            return lambda *a, **k: self._calls.append((name, a))
        return getattr(self._real, name)


def _view():
    """(region, region_data): stand-ins with what view3d_utils reads."""
    import mathutils

    view = mathutils.Matrix.Translation((0.0, 0.0, -EYE))  # the camera at (0, 0, EYE), looking down -Z
    near, far = 0.1, 100.0
    proj = mathutils.Matrix(
        (
            (1.0, 0.0, 0.0, 0.0),
            (0.0, 1.0, 0.0, 0.0),
            (0.0, 0.0, (far + near) / (near - far), 2 * far * near / (near - far)),
            (0.0, 0.0, -1.0, 0.0),
        )
    )
    region = type("Region", (), {"width": SIZE, "height": SIZE})()
    rv3d = type(
        "RegionView3D",
        (),
        {
            "is_perspective": True,
            "view_matrix": view,
            "perspective_matrix": proj @ view,
            "view_perspective": "PERSP",
        },
    )()
    return region, rv3d


class _ViewContext:
    """The real context with a window: the window manager's modal handler and the area's header calls
    recorded in ``calls``, the stand-in region and view for the ray cast."""

    def __init__(self, real, calls):
        self._real = real
        self.window = ("window",)
        self.window_manager = _Recorder(calls, real.window_manager, ("modal_handler_add",))
        self.area = _Recorder(calls, None, ("header_text_set", "tag_redraw"), type="VIEW_3D")
        self.region, self.region_data = _view()

    def __getattr__(self, name):
        return getattr(self._real, name)


class _Event:
    def __init__(self, type, value="PRESS", x=100, y=100, ctrl=False):
        self.type, self.value, self.mouse_region_x, self.mouse_region_y, self.ctrl = type, value, x, y, ctrl


@contextlib.contextmanager
def _clicker(events):
    """A copy of the click operator whose ``execute`` invokes it at the first event and feeds it the
    others; yields (its bpy.ops function, its log: results, header texts, outlines, sizes)."""
    import bpy
    import sc_blender as B

    mod = B.ext("addon.ops.place_decal_modal")
    ops = B.ext("addon.ops.base")
    base = mod.MESH_OT_surface_coords_place_decal_click

    def execute(self, context):
        log = type(self).log
        log.clear()
        log["calls"] = calls = []
        ctx = _ViewContext(context, calls)
        first, *rest = type(self).events
        log["steps"] = steps = []
        got = self.invoke(ctx, first)
        steps.append((got, None if self.outline_points is None else self.outline_points.copy()))
        for ev in rest:
            if got not in ({"RUNNING_MODAL"}, {"PASS_THROUGH"}):
                break
            got = self.modal(ctx, ev)
            pts = getattr(self, "outline_points", None)
            steps.append((got, None if pts is None else pts.copy(), self.width, self.height, self.rotation))
        log["result"] = got
        return got if got in ({"FINISHED"}, {"CANCELLED"}) else {"CANCELLED"}

    ns = {k: v for k, v in base.__dict__.items() if k not in ("bl_rna", "__dict__", "__weakref__", "poll")}
    ns.update(bl_idname=base.bl_idname + "_test", execute=execute, log={}, events=events)
    cls = type(base.__name__ + "_test", base.__bases__, ns)
    bpy.utils.register_class(cls)
    real_has_window = ops.has_window
    ops.has_window = lambda context: isinstance(context, _ViewContext) or real_has_window(context)
    try:
        yield bpy.ops.mesh.surface_coords_place_decal_click_test, cls.log
    finally:
        ops.has_window = real_has_window
        bpy.utils.unregister_class(cls)


def _headers(log):
    return [a[0] for name, a in log["calls"] if name == "header_text_set"]


@in_blender
def test_click_places_the_decal_where_the_mouse_is_with_the_size_and_angle_the_keys_set():
    import math

    import bpy
    import numpy as np
    import sc_blender as B

    ob = B.grid(40, 40, size=4.0)
    logo = bpy.data.images.new("Logo", 16, 16)
    bpy.context.scene.surface_coords_decal_image = logo  # the panel's image field
    events = [
        _Event("MOUSEMOVE", "NOTHING", 100, 100),
        _Event("WHEELUPMOUSE"),  # larger
        _Event("RIGHT_BRACKET"),  # larger
        _Event("LEFT_BRACKET"),  # smaller
        _Event("WHEELUPMOUSE", ctrl=True),  # turned
        _Event("MIDDLEMOUSE"),  # the view's navigation passes through
        _Event("MOUSEMOVE", "NOTHING", 130, 90),
        _Event("LEFTMOUSE", "PRESS", 130, 90),
    ]
    with _clicker(events) as (op, log):
        got = op(width=0.4, height=0.3)
        assert got == {"FINISHED"}, (got, [s[0] for s in log["steps"]], _headers(log))
    steps = log["steps"]
    # the outline under the cursor: the rectangle in the tangent plane (here the grid's) at the hit
    pts = steps[0][1]
    assert pts is not None and np.allclose(pts[0], pts[-1])
    np.testing.assert_allclose(pts[:-1, :2].mean(0), _expected_hit(100, 100)[:2], atol=1e-6)
    assert np.allclose(pts[:, 2], pts[0, 2]) and 0 < pts[0, 2] < 0.01
    sides = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    np.testing.assert_allclose(sides, [0.4, 0.3, 0.4, 0.3], rtol=1e-6)  # float32 properties
    # the keys: wheel and ] by 1.1, [ back, Ctrl+wheel 5 degrees; navigation passes through
    mod = B.ext("addon.ops.place_decal_modal")
    w = [s[2] for s in steps[1:]]
    np.testing.assert_allclose(w[:3], [0.4 * 1.1, 0.4 * 1.21, 0.4 * 1.1], rtol=1e-6)
    assert math.isclose(steps[4][4], math.radians(5.0), rel_tol=1e-6) and mod.ROTATION_STEP == math.radians(
        5.0
    )
    assert steps[5][0] == {"PASS_THROUGH"}
    # the header shows the keys while running and is given back at the end
    heads = _headers(log)
    assert all(k in heads[0] for k in ("click", "Wheel", "[ ]", "Ctrl+Wheel", "Esc")), heads[0]
    assert heads[-1] is None
    # placed where the mouse was at the click, with the size and angle the keys set, the panel's image
    st = ob.data["surface_coords_placement"].to_dict()
    np.testing.assert_allclose(st["center_xyz"], _expected_hit(130, 90), atol=1e-6)
    np.testing.assert_allclose([st["width"], st["height"]], [0.4 * 1.1, 0.3 * 1.1], rtol=1e-6)
    assert math.isclose(st["rotation"], math.radians(5.0), rel_tol=1e-6)
    assert st["image"] == "Logo" and st["output"] == "MESH"
    corners = np.array(st["corner_xyz"]).reshape(-1, 3)
    np.testing.assert_allclose(
        np.linalg.norm(np.diff(np.vstack([corners, corners[:1]]), axis=0), axis=1),
        [0.44, 0.33, 0.44, 0.33],
        rtol=1e-6,
    )
    assert [o for o in bpy.data.objects if o.get("surface_coords_helper") == "mesh_decal"]


@in_blender
def test_esc_right_click_and_clicks_beside_the_mesh_write_nothing():
    import sc_blender as B
    import sc_userdata as U

    ob = B.grid(20, 20, size=2.0)  # pixels beyond 40 from the centre miss it
    before = U.user_data()
    for cancel in ("ESC", "RIGHTMOUSE"):
        events = [
            _Event("MOUSEMOVE", "NOTHING", 5, 5),  # beside the grid: no outline
            _Event("LEFTMOUSE", "PRESS", 5, 5),  # a click there places nothing and goes on
            _Event("MOUSEMOVE", "NOTHING", 100, 100),
            _Event(cancel),
        ]
        with _clicker(events) as (op, log):
            assert op() == {"CANCELLED"}
        steps = log["steps"]
        assert steps[0][1] is None and steps[1][0] == {"RUNNING_MODAL"} and steps[2][1] is not None
        assert log["result"] == {"CANCELLED"}
        assert "point at the active mesh" in _headers(log)[0] and _headers(log)[-1] is None
        U.assert_same(before, U.user_data())
    assert "surface_coords_placement" not in ob.data


@in_blender
def test_a_click_the_placement_refuses_says_why_and_writes_nothing():
    import bpy
    import sc_blender as B
    import sc_userdata as U

    bpy.ops.mesh.primitive_plane_add(size=4.0)  # two triangles: a small decal covers no vertex
    before = U.user_data()
    events = [_Event("MOUSEMOVE", "NOTHING", 110, 95), _Event("LEFTMOUSE", "PRESS", 110, 95)]
    with _clicker(events) as (op, log):
        msg = B.expect_error(lambda: op(width=0.2, height=0.2), "the decal covers no vertex")
    assert "report this bug" not in msg.lower()
    U.assert_same(before, U.user_data())


@in_blender
def test_outline_is_the_turned_rectangle_or_polygon_in_the_tangent_plane():
    import math

    import numpy as np
    import sc_blender as B

    mod = B.ext("addon.ops.place_decal_modal")
    n = np.array([1.0, 2.0, 2.0]) / 3.0
    c = np.array([0.3, -0.1, 0.7])
    for rot in (0.0, 0.6, -2.0):
        pts = mod.outline(c, n, (1.0, 0.0, 0.0), 0.5, 0.2, rot, lift=0.01)
        assert pts.shape == (5, 3) and np.allclose(pts[0], pts[-1])
        np.testing.assert_allclose((pts[:-1] - c) @ n, 0.01, atol=1e-12)  # in the plane, lifted
        np.testing.assert_allclose(np.linalg.norm(np.diff(pts, axis=0), axis=1), [0.5, 0.2, 0.5, 0.2])
        t = np.array([1.0, 0.0, 0.0]) - n[0] * n  # the X axis in the plane, turned by rot
        t /= np.linalg.norm(t)
        u = (pts[1] - pts[0]) / 0.5
        assert math.isclose(float(np.dot(u, t)), math.cos(rot), abs_tol=1e-9)
        assert math.isclose(float(np.dot(np.cross(t, u), n)), math.sin(rot), abs_tol=1e-9)
    hexagon = mod.outline(c, n, (1.0, 0.0, 0.0), 0.5, 0.5, 0.0, sides=6)
    np.testing.assert_allclose(np.linalg.norm(hexagon[:-1] - c, axis=1), 0.25)
