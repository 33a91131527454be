"""The modules of the core and of the Python package import each other without circles.

A circle means two modules that cannot be read, tested or replaced one without the other: a
lower layer that reaches up. The core's folders are its layers (base, numerics, model, maps,
analysis), and no module uses one above its own. The Rust graph is read from the sources
(``crate::`` and ``super::`` paths outside comments and ``#[cfg(test)]`` modules: a unit test
may use what lies above the code it tests); the Python graph from every import statement, lazy
ones included.
"""

from __future__ import annotations

import ast
import re
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CORE = ROOT / "crates" / "slip-core" / "src"
PACKAGE = ROOT / "python" / "slipfast"


def _strongly_connected(graph: dict[str, set[str]]) -> list[set[str]]:
    """The components of more than one node (Tarjan's algorithm, without recursion)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []
    counter = 0
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.get(child, ())))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = set()
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.add(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(component)
    return found


def _without_tests_and_comments(source: str) -> str:
    source = re.sub(r"//[^\n]*", "", source)
    # A #[cfg(test)] module runs to the end of the file in this crate's layout.
    return source.split("#[cfg(test)]\nmod tests", 1)[0]


def _rust_module(path: Path) -> str:
    parts = list(path.relative_to(CORE).with_suffix("").parts)
    if parts[-1] == "mod":
        parts.pop()
    return "::".join(parts)


def rust_graph() -> dict[str, set[str]]:
    """Module → the modules it uses, for the core's modules and the submodules of folders."""
    modules = {_rust_module(p): p for p in CORE.rglob("*.rs") if p.name != "lib.rs"}
    graph: dict[str, set[str]] = defaultdict(set)
    for name, path in modules.items():
        if path.parent.name == "tests" or path.stem == "tests":
            continue
        code = _without_tests_and_comments(path.read_text(encoding="utf-8"))
        parent = name.rsplit("::", 1)[0] if "::" in name else ""
        for target in re.findall(r"\bcrate::(\w+(?:::\w+)*)", code):
            parts = target.split("::")
            # The longest prefix of the path that is a module (the rest names an item).
            known = [
                p for p in ("::".join(parts[:k]) for k in range(len(parts), 0, -1)) if p in modules
            ]
            if known:
                graph[name].add(known[0])
        for target in re.findall(r"\bsuper::(\w+)", code):
            if parent:
                graph[name].add(f"{parent}::{target}")
        graph[name].discard(name)
        graph[name] = {t for t in graph[name] if t in modules}
    return graph


def _python_module(path: Path) -> str:
    parts = ["slipfast", *path.relative_to(PACKAGE).with_suffix("").parts]
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def python_graph() -> dict[str, set[str]]:
    """Module → the package's modules it imports (``from pkg import sub`` counts as ``sub``)."""
    modules = {_python_module(p) for p in PACKAGE.rglob("*.py")} | {"slipfast._core"}
    graph: dict[str, set[str]] = defaultdict(set)
    for path in PACKAGE.rglob("*.py"):
        name = _python_module(path)
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                if node.module.split(".")[0] != "slipfast":
                    continue
                for alias in node.names:
                    sub = f"{node.module}.{alias.name}"
                    graph[name].add(sub if sub in modules else node.module)
            elif isinstance(node, ast.Import):
                graph[name].update(a.name for a in node.names if a.name in modules)
        graph[name].discard(name)
    return graph


# The core's layers, lowest first: a module may use its own layer and those below.
LAYERS = ["base", "numerics", "model", "maps", "analysis"]


def test_the_graphs_are_read():
    rust = rust_graph()
    assert {"numerics::ode::solver", "numerics::ode::scheme", "model::law"} <= set(rust)
    assert "numerics::ode::scheme" in rust["numerics::ode::solver"]
    assert "model::spring" in rust["model::law"]
    python = python_graph()
    assert "slipfast.hopper" in python["slipfast"]
    # A component is found where there is one.
    assert _strongly_connected({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [
        {"a", "b", "c"}
    ]


def test_the_core_has_no_import_circles():
    assert _strongly_connected(rust_graph()) == []


def test_every_module_of_the_core_sits_in_a_layer_and_uses_none_above_it():
    graph = rust_graph()
    folders = {p.name for p in CORE.iterdir() if p.is_dir()}
    assert folders == set(LAYERS), folders
    assert not [p.name for p in CORE.glob("*.rs") if p.name != "lib.rs"]
    upward = [
        (module, used)
        for module, uses in graph.items()
        for used in uses
        if LAYERS.index(used.split("::")[0]) > LAYERS.index(module.split("::")[0])
    ]
    assert upward == [], upward


def test_the_package_has_no_import_circles():
    assert _strongly_connected(python_graph()) == []
