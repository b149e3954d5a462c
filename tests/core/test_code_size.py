"""The size limits of the house rules, kept by a test: no module of ``core/`` or ``addon/`` over 600
lines and no function over 80 (the aim is 500 and 60; DEVELOPING.md, Conventions)."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MAX_FILE_LINES, MAX_FUNCTION_LINES = 600, 80


def _modules():
    return sorted(p for pkg in ("core", "addon") for p in (ROOT / pkg).rglob("*.py"))


def test_no_module_is_over_600_lines():
    long = [
        f"{p.relative_to(ROOT)}: {n}"
        for p in _modules()
        if (n := len(p.read_text().splitlines())) > MAX_FILE_LINES
    ]
    assert _modules(), "no modules found"
    assert not long, "split these modules by concept: " + ", ".join(long)


def test_no_function_is_over_80_lines():
    long = []
    for p in _modules():
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_FUNCTION_LINES:
                    long.append(f"{p.relative_to(ROOT)}:{node.lineno} {node.name} ({n} lines)")
    assert not long, "split these functions: " + ", ".join(long)
