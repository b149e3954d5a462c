"""A small fixed sample of ``make fuzz``'s operator sweep (scripts/fuzz_operators.py, the calls of
sc_fuzz.py): every class of calls, no defect (a silently wrong result, a bad value accepted, a
foreign exception, data changed by a refused call)."""

from sc_harness import in_blender


@in_blender
def test_operator_fuzz_sample_has_no_defect():
    from collections import Counter

    import sc_fuzz

    calls = sc_fuzz.sample_calls()
    classes = Counter(c.cls for c in calls)
    assert len(classes) >= 7 and len(calls) >= 20, classes
    try:
        rows = sc_fuzz.run_calls(calls)
    finally:
        import bpy

        bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)  # the next tests' meshes are made there
    defects = [f"[{cls}] {mesh}: {what}: {detail}" for cls, mesh, what, v, detail in rows if v == "DEFECT"]
    assert not defects, "\n".join(defects)
    verdicts = sc_fuzz.summary(rows)
    assert verdicts["ok"] > 0 and verdicts["refused"] > 0, verdicts


@in_blender
def test_operator_fuzz_counts_wrong_results_and_changed_data_as_defects():
    """The judge itself: a FINISHED call that must be refused, a refusal that changed data and a
    foreign report are defects; our clear refusal is not."""
    import sc_fuzz
    from sc_fuzz_calls import Call

    accepted = Call("t", "grid", "mesh.surface_coords_place_decal", {"width": 0.3}, expect="refuse")
    assert sc_fuzz.run_call(accepted)[0] == "DEFECT"
    refused = Call("t", "grid", "mesh.surface_coords_place_decal", {"width": -1.0}, expect="refuse")
    verdict, detail = sc_fuzz.run_call(refused)
    assert verdict == "refused" and "width must be a finite number > 0 (got -1)" in detail, detail
    import sc_blender as B

    placement = B.ext("addon.ops.place_decal")
    real = placement.apply

    def writes_then_refuses(context, obj, **kw):
        obj.data["left_behind"] = 1
        raise placement.UserError("Move the decal")

    def breaks(context, obj, **kw):
        raise TypeError("a bug inside")

    ok = Call("t", "grid", "mesh.surface_coords_place_decal", {"width": 0.3, "height": 0.3})
    try:
        placement.apply = writes_then_refuses
        verdict, detail = sc_fuzz.run_call(ok)
        assert verdict == "DEFECT" and "data changed" in detail, detail
        placement.apply = breaks
        verdict, detail = sc_fuzz.run_call(ok)
        assert verdict == "DEFECT" and "foreign" in detail, detail
    finally:
        placement.apply = real
    assert sc_fuzz.run_call(ok) == ("ok", None)
