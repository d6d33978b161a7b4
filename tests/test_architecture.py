"""The package's shape: no import cycles (function-level imports included), no dynamic
imports, every engine reachable through the registry only."""

from __future__ import annotations

import ast
from pathlib import Path

import analysis

ROOT = Path(analysis.__file__).parent


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in ROOT.rglob("*.py")}


def _imports(path: Path, modules: dict[str, Path]) -> set[str]:
    """Every analysis module ``path`` imports, anywhere in the file."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [f"{node.module}.{a.name}" for a in node.names] + [node.module]
        else:
            continue
        for name in names:
            while name and name not in modules:
                name = name.rpartition(".")[0]
            if name.startswith("analysis"):
                found.add(name)
    return found


def test_no_import_cycles():
    modules = _modules()
    graph = {m: _imports(p, modules) - {m} for m, p in modules.items()}
    # a package's __init__ importing its own submodules is not a cycle with them
    for m in graph:
        graph[m] = {d for d in graph[m] if not (m.startswith(d + ".") and d != "analysis")}
    state: dict[str, int] = {}
    cycles = []

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        for dep in sorted(graph[node]):
            if state.get(dep) == 1:
                cycles.append([*stack[stack.index(dep) :], dep])
            elif dep not in state:
                visit(dep, [*stack, dep])
        state[node] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert cycles == []


def test_no_dynamic_imports():
    for path in ROOT.rglob("*.py"):
        text = path.read_text()
        assert "import_module" not in text, path
        assert "__import__" not in text, path


def test_engines_are_named_in_one_place():
    """Outside the engine modules and the registry no module names an engine (the
    conductance laws of analysis.contact may share an engine's name: a law is not an
    engine)."""
    from analysis.dem.engines import ENGINES

    allowed = {ROOT / "dem" / "engines" / f"{e}.py" for e in ENGINES}
    allowed |= {ROOT / "dem" / "engines" / "__init__.py", ROOT / "contact.py"}
    found: list[str] = []
    for path in ROOT.rglob("*.py"):
        if path in allowed:
            continue
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str):
                found.extend(f"{path.name}:{node.lineno} {node.value!r}" for e in ENGINES
                             if node.value == e)  # fmt: skip
    assert found == []
