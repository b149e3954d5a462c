"""The committed docs/python-api.md is what scripts/make_docs.py generates from core.__all__ now."""

import difflib
import importlib.util
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def _make_docs():
    spec = importlib.util.spec_from_file_location("make_docs", REPO / "scripts" / "make_docs.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_python_api_page_is_what_the_generator_writes_from_core_all():
    make_docs = _make_docs()
    want = make_docs.api_markdown()
    have = make_docs.API_PAGE.read_text() if make_docs.API_PAGE.exists() else ""
    diff = "".join(
        difflib.unified_diff(
            have.splitlines(True), want.splitlines(True), "docs/python-api.md (committed)", "generated", n=1
        )
    )
    assert have == want, "docs/python-api.md is stale: run `make docs` and commit it\n" + diff[:4000]


def test_python_api_page_documents_every_public_name_once():
    import core

    text = (REPO / "docs" / "python-api.md").read_text()
    for name in core.__all__:
        assert text.count(f"\n## `{name}`\n") == 1, name
