"""The two wings and their one-way dependencies (DESIGN.md, docs/development.md), checked
statically over every import of the package, ``agents/`` and ``benchmarks/``, function-level
imports included: the library never imports the lab, there is no import cycle between modules
nor between packages, a library import inside a function is of an optional extra and says
which (``the 'train' extra``, ``optional:``, or ``deferred:`` and why), and the laws import
neither MuJoCo nor Gymnasium."""

from __future__ import annotations

import ast
import re
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: The lab: everything that uses the library (DESIGN.md's upper wing).
LAB = ("drrac_gym.cli", "drrac_gym.cli_types", "drrac_gym.evaluation", "drrac_gym.sweep",
       "drrac_gym.reproduce", "drrac_gym.scenarios", "drrac_gym.figures", "drrac_gym.video",
       "drrac_gym.agents", "benchmarks")


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[0] == "agents":
        parts = ["drrac_gym", *parts]
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _sources() -> dict[str, Path]:
    paths = [*ROOT.joinpath("drrac_gym").rglob("*.py"), *ROOT.joinpath("agents").rglob("*.py"),
             *ROOT.joinpath("benchmarks").glob("*.py")]
    return {_module_name(p): p for p in paths}


SOURCES = _sources()


def _resolve(module: str, node: ast.ImportFrom | ast.Import, package: str) -> list[str]:
    """The project modules an import statement names (a ``from x import y`` of a submodule
    ``x.y`` names it; of anything else, ``x``)."""
    if isinstance(node, ast.Import):
        names = [a.name for a in node.names]
    else:
        base = node.module or ""
        if node.level:
            parent = package.split(".")[: len(package.split(".")) - node.level + 1]
            base = ".".join([*parent, base] if base else parent)
        names = [f"{base}.{a.name}" if f"{base}.{a.name}" in SOURCES else base
                 for a in node.names]
    if module.startswith("benchmarks."):
        names = [f"benchmarks.{n}" if f"benchmarks.{n}" in SOURCES else n for n in names]
    out = []
    for name in names:
        while name and name not in SOURCES:
            name = name.rpartition(".")[0]
        if name:
            out.append(name)
    return out


def _imports() -> dict[str, list[tuple[str, bool, int]]]:
    """module -> [(imported module, at module level, line)]."""
    graph: dict[str, list[tuple[str, bool, int]]] = {}
    for module, path in SOURCES.items():
        tree = ast.parse(path.read_text())
        package = module if path.name == "__init__.py" else module.rpartition(".")[0]
        top = {id(n) for n in tree.body} | {id(n) for stmt in tree.body if isinstance(stmt, ast.Try)
                                            for n in stmt.body + stmt.orelse}
        edges = []
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for target in _resolve(module, node, package):
                    if target != module:
                        edges.append((target, id(node) in top, node.lineno))
        graph[module] = edges
    return graph


GRAPH = _imports()


def _is_lab(module: str) -> bool:
    return any(module == p or module.startswith(p + ".") for p in LAB)


def _cycle(edges: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(edges):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_the_library_never_imports_the_lab():
    wrong = [f"{m} -> {t} (line {line})" for m, edges in GRAPH.items() if not _is_lab(m)
             for t, _, line in edges if _is_lab(t)]
    assert wrong == []


def test_no_import_cycle_between_modules():
    edges = {m: {t for t, _, _ in e if t != m and not m.startswith(t + ".")}
             for m, e in GRAPH.items()}
    assert _cycle(edges) is None


def test_no_import_cycle_between_packages():
    def package(module: str) -> str:
        parts = module.split(".")
        return ".".join(parts[:2]) if len(parts) > 1 else module

    edges: dict[str, set[str]] = defaultdict(set)
    for m, e in GRAPH.items():
        for t, _, _ in e:
            if package(t) != package(m) and package(t) != "drrac_gym":
                edges[package(m)].add(package(t))
    assert _cycle(edges) is None


def test_library_function_level_imports_are_of_an_extra_and_say_which():
    for module, path in SOURCES.items():
        if _is_lab(module):
            continue
        lines = path.read_text().splitlines()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for inner in ast.walk(node):
                    if isinstance(inner, (ast.Import, ast.ImportFrom)):
                        block = "\n".join(lines[max(0, inner.lineno - 3):inner.lineno])
                        assert re.search(r"the '\w+' extra|optional:|deferred:", block), (
                            f"{path.relative_to(ROOT)}:{inner.lineno}: "
                            f"{lines[inner.lineno - 1].strip()}")


@pytest.mark.parametrize("module", ["drrac_gym.control.laws", "drrac_gym.control.damping",
                                    "drrac_gym.control.command", "drrac_gym.control.spec", "drrac_gym.control.controller"])
def test_the_laws_know_neither_mujoco_nor_gymnasium(module):
    tree = ast.parse(SOURCES[module].read_text())
    names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    assert not {n for n in names if n.split(".")[0] in ("mujoco", "gymnasium")}
