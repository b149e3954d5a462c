"""The project's import graph: no module takes part in an import cycle, and no module imports
another module's private (``_name``) names.

Every module is parsed with :mod:`ast` (nothing is imported), so the graph holds every import the
code can run: top-level, relative (``from ..mesh.tables import ...``) and lazy (inside a function
or a method). ``from package import name`` counts as importing the submodule ``package.name`` when
there is one, else the package itself. Importing a submodule also runs its parents' ``__init__``,
but that is not counted: a package's ``__init__`` re-exporting its stages is not a cycle with them.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

#: the packages whose modules must take part in no cycle and import no private names of others
CHECKED = ("core", "addon")
#: folders of code that uses the checked packages and may not take their private names either
USERS = ("tests/core", "bench", "scripts")


def module_name(path: Path) -> str:
    """``core/mesh/tables.py`` -> ``core.mesh.tables``; ``core/mesh/__init__.py`` -> ``core.mesh``."""
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def project_modules(packages=("core", "addon")) -> dict[str, Path]:
    """Every module of the given top-level packages: dotted name -> file."""
    out = {}
    for pkg in packages:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            out[module_name(path)] = path
    return out


def _resolve(importer: str, is_package: bool, module: str | None, level: int) -> str:
    """The absolute dotted name of ``from <level dots><module> import ...`` in ``importer``."""
    if level == 0:
        return module or ""
    base = importer.split(".") if is_package else importer.split(".")[:-1]
    base = base[: len(base) - (level - 1)]
    # the extension's root package is the repository root: ``addon``'s ``from .. import core``
    return ".".join(base + ([module] if module else []))


def imports_of(name: str, path: Path, modules: dict) -> list[tuple[str, list[str], int]]:
    """(imported module, names taken from it, line) for every import statement in the file, at any
    depth; only imports of project modules are kept."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    is_package = path.name == "__init__.py"
    typing_only = _type_checking_nodes(tree)
    out = []
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name in modules:
                    out.append((alias.name, [], node.lineno))
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(name, is_package, node.module, node.level)
            taken = []
            for alias in node.names:
                sub = f"{target}.{alias.name}" if target else alias.name
                if sub in modules:
                    out.append((sub, [], node.lineno))
                else:
                    taken.append(alias.name)
            if taken and target in modules:
                out.append((target, taken, node.lineno))
    return out


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    """ids of the nodes inside ``if TYPE_CHECKING:`` blocks: imports for annotations only, which
    never run, so they make no cycle."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and ast.unparse(node.test) in ("TYPE_CHECKING", "typing.TYPE_CHECKING"):
            for stmt in node.body:
                out.update(id(n) for n in ast.walk(stmt))
    return out


def private_attribute_uses(path: Path, modules: dict) -> list[tuple[str, str, int]]:
    """(module, private name, line) for ``m._name`` where ``m`` was bound by ``import project.m as
    m`` or ``from project import m``: the same reach into a module as importing ``_name``."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    bound = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name in modules and alias.asname:
                    bound[alias.asname] = alias.name
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            for alias in node.names:
                if f"{node.module}.{alias.name}" in modules:
                    bound[alias.asname or alias.name] = f"{node.module}.{alias.name}"
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in bound:
            if _private(node.attr):
                out.append((bound[node.value.id], node.attr, node.lineno))
    return out


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def import_graph(packages=CHECKED) -> dict[str, set[str]]:
    """Module -> the project modules it imports, for the modules of ``packages``."""
    modules = project_modules()
    graph = {}
    for name, path in modules.items():
        if name.split(".")[0] in packages:
            graph[name] = {m for m, _, _ in imports_of(name, path, modules) if m != name}
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle ``[a, b, ..., a]`` of ``graph``, or None (depth-first search, iterative)."""
    state = dict.fromkeys(graph, 0)  # 0 unseen, 1 on the current path, 2 done
    for start in sorted(graph):
        if state[start]:
            continue
        path, stack = [start], [iter(sorted(graph[start]))]
        state[start] = 1
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                state[path.pop()] = 2
                stack.pop()
            elif nxt not in graph or state[nxt] == 2:
                continue
            elif state[nxt] == 1:
                return path[path.index(nxt) :] + [nxt]
            else:
                state[nxt] = 1
                path.append(nxt)
                stack.append(iter(sorted(graph[nxt])))
    return None


def test_no_module_of_the_checked_packages_takes_part_in_an_import_cycle():
    cycle = find_cycle(import_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_no_module_imports_another_modules_private_names():
    modules = project_modules()
    checked = {m for m in modules if m.split(".")[0] in CHECKED}
    files = [(n, p) for n, p in modules.items() if n in checked]
    for folder in USERS:
        files += [(module_name(p), p) for p in sorted((ROOT / folder).rglob("*.py"))]
    found = []
    for name, path in files:
        rel = path.relative_to(ROOT)
        for target, taken, line in imports_of(name, path, modules):
            if target in checked and target != name:
                found += [f"{rel}:{line} imports {target}.{t}" for t in taken if _private(t)]
        for target, attr, line in private_attribute_uses(path, modules):
            if target in checked:
                found.append(f"{rel}:{line} uses {target}.{attr}")
    assert not found, "private names used across modules:\n" + "\n".join(found)


# ------------------------------------------------------------------ the checker itself


def test_find_cycle_names_a_planted_cycle_and_accepts_a_chain():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a", "b", "c", "a"]


@pytest.mark.parametrize(
    "importer, is_package, module, level, expected",
    [
        ("core.inside.classify", False, "winding", 1, "core.inside.winding"),
        ("core.inside.classify", False, "mesh.tables", 2, "core.mesh.tables"),
        ("core.mesh", True, "tables", 1, "core.mesh.tables"),
        ("addon.coords", False, None, 2, ""),
        ("core.pipeline", False, "errors", 1, "core.errors"),
    ],
)
def test_relative_imports_resolve_to_the_module_python_loads(importer, is_package, module, level, expected):
    assert _resolve(importer, is_package, module, level) == expected


def test_imports_for_annotations_only_make_no_edge(tmp_path):
    path = tmp_path / "m.py"
    path.write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .b import g\n", encoding="utf-8"
    )
    assert imports_of("pkg.m", path, {"pkg.m": path, "pkg.b": path}) == []


def test_the_graph_holds_lazy_imports_inside_functions(tmp_path):
    path = tmp_path / "m.py"
    path.write_text("def f():\n    from .b import g\n    from . import c\n", encoding="utf-8")
    modules = {"pkg.m": path, "pkg.b": path, "pkg.c": path}
    got = {(m, tuple(t)) for m, t, _ in imports_of("pkg.m", path, modules)}
    assert got == {("pkg.b", ("g",)), ("pkg.c", ())}
