"""mapnav's modules import one way: no cycles (imports inside functions count too), and the simulator,
the tasks (ground truth) and the mapping never depend on the learned model (`mapnav.robomap`)."""

from __future__ import annotations

import ast
from pathlib import Path

import mapnav

ROOT = Path(mapnav.__file__).resolve().parent
INDEPENDENT_OF_ROBOMAP = ("mapnav.sim", "mapnav.tasks", "mapnav.mapping")
# The base layer (errors, poses, files, YAML, worker pools, the Grounder contract) imports nothing of mapnav above it.
# mapnav.observers belongs to it too but names the navigator's types in annotations (TYPE_CHECKING only).
BASE = ("mapnav.errors", "mapnav.geometry", "mapnav.fileio", "mapnav.yamlfile", "mapnav.backends", "mapnav.grounding")
# Cycles tolerated by name (none): any cycle not listed fails, and so does a listed one that is gone.
KNOWN_CYCLES: list[list[str]] = []


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph() -> dict[str, set[str]]:
    """module -> the mapnav modules it imports anywhere in its file (from the AST)."""
    modules = {_module_name(p): p for p in ROOT.rglob("*.py")}
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for mod, path in modules.items():
        package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                    base = ".".join(anchor + ([base] if base else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
            for t in targets:
                while t and t not in modules:  # `import mapnav.sim.world as w` -> mapnav.sim.world
                    t = t.rpartition(".")[0]
                if t and t != mod and t != "mapnav":
                    graph[mod].add(t)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_graph_is_built_from_the_real_tree():
    g = import_graph()
    assert len(g) > 60 and "mapnav.sim.world" in g["mapnav.sim.env"]
    assert "mapnav.robomap.model" in g["mapnav.robomap.grounder"]


def test_no_import_cycles():
    found = cycles(import_graph())
    new = [c for c in found if c not in KNOWN_CYCLES]
    assert not new, "import cycles: " + "; ".join(" <-> ".join(c) for c in new)
    assert all(c in found for c in KNOWN_CYCLES), "a known cycle is gone: remove it from KNOWN_CYCLES"


def test_simulator_tasks_and_mapping_do_not_import_the_learned_model():
    bad = [f"{m} imports {t}" for m, ts in import_graph().items() if m.startswith(INDEPENDENT_OF_ROBOMAP)
           for t in ts if t.startswith("mapnav.robomap")]
    assert not bad, bad


def test_the_base_layer_imports_only_itself():
    g = import_graph()
    bad = [f"{m} imports {t}" for m in BASE for t in sorted(g[m]) if t not in BASE]
    assert not bad, bad


def test_the_cycle_finder_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
