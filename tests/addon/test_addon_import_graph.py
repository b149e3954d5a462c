"""The add-on's import graph, read from the source with ``ast`` (no Blender): no module takes part in an
import cycle (a function-level import counts: it only delays the cycle), and no module imports another
module's private (``_name``) names."""

import ast
from pathlib import Path

from sc_harness import REPO

PACKAGE = "addon"


def module_name(path: Path, root: Path) -> str:
    """'addon.ops.base' for root/addon/ops/base.py ('addon.ops' for its __init__.py)."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def resolve(importer: str, is_package: bool, level: int, target: str | None) -> str:
    """The absolute module a relative ``from`` import of ``importer`` names."""
    base = importer.split(".") if is_package else importer.split(".")[:-1]
    base = base[: len(base) - (level - 1)] if level > 1 else base
    return ".".join(base + ([target] if target else []))


def imports(root: Path, package: str = PACKAGE) -> dict:
    """{module: {(imported module, imported name or None), ...}} for every module under root/package,
    top-level and function-level imports alike, only those inside ``package``."""
    modules = {module_name(p, root): p for p in (root / package).rglob("*.py")}
    graph = {}
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        got = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom) and node.level:
                target = resolve(name, is_package, node.level, node.module)
                for alias in node.names:
                    sub = f"{target}.{alias.name}"
                    got.add((sub, None) if sub in modules else (target, alias.name))
            elif isinstance(node, ast.Import):
                got |= {(a.name, None) for a in node.names if a.name.split(".")[0] == package}
        graph[name] = {(m, n) for m, n in got if m in modules and m != name}
    return graph


def cycles(graph: dict) -> list:
    """Every import cycle, as a list of modules (a depth-first search; each cycle found once per entry)."""
    edges = {m: sorted({t for t, _ in targets}) for m, targets in graph.items()}
    found, state, stack = [], {}, []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for t in edges.get(m, []):
            if state.get(t) == "open":
                found.append(stack[stack.index(t) :] + [t])
            elif t not in state:
                visit(t)
        stack.pop()
        state[m] = "done"

    for m in sorted(edges):
        if m not in state:
            visit(m)
    return found


def test_no_addon_module_takes_part_in_an_import_cycle():
    found = cycles(imports(REPO))
    assert not found, "import cycles: " + "; ".join(" -> ".join(c) for c in found)


def test_no_addon_module_imports_a_private_name_of_another():
    private = [
        f"{m} imports {t}.{n}"
        for m, targets in imports(REPO).items()
        for t, n in targets
        if n is not None and n.startswith("_")
    ]
    assert not private, "; ".join(sorted(private))


def private_uses(root: Path, package: str = PACKAGE) -> list:
    """'module uses other._name' for every attribute ``_name`` read off a module of ``package`` that
    ``module`` imported (``from .. import other`` then ``other._cache.clear()``)."""
    out = []
    for path in (root / package).rglob("*.py"):
        tree = ast.parse(path.read_text(), str(path))
        bound = {
            (a.asname or a.name)
            for node in ast.walk(tree)
            if isinstance(node, ast.ImportFrom) and node.level
            for a in node.names
        }
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Attribute)
                and isinstance(node.value, ast.Name)
                and node.value.id in bound
                and node.attr.startswith("_")
                and not node.attr.startswith("__")
            ):
                out.append(f"{module_name(path, root)} uses {node.value.id}.{node.attr}")
    return sorted(out)


def test_no_addon_module_reads_a_private_name_of_another():
    found = private_uses(REPO)
    assert not found, "; ".join(found)


def test_the_graph_check_finds_a_planted_cycle_and_a_private_import(tmp_path):
    """The checks themselves: a cycle made of a function-level import, and a private name imported."""
    pkg = tmp_path / PACKAGE
    (pkg / "ops").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from .ops import a\n")
    (pkg / "ops" / "__init__.py").write_text("")
    (pkg / "ops" / "a.py").write_text("from ..outputs import b\n")
    (pkg / "outputs").mkdir()
    (pkg / "outputs" / "__init__.py").write_text("")
    (pkg / "outputs" / "b.py").write_text("def f():\n    from ..ops.a import _hidden\n")
    (pkg / "ops" / "c.py").write_text("from ..outputs import b\n\nb._cache.clear()\n")
    graph = imports(tmp_path)
    assert graph["addon.outputs.b"] == {("addon.ops.a", "_hidden")}
    assert ["addon.ops.a", "addon.outputs.b", "addon.ops.a"] in cycles(graph)
    assert private_uses(tmp_path) == ["addon.ops.c uses b._cache"]
