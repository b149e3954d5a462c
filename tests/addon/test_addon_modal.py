"""The modal job of compute and correspond (a window exists): its core call runs in a thread, a timer event
polls it, Esc / right-click cancel it, results are written only after it finished; headless stays synchronous.

Headless Blender delivers no events, so the tests register a subclass of the installed operator whose
``execute`` starts the job exactly as ``invoke`` does with a window (``start_job``) and then feeds the
operator's own ``modal`` handler fake events (TIMER, ESC, RIGHTMOUSE, navigation, keys) until it ends.
What only a window adds (timer registration, modal handler, progress bar, status and header text) runs
with ``window=True``: the operator then gets a stand-in context whose window manager, workspace and area
record those calls (Blender's own drawing of them needs a real window, which PyPI's bpy does not have).
"""

import contextlib

import pytest
from sc_harness import in_blender


class _Recorder:
    """Records the calls made on it as (name, args) in ``calls``; other attributes come from ``real``."""

    def __init__(self, calls, real=None, methods=()):
        self._calls, self._real, self._methods = calls, real, set(methods)

    def __getattr__(self, name):
        if name in self._methods:

            def record(*args, **kw):
                self._calls.append((name, args, kw))
                return ("timer", len(self._calls)) if name == "event_timer_add" else None

            return record
        return getattr(self._real, name)


class _WindowContext:
    """Blender's context with a window: the window manager's timer, modal handler and progress calls and
    the workspace's status and area's header texts are recorded in ``calls``; the rest is the real context."""

    WM = (
        "event_timer_add",
        "event_timer_remove",
        "modal_handler_add",
        "progress_begin",
        "progress_update",
        "progress_end",
    )

    def __init__(self, real, calls):
        self._real = real
        self.window = ("window",)
        self.window_manager = _Recorder(calls, real.window_manager, self.WM)
        self.workspace = _Recorder(calls, None, ("status_text_set",))
        self.area = _Recorder(calls, None, ("header_text_set",))

    def __getattr__(self, name):
        return getattr(self._real, name)


@contextlib.contextmanager
def _job_operator(base_name, cancel_with=None, window=False, blender_cancels=False):
    """A test operator driving ``base_name``'s modal job with fake events, registered for the ``with``:
    yields (its bpy.ops function, its log). ``window``: the operator sees a window (:class:`_WindowContext`,
    its calls in ``log["ui"]``); ``blender_cancels``: Blender ends the modal run once the job is under way
    (``cancel``, as when a file is loaded), instead of the job finishing."""
    import time

    import bpy
    import sc_blender as B

    ops = B.ext("addon.ops.base")
    feature = {
        "MESH_OT_surface_coords_compute": "compute",
        "OBJECT_OT_surface_coords_correspond": "correspond",
    }
    base = getattr(B.ext("addon.ops." + feature[base_name]), base_name)
    idname = f"{base.bl_idname}_modal_test"
    cls_name = base_name + "_modal_test"

    class Event:
        def __init__(self, type, value="PRESS"):
            self.type, self.value = type, value

    def execute(self, context):
        log = type(self).log
        log.clear()
        if window:
            log["ui"] = []
            context = _WindowContext(context, log["ui"])
        first = self.start_job(context)
        log["first"] = first
        if first != {"RUNNING_MODAL"}:
            return first
        log["job"] = job = self._job
        log["navigation"] = self.modal(context, Event("MOUSEMOVE"))
        log["key"] = self.modal(context, Event("G"))
        log["fractions"] = fractions = []
        cancel = type(self).cancel_with
        t0 = time.perf_counter()
        while True:
            if blender_cancels and job.fraction > 0:
                log["fraction_at_cancel"] = job.fraction
                self.cancel(context)
                log["result"] = None
                return {'CANCELLED'}
            if cancel and job.fraction > 0 and not job.cancelled:
                log["fraction_at_cancel"] = job.fraction
                log["cancel_reply"] = self.modal(context, Event(cancel))
                assert job.cancelled
            got = self.modal(context, Event("TIMER"))
            fractions.append(job.fraction)
            if got != {"RUNNING_MODAL"}:
                log["result"] = got
                return got
            assert time.perf_counter() - t0 < 300, "the job never ended"
            time.sleep(0.005)

    # a copy of the operator class, not a subclass: Blender keeps one Python class per registered RNA type
    # (the mixin's poll: the operator's own may call super(), which needs the original class)
    ns = {k: v for k, v in base.__dict__.items() if k not in ("bl_rna", "__dict__", "__weakref__", "poll")}
    ns.update(bl_idname=idname, execute=execute, log={}, cancel_with=cancel_with)
    cls = getattr(bpy.types, cls_name, None)
    if cls is not None:
        bpy.utils.unregister_class(cls)
    cls = type(cls_name, base.__bases__, ns)
    bpy.utils.register_class(cls)
    mod, name = idname.split(".")
    real_has_window = ops.has_window
    if window:
        ops.has_window = lambda context: isinstance(context, _WindowContext) or real_has_window(context)
    try:
        yield getattr(getattr(bpy.ops, mod), name), cls.log
    finally:
        ops.has_window = real_has_window
        bpy.utils.unregister_class(cls)


