"""The import layers: no import cycle among the project's modules, and the physics core
(`envs.core`) imports nothing of the project above it nor any third-party package but numpy
and scipy.

Imports are read from the source with `ast`, so every import counts: module level, inside
functions (the renderers' lazy imports) and under `if TYPE_CHECKING:` (a type-only import
still ties the two modules together)."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("envs", "baselines", "agents", "tools")
#: What an `envs.core` module may import besides `envs.core` itself and the standard library.
CORE_THIRD_PARTY = {"numpy", "scipy"}


def module_files() -> dict[str, Path]:
    """Dotted module name → source file of every module under PACKAGES."""
    modules = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return modules


def imported_names(name: str, path: Path) -> set[str]:
    """Every dotted name `name`'s source imports (`from a.b import c` gives a.b and a.b.c)."""
    is_package = path.name == "__init__.py"
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: from the package that holds the module
                package = name.split(".")[: len(name.split(".")) - node.level + is_package]
                base = ".".join(package + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names)
    return names


def import_graph(modules: dict[str, Path]) -> dict[str, set[str]]:
    """Module → the project modules it imports (`from package import name` counts as the
    package, whose __init__ runs, and as the submodule where `name` is one)."""
    graph = {}
    for name, path in modules.items():
        graph[name] = {imported for imported in imported_names(name, path) if imported in modules} - {name}
    return graph


def find_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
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
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    cycles.append(sorted(component))
    return cycles


MODULES = module_files()
GRAPH = import_graph(MODULES)


def test_the_reader_sees_lazy_type_only_and_relative_imports(tmp_path):
    """What a scan of module-level imports would miss (else the tests below prove little)."""
    source = tmp_path / "mod.py"
    source.write_text(
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n    from envs.core.vehicles.planar import PlanarState\n"
        "def f():\n    import envs.render.traction\n    from . import rng\n"
    )
    names = imported_names("envs.core.mod", source)
    assert {"envs.core.vehicles.planar", "envs.render.traction", "envs.core", "envs.core.rng"} <= names
    assert "envs.render.traction" in GRAPH["envs.traction"]  # imported inside render_frame
    assert "envs.core.vehicles.longitudinal" in GRAPH["envs.core.vehicles.planar"]
    assert {"envs", "envs.core", "envs.core.vehicles.planar", "baselines", "agents"} <= set(MODULES)


def test_find_cycles_reports_a_cycle_and_only_a_cycle():
    assert find_cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert find_cycles({"a": {"b"}, "b": set(), "c": {"a", "b"}}) == []


def test_no_import_cycles():
    cycles = find_cycles(GRAPH)
    assert not cycles, "import cycles (each a set of modules importing each other): " + "; ".join(
        " <-> ".join(cycle) for cycle in cycles
    )


CORE = sorted(name for name in MODULES if name == "envs.core" or name.startswith("envs.core."))


def outside_core(name: str, path: Path) -> list[str]:
    """What core module `name` imports from neither envs.core, numpy, scipy nor the stdlib."""
    allowed = set(sys.stdlib_module_names) | CORE_THIRD_PARTY | {"__future__"}
    return sorted(
        imported
        for imported in imported_names(name, path)
        if imported.split(".")[0] not in allowed and imported != "envs.core" and not imported.startswith("envs.core.")
    )


def test_the_core_rule_flags_the_project_above_and_third_parties(tmp_path):
    source = tmp_path / "mod.py"
    source.write_text(
        "import math\nimport numpy as np\nfrom scipy import special\nfrom envs.core import rng\n"
        "def f():\n    from envs.config import build_vehicle\n    import gymnasium\n"
    )
    assert outside_core("envs.core.mod", source) == ["envs.config", "envs.config.build_vehicle", "gymnasium"]


@pytest.mark.parametrize("name", CORE)
def test_core_imports_only_core_numpy_scipy_and_the_standard_library(name):
    outside = outside_core(name, MODULES[name])
    assert not outside, f"{name} imports {outside} from outside envs.core (core may use numpy, scipy, stdlib)"
