"""The package's shape, read from its sources: imports point down only (no cycle, counting the
imports inside functions, which run as surely as the others, and those for type checkers),
the layers' rules (no MuJoCo in
``hydraulics/`` or ``control/``, Rerun and PyAV only in ``logging/``, ``model/`` below what
runs), and one version."""

from __future__ import annotations

import ast
import tomllib
from collections import defaultdict
from pathlib import Path

import pytest

import hydromj

PACKAGE = Path(hydromj.__file__).parent
ROOT = PACKAGE.parent


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _type_checking_only(node: ast.AST) -> bool:
    """``if TYPE_CHECKING:``: imports for type checkers, never run."""
    return isinstance(node, ast.If) and (
        (isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING")
        or (isinstance(node.test, ast.Attribute) and node.test.attr == "TYPE_CHECKING")
    )


def _run_time_imports(tree: ast.AST, type_only: bool = False):
    """Every import statement that can run (at module level or inside a function); with
    ``type_only``, those for type checkers too (``if TYPE_CHECKING:``)."""
    for node in ast.iter_child_nodes(tree):
        if _type_checking_only(node) and not type_only:
            continue
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node
        yield from _run_time_imports(node, type_only)


def _imported(module: str, path: Path, type_only: bool = False) -> set[str]:
    """What ``module`` imports: every module (of this package or outside it) it names."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in _run_time_imports(tree, type_only):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
            continue
        base = node.module or ""
        if node.level:
            anchor = package.split(".")
            anchor = anchor[: len(anchor) - (node.level - 1)]
            base = ".".join(anchor + ([base] if base else []))
        submodules = {f"{base}.{alias.name}" for alias in node.names} & MODULES.keys()
        found |= submodules or {base}
        if len(submodules) < len(node.names):
            found.add(base)
    return found - {module}


IMPORTS = {module: _imported(module, path) for module, path in MODULES.items()}
"""What each module imports when it runs."""
ANY_IMPORTS = {module: _imported(module, path, True) for module, path in MODULES.items()}
"""The same, with the imports for type checkers."""


def _cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def _internal_edges() -> dict[str, set[str]]:
    return defaultdict(set, {m: IMPORTS[m] & MODULES.keys() for m in MODULES})


def test_the_package_has_no_import_cycle():
    cycles = _cycles(_internal_edges())
    described = ["; ".join(f"{m} -> {sorted(IMPORTS[m] & set(c))}" for m in c) for c in cycles]
    assert not cycles, "import cycles: " + " | ".join(described)


def test_the_cycle_finder_finds_a_cycle():
    """The test above can fail: a made-up three-module loop and a self-contained pair."""
    edges = defaultdict(set, {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"e"}, "e": set()})
    assert _cycles(edges) == [["a", "b", "c"]]


def test_function_level_and_type_only_imports_are_told_apart():
    source = (
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n    import hidden\n"
        "def f():\n    import lazy\n"
    )
    tree = ast.parse(source)
    names = {a.name for node in _run_time_imports(tree) for a in node.names}
    assert names == {"TYPE_CHECKING", "lazy"}
    every = {a.name for node in _run_time_imports(tree, True) for a in node.names}
    assert every == {"TYPE_CHECKING", "lazy", "hidden"}


def _under(folder: str) -> list[str]:
    return [m for m in MODULES if m == f"hydromj.{folder}" or m.startswith(f"hydromj.{folder}.")]


def _outside(found: set[str], roots: tuple[str, ...]) -> set[str]:
    return {name for name in found if name.split(".")[0] in roots or name in roots}


@pytest.mark.parametrize("folder", ["hydraulics", "control"])
def test_numerics_and_control_import_no_mujoco(folder):
    """SciPy integrates the same right-hand side, and the controller runs anywhere."""
    offenders = {m: _outside(IMPORTS[m], ("mujoco",)) for m in _under(folder)}
    assert not {m: f for m, f in offenders.items() if f}


def test_rerun_and_pyav_only_in_logging():
    offenders = {
        m: _outside(IMPORTS[m], ("rerun", "av")) for m in MODULES if m not in _under("logging")
    }
    assert not {m: f for m, f in offenders.items() if f}


LOWER = {
    "hydraulics": ("hydromj.bridge", "hydromj.sim", "hydromj.model", "hydromj.environments"),
    "control": ("hydromj.bridge", "hydromj.sim", "hydromj.model", "hydromj.environments"),
    "bridge": ("hydromj.sim", "hydromj.model", "hydromj.environments", "hydromj.study"),
    "model": ("hydromj.sim", "hydromj.environments", "hydromj.study", "hydromj.view"),
}
"""What each low layer must not import: the layers above it."""


@pytest.mark.parametrize("folder", sorted(LOWER))
def test_low_layers_import_nothing_above_them(folder):
    above = LOWER[folder]
    offenders = {
        m: sorted(n for n in IMPORTS[m] if any(n == a or n.startswith(a + ".") for a in above))
        for m in _under(folder)
    }
    assert not {m: f for m, f in offenders.items() if f}


def test_one_version():
    """The package's version is the distribution's (pyproject.toml)."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert hydromj.__version__ == project["version"]