def _store_polygon(ob, corners):
    import bpy
    import sc_blender as B

    B.edit_select(ob, corners)
    assert bpy.ops.mesh.surface_coords_set_polygon() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")


def _big_grid_with_polygon(n=90):
    import sc_blender as B
    import sc_userdata as U

    ob = B.grid(n, n)
    corners = U.quad(ob, 0.8)
    _store_polygon(ob, corners)
    return ob, corners


def _coords(ob, k):
    import numpy as np
    import sc_blender as B

    return np.stack([B.attr(ob, f"surface_coord_{i}")[0].ravel() for i in range(k)], 1)


@in_blender
def test_compute_job_polled_to_completion_writes_what_the_synchronous_run_writes():
    import bpy
    import numpy as np
    import sc_blender as B

    core = B.ext("core")
    with _job_operator("MESH_OT_surface_coords_compute") as (run, log):
        ob, corners = _big_grid_with_polygon(40)
        B.ext("addon.coords").clear_cache()
        assert run(planar="wachspress") == {"FINISHED"}
        assert log["first"] == {"RUNNING_MODAL"}, "the job must run in the background, not inside start_job"
        assert log["navigation"] == {"PASS_THROUGH"} and log["key"] == {"RUNNING_MODAL"}
        assert log["job"].error is None and not log["job"].cancelled
        assert log["fractions"][-1] == 1.0 and max(log["fractions"]) <= 1.0
        assert np.all(np.diff(log["fractions"]) >= 0), "progress never goes back"
        modal = _coords(ob, 4)
        st = dict(ob.data["surface_coords"])
        assert st["planar"] == "wachspress"
        # the same run synchronously (cache emptied: really computed again) writes the same values
        cache = B.ext("addon.coords")
        cache.clear_cache()
        computed = cache.stats["computed"]
        assert bpy.ops.mesh.surface_coords_compute(planar="wachspress") == {"FINISHED"}
        assert cache.stats["computed"] == computed + 1
        assert np.array_equal(_coords(ob, 4), modal)
        ref = core.surface_coordinates(
            B.positions(ob, world=True), B.triangles(ob), corners, planar="wachspress"
        )
        assert np.allclose(modal[ref.vertices], ref.weights, atol=1e-6)
        # cached settings: instant, no job started
        assert run(planar="wachspress") == {"FINISHED"} and log["first"] == {"FINISHED"} and "job" not in log
        assert cache.stats["computed"] == computed + 1


