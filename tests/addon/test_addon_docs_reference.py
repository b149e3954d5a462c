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

    diff = "".join(
        difflib.unified_diff(
            have.splitlines(True),
            want.splitlines(True),
            "docs/operators.md (committed)",
            f"generated under bpy {bpy.app.version_string}",
            n=1,
        )
    )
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


def _tooltips():
    """(where, text) of every tooltip the extension registers: operators, their properties and enum items,
    the property groups their collections hold, the preferences and the 3D view's toggle."""
    import bpy

    spec = importlib.util.spec_from_file_location("make_docs", REPO / "scripts" / "make_docs.py")
    make_docs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_docs)
    structs = []
    for op in make_docs.registered_operators():
        rna = op.get_rna_type()
        yield op.idname_py(), rna.description
        structs.append((op.idname_py(), rna))
    structs.append(("preferences", make_docs.preferences_rna()))
    seen = set()
    while structs:
        where, rna = structs.pop()
        for p in rna.properties:
            if p.identifier in ("rna_type", "name", "bl_idname"):
                continue
            yield f"{where}.{p.identifier}", p.description
            if p.type == "ENUM":
                for item in p.enum_items:
                    yield f"{where}.{p.identifier}[{item.identifier}]", item.description
            if p.type == "COLLECTION" and p.fixed_type.identifier not in seen:
                seen.add(p.fixed_type.identifier)
                structs.append((p.fixed_type.identifier, p.fixed_type))
    for name in make_docs.WINDOW_TOGGLES:
        yield name, bpy.types.WindowManager.bl_rna.properties[name].description


@in_blender
def test_every_tooltip_is_one_line_one_sentence_without_a_trailing_period():
    bad = []
    for where, text in _tooltips():
        body = text.replace("e.g.", "eg").replace("i.e.", "ie")
        if (
            not text.strip()
            or "\n" in text
            or text.rstrip().endswith(".")
            or ". " in body
            or text != text.strip()
            or len(text) > 140
            or not text[0].isupper()
        ):
            bad.append(f"{where}: {text!r}")
    assert not bad, (
        "tooltips must be one capitalised sentence on one line, at most 140 characters, "
        "without a trailing period:\n" + "\n".join(bad)
    )
