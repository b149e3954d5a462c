"""The size limits of the house rules, kept by a test: no module of ``core/`` or ``addon/`` over 500
lines, no function over 60 and no class over 200 (DEVELOPING.md, Conventions).

The few places allowed over a limit are listed in ``EXCEPTIONS`` with the reason; a function kept
whole because splitting it would hide the mathematics says why in a comment at the function too."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MAX_FILE_LINES, MAX_FUNCTION_LINES, MAX_CLASS_LINES = 500, 60, 200

# "path" for a module, "path::Qualified.name" for a function or class: why it may stay over.
EXCEPTIONS: dict[str, str] = {}


def _modules():
    return sorted(p for pkg in ("core", "addon") for p in (ROOT / pkg).rglob("*.py"))


def _definitions(tree, prefix=""):
    """(qualified name, node) of every function and class in ``tree``, nested ones included."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            name = prefix + node.name
            yield name, node
            yield from _definitions(node, name + ".")
        else:
            yield from _definitions(node, prefix)


def _over(kinds, limit):
    long = []
    for p in _modules():
        rel = p.relative_to(ROOT).as_posix()
        for name, node in _definitions(ast.parse(p.read_text())):
            n = node.end_lineno - node.lineno + 1
            if isinstance(node, kinds) and n > limit and f"{rel}::{name}" not in EXCEPTIONS:
                long.append(f"{rel}:{node.lineno} {name} ({n} lines)")
    return long


def test_no_module_is_over_500_lines():
    long = [
        f"{rel}: {n}"
        for p in _modules()
        if (n := len(p.read_text().splitlines())) > MAX_FILE_LINES
        and (rel := p.relative_to(ROOT).as_posix()) not in EXCEPTIONS
    ]
    assert _modules(), "no modules found"
    assert not long, "split these modules by concept: " + ", ".join(long)


def test_no_function_is_over_60_lines():
    long = _over((ast.FunctionDef, ast.AsyncFunctionDef), MAX_FUNCTION_LINES)
    assert not long, "split these functions: " + ", ".join(long)


def test_no_class_is_over_200_lines():
    long = _over(ast.ClassDef, MAX_CLASS_LINES)
    assert not long, "give these classes one job each: " + ", ".join(long)


def test_every_exception_is_still_needed():
    """An entry whose place is back within its limit (or gone) is removed, so the list stays exact."""
    sizes = {}
    for p in _modules():
        rel = p.relative_to(ROOT).as_posix()
        src = p.read_text()
        sizes[rel] = (len(src.splitlines()), MAX_FILE_LINES)
        for name, node in _definitions(ast.parse(src)):
            limit = MAX_CLASS_LINES if isinstance(node, ast.ClassDef) else MAX_FUNCTION_LINES
            sizes[f"{rel}::{name}"] = (node.end_lineno - node.lineno + 1, limit)
    stale = [key for key in EXCEPTIONS if key not in sizes or sizes[key][0] <= sizes[key][1]]
    assert not stale, "remove these exceptions, they are within their limits: " + ", ".join(stale)