@in_blender
def test_compute_job_from_edit_mode_reads_the_selection_and_gives_edit_mode_back():
    import numpy as np
    import sc_blender as B
    import sc_userdata as U

    with _job_operator("MESH_OT_surface_coords_compute") as (run, log):
        ob = B.grid(20, 20)
        corners = U.quad(ob)
        B.edit_select(ob, corners)
        assert run() == {"FINISHED"} and log["first"] == {"RUNNING_MODAL"}
        assert ob.mode == "EDIT"
        import bpy

        bpy.ops.object.mode_set(mode="OBJECT")
        corner_vals = B.attr(ob, "surface_coord_corner")[0].ravel()
        assert [int(np.flatnonzero(corner_vals == k)[0]) for k in range(4)] == corners


@pytest.mark.parametrize("key", ["ESC", "RIGHTMOUSE"])
@in_blender
def test_cancelled_compute_job_stops_core_and_writes_nothing(key):
    import bpy
    import sc_blender as B
    import sc_userdata as U

    jobs = B.ext("addon.jobs")
    with _job_operator("MESH_OT_surface_coords_compute", cancel_with=key) as (run, log):
        ob, corners = _big_grid_with_polygon(90)
        assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}  # earlier results to keep
        cache = B.ext("addon.coords")
        cache.clear_cache()
        computed = cache.stats["computed"]
        before = U.user_data()
        got, text = U.capture_reports(lambda: run(planar="discrete_harmonic"))
        assert isinstance(got, RuntimeError) or got == {"CANCELLED"}, got
        assert "cancelled: nothing was written" in text.lower(), text
        job = log["job"]
        assert log["cancel_reply"] == {"RUNNING_MODAL"}, "Esc waits for core to stop before ending"
        assert 0 < log["fraction_at_cancel"] < 1
        assert isinstance(job.error, jobs.Cancelled), f"core must have been interrupted, got {job.error!r}"
        assert job.result is None
        U.assert_same(before, U.user_data())
        assert cache.stats["computed"] == computed and len(cache.CACHE) == 0, "nothing cached either"
        assert ob.data["surface_coords"]["planar"] == "mean_value"
        # and the next run works (the interrupted worker pool is replaced)
        assert bpy.ops.mesh.surface_coords_compute(planar="discrete_harmonic") == {"FINISHED"}
        assert ob.data["surface_coords"]["planar"] == "discrete_harmonic"


def _pair(n=24):
    import bpy
    import sc_blender as B
    import sc_userdata as U

    src = B.grid(n, n, name="Source")
    dst = B.grid(n + 6, n + 6, name="Target")
    dst.location = (3, 0, 0)
    for ob in (src, dst):
        _store_polygon(ob, U.quad(ob))
    B.activate(src)
    dst.select_set(True)
    bpy.context.view_layer.objects.active = dst
    return src, dst


@in_blender
def test_correspond_job_polled_to_completion_writes_what_the_synchronous_run_writes():
    import bpy
    import numpy as np
    import sc_blender as B

    with _job_operator("OBJECT_OT_surface_coords_correspond") as (run, log):
        src, dst = _pair()
        assert run(marker_count=4) == {"FINISHED"}
        assert log["first"] == {"RUNNING_MODAL"} and log["job"].error is None
        assert log["fractions"][-1] == 1.0
        point = B.attr(src, "surface_corr_point")[0].copy()
        vert = B.attr(src, "surface_corr_vertex")[0].copy()
        assert np.count_nonzero(vert >= 0) > 10
        assert bpy.ops.object.surface_coords_correspond(marker_count=4) == {"FINISHED"}
        assert np.array_equal(B.attr(src, "surface_corr_point")[0], point)
        assert np.array_equal(B.attr(src, "surface_corr_vertex")[0], vert)


@in_blender
def test_cancelled_correspond_job_writes_nothing():
    import sc_blender as B
    import sc_userdata as U

    jobs = B.ext("addon.jobs")
    with _job_operator("OBJECT_OT_surface_coords_correspond", cancel_with="ESC") as (run, log):
        src, dst = _pair(60)
        before = U.user_data()
        got, text = U.capture_reports(lambda: run(marker_count=4))
        assert "cancelled: nothing was written" in text.lower(), text
        assert isinstance(log["job"].error, jobs.Cancelled)
        U.assert_same(before, U.user_data())
        assert "surface_corr_point" not in src.data.attributes


