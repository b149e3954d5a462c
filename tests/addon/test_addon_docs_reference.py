"""The committed docs/operators.md is what scripts/make_docs.py generates from the registered operators'
RNA, inside the installed extension, on every Blender line (the page is the same bytes on each)."""
import difflib
import importlib.util

from sc_harness import REPO, in_blender


@in_blender
def test_operator_reference_page_is_what_the_generator_writes_from_the_registered_operators():
    spec = importlib.util.spec_from_file_location("make_docs", REPO / "scripts" / "make_docs.py")
    make_docs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_docs)
    want = make_docs.operators_markdown()
    have = make_docs.OPERATORS_PAGE.read_text() if make_docs.OPERATORS_PAGE.exists() else ""
    import bpy
    diff = "".join(difflib.unified_diff(have.splitlines(True), want.splitlines(True),
                                        "docs/operators.md (committed)", f"generated under bpy {bpy.app.version_string}",
                                        n=1))
    assert have == want, "docs/operators.md is stale: run `make docs` and commit it\n" + diff[:4000]


@in_blender
def test_operator_reference_lists_every_registered_operator_with_a_tooltip():
    import bpy
    text = (REPO / "docs" / "operators.md").read_text()
    for cat in ("mesh", "object"):
        for name in dir(getattr(bpy.ops, cat)):
            if name.startswith("surface_coords_"):
                op = getattr(getattr(bpy.ops, cat), name)
                assert f"`bpy.ops.{cat}.{name}()`" in text, name
                assert op.get_rna_type().description.strip(), f"{cat}.{name} has no tooltip"