@in_blender
def test_headless_invoke_runs_synchronously():
    import threading

    import bpy
    import sc_blender as B

    ops = B.ext("addon.ops.base")
    assert bpy.app.background
    assert not ops.has_window(bpy.context), "headless must never start a modal job"
    ob, corners = _big_grid_with_polygon(20)
    before = {t.ident for t in threading.enumerate()}
    # INVOKE_DEFAULT is what a button does: headless it must still end inside the call
    assert bpy.ops.mesh.surface_coords_compute('INVOKE_DEFAULT', planar="wachspress") == {"FINISHED"}
    assert ob.data["surface_coords"]["planar"] == "wachspress"
    assert not [t for t in threading.enumerate() if t.name == "surface-coords-job" and t.ident not in before]
    src, dst = _pair()
    assert bpy.ops.object.surface_coords_correspond('INVOKE_DEFAULT', marker_count=0) == {"FINISHED"}
    assert "surface_corr_point" in src.data.attributes


@in_blender
def test_job_reports_core_errors_like_the_synchronous_run():
    import bpy
    import sc_blender as B
    import sc_userdata as U

    with _job_operator("MESH_OT_surface_coords_compute") as (run, log):
        import bmesh

        ob = B.grid(12, 12)
        # a fin on an inner edge: non-manifold, which core refuses (inside the job's thread)
        bm = bmesh.new()
        bm.from_mesh(ob.data)
        bm.verts.ensure_lookup_table()
        e = bm.verts[B.nearest_vertex(ob, (0, 0, 0))].link_edges[0]
        bm.faces.new((e.verts[0], e.verts[1], bm.verts.new((0, 0, 0.3))))
        bm.to_mesh(ob.data)
        bm.free()
        _store_polygon(ob, U.quad(ob))
        before = U.user_data()
        sync, sync_text = U.capture_reports(lambda: bpy.ops.mesh.surface_coords_compute())
        got, text = U.capture_reports(lambda: run())
        assert isinstance(sync, RuntimeError) and isinstance(got, RuntimeError)
        assert "non-manifold" in str(sync).lower(), sync
        assert str(got).replace("_modal_test", "") == str(sync), (got, sync)
        assert log["job"].error is not None, "the error must come from core inside the job"
        U.assert_same(before, U.user_data())


def _assert_window_ui(ui, op_class_name, cancelled=False):
    """The window-only calls of one modal run, in ``ui`` order: one timer and modal handler, the progress
    bar begun before any update, updates within [0, 1] and never going back, the status and header text
    showing the percentage (and "cancelling..." after Esc), then the timer removed, the bar ended and both
    texts given back to Blender, once each and after every update."""
    names = [c[0] for c in ui]
    adds = [c for c in ui if c[0] == "event_timer_add"]
    assert len(adds) == 1 and adds[0][1] == (0.1,) and adds[0][2] == {"window": ("window",)}, adds
    handlers = [c for c in ui if c[0] == "modal_handler_add"]
    assert len(handlers) == 1 and type(handlers[0][1][0]).__name__ == op_class_name, handlers
    assert names.count("progress_begin") == 1 and ui[names.index("progress_begin")][1] == (0.0, 1.0)
    ups = [i for i, n in enumerate(names) if n == "progress_update"]
    assert ups and ups[0] > names.index("progress_begin")
    vals = [ui[i][1][0] for i in ups]
    assert all(0.0 <= v <= 1.0 for v in vals) and all(b >= a for a, b in zip(vals, vals[1:])), vals
    removes = [c for c in ui if c[0] == "event_timer_remove"]
    assert len(removes) == 1 and removes[0][1] == (("timer", names.index("event_timer_add") + 1),), removes
    assert names.count("progress_end") == 1
    end = max(names.index("event_timer_remove"), names.index("progress_end"))
    assert ups[-1] < end
    for setter in ("status_text_set", "header_text_set"):
        texts = [c[1][0] for c in ui if c[0] == setter]
        assert texts[-1] is None, f"{setter}: Blender's own text must come back"
        shown = texts[:-1]
        assert shown and all(
            "% (Esc or right-click to cancel)" in t or t.endswith("cancelling...") for t in shown
        )
        assert any(t.endswith("cancelling...") for t in shown) == cancelled, shown
        last_set = max(i for i, c in enumerate(ui) if c[0] == setter)
        assert last_set > ups[-1]


@in_blender
def test_window_job_shows_progress_and_text_then_gives_them_back():
    import bpy
    import numpy as np
    import sc_blender as B

    with _job_operator("MESH_OT_surface_coords_compute", window=True) as (run, log):
        ob, corners = _big_grid_with_polygon(40)
        B.ext("addon.coords").clear_cache()
        assert run(planar="wachspress") == {"FINISHED"}
        assert log["first"] == {"RUNNING_MODAL"} and log["job"].error is None
        _assert_window_ui(log["ui"], "MESH_OT_surface_coords_compute_modal_test")
        modal = _coords(ob, 4)
        B.ext("addon.coords").clear_cache()
        assert bpy.ops.mesh.surface_coords_compute(planar="wachspress") == {"FINISHED"}
        assert np.array_equal(_coords(ob, 4), modal), (
            "the windowed job writes what the synchronous run writes"
        )


@in_blender
def test_window_job_cancelled_says_cancelling_then_gives_the_ui_back_and_writes_nothing():
    import sc_blender as B
    import sc_userdata as U

    with _job_operator("MESH_OT_surface_coords_compute", cancel_with="ESC", window=True) as (run, log):
        ob, corners = _big_grid_with_polygon(90)
        B.ext("addon.coords").clear_cache()
        before = U.user_data()
        got, text = U.capture_reports(lambda: run(planar="discrete_harmonic"))
        assert "cancelled: nothing was written" in text.lower(), text
        _assert_window_ui(log["ui"], "MESH_OT_surface_coords_compute_modal_test", cancelled=True)
        U.assert_same(before, U.user_data())


@in_blender
def test_blender_ending_the_modal_run_stops_the_job_gives_the_ui_back_and_writes_nothing():
    """Blender calls ``cancel`` when it ends a modal operator itself (a file loaded, the window closed):
    the job is stopped and waited for, the timer, bar and texts are given back, nothing is written, Edit
    Mode comes back, and the next run works."""
    import bpy
    import sc_blender as B
    import sc_userdata as U

    with _job_operator("MESH_OT_surface_coords_compute", window=True, blender_cancels=True) as (run, log):
        ob = B.grid(90, 90)
        corners = U.quad(ob, 0.8)
        B.edit_select(ob, corners)
        bpy.ops.object.mode_set(mode="OBJECT")  # the snapshot in Object Mode (Edit Mode data is not synced)
        before = U.user_data()
        bpy.ops.object.mode_set(mode="EDIT")  # the same selection again
        B.ext("addon.coords").clear_cache()
        assert run() == {"CANCELLED"}
        job = log["job"]
        assert job.cancelled and job.done, "the job must be stopped and waited for"
        assert 0 < log["fraction_at_cancel"] < 1
        _assert_window_ui(log["ui"], "MESH_OT_surface_coords_compute_modal_test")
        assert ob.mode == "EDIT", "Edit Mode is given back"
        bpy.ops.object.mode_set(mode="OBJECT")
        U.assert_same(before, U.user_data())
        assert "surface_coord_0" not in ob.data.attributes
        B.edit_select(ob, corners)
        assert bpy.ops.mesh.surface_coords_compute() == {"FINISHED"}
        bpy.ops.object.mode_set(mode="OBJECT")
        assert "surface_coord_0" in ob.data.attributes
