"""The floors of graspal: every module has one, imports run only down or across, Hydra stays on top.

Read from the source with ``ast`` (nothing is imported), so the walk sees every import, those inside
functions and under ``TYPE_CHECKING`` included. A module's floor is its folder's: ``graspal/<folder>/…`` is on
the floor :data:`FLOORS` gives ``<folder>``. Loose beside the folders lie only the package face and
``__main__``, both on the top floor.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from conftest import REPO

PACKAGE = REPO / "graspal"

# Lowest first, each floor's folders. A module may import modules of its own floor and of the floors below it,
# never above.
FLOORS: dict[str, tuple[str, ...]] = {
    # The vocabulary of both papers as plain data (graspal/core/__init__.py says what).
    "ground": ("core",),
    # The robot and its records: the robot model, Control Basis controllers, backends (pybullet, recorded
    # trials), grasp networks, MCAP recording and labelling trials into samples.
    "robot": ("robot", "control", "backends", "networks", "recording"),
    # Learning from samples: training and its gradient step, learning-curve statistics.
    "learning": ("training", "evaluation"),
    # Which sample to query next (Takahashi et al. 2018 §III-B).
    "motivators": ("motivators",),
    # Loops over the above: the query episode (Takahashi et al. 2018 §IV-D), the label diagnostics.
    "loops": ("query", "diagnostics"),
    # The run: config schemas and Hydra, the run directory, stages and their orchestration, the report,
    # the command lines and the Python API. Only this floor may import hydra or omegaconf.
    "run": ("app",),
}
FACE = ("graspal", "graspal.__main__")  # the package face and the command's entry point, on the top floor
ORDER = list(FLOORS)
CONFIG_FLOOR = "run"
CONFIG_LIBRARIES = ("hydra", "omegaconf")


def module_name(path: Path, root: Path = REPO) -> str:
    parts = path.relative_to(root).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def package_modules(package: Path) -> dict[str, Path]:
    """Every module of the package folder ``package``, by its dotted name."""
    return {module_name(p, package.parent): p for p in sorted(package.rglob("*.py"))}


MODULES: dict[str, Path] = package_modules(PACKAGE)
# Each plugin's package (plugins/<distribution>/<package>/), its own modules: a plugin is a walk of its own.
PLUGINS: dict[str, dict[str, Path]] = {init.parent.name: package_modules(init.parent)
                                       for init in sorted((REPO / "plugins").glob("*/*/__init__.py"))}


def imports(module: str, modules: dict[str, Path] = MODULES) -> set[str]:
    """Every module ``module`` of ``modules`` imports: graspal's and ``modules``' by full name, others by their
    top-level name."""
    known = {**MODULES, **modules}
    path = modules[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([base] if base else [])])
            for alias in node.names:  # `from graspal.motivators import fast` imports graspal.motivators.fast
                found.add(f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base)
    return {name if name in known or name.split(".")[0] == "graspal" else name.split(".")[0] for name in found}


def floor(module: str) -> str | None:
    """The floor ``module`` is on: its folder's (the face and ``__main__``: the top floor's)."""
    if module in FACE:
        return ORDER[-1]
    folder = module.split(".")[1]
    return next((name for name, folders in FLOORS.items() if folder in folders), None)


GRAPH = {module: sorted(name for name in imports(module) if name in MODULES) for module in MODULES}


def test_every_module_has_a_floor_by_its_folder() -> None:
    unplaced = [module for module in MODULES if floor(module) is None]
    assert not unplaced, f"give these modules' folders a floor in tests/test_architecture.py FLOORS: {unplaced}"
    loose = [module for module in MODULES if module.count(".") == 1 and MODULES[module].parent == PACKAGE
             and module not in FACE]
    assert not loose, f"modules loose in graspal/ beside the floors' folders: {loose}"
    folders = {path.name for path in PACKAGE.iterdir() if path.is_dir() and (path / "__init__.py").exists()}
    assert folders == {folder for folders in FLOORS.values() for folder in folders}, "FLOORS and graspal/'s folders differ"


def test_imports_run_down_or_across_never_up() -> None:
    upward = [f"{module} ({floor(module)}) imports {name} ({floor(name)})"
              for module, names in GRAPH.items() for name in names
              if ORDER.index(floor(name)) > ORDER.index(floor(module))]
    assert not upward, "\n".join(upward)


def test_only_the_run_floor_imports_hydra_or_omegaconf() -> None:
    below = [f"{module} ({floor(module)}) imports {name}" for module in MODULES if floor(module) != CONFIG_FLOOR
             for name in sorted(imports(module)) if name in CONFIG_LIBRARIES]
    assert not below, "\n".join(below)


def cycles(graph: dict[str, list[str]]) -> list[str]:
    """Every import circle of ``graph`` (module -> the modules of the graph it imports), as ``a -> b -> a``."""
    found, done, path = [], set(), []

    def visit(module: str) -> None:
        if module in path:
            found.append(" -> ".join([*path[path.index(module):], module]))
            return
        if module in done:
            return
        path.append(module)
        for name in graph[module]:
            visit(name)
        path.pop()
        done.add(module)

    for module in graph:
        visit(module)
    return found


def test_no_import_cycles() -> None:
    assert not cycles(GRAPH), "\n".join(cycles(GRAPH))


def plugin_graph(package: str) -> dict[str, list[str]]:
    modules = PLUGINS[package]
    return {module: sorted(name for name in imports(module, modules) if name in modules) for module in modules}


@pytest.mark.parametrize("package", sorted(PLUGINS))
def test_a_plugin_imports_graspal_and_itself_without_a_circle(package: str) -> None:
    """A plugin may import graspal's modules (its published faces: no ``_private`` one), its own package and
    third-party libraries, never another plugin; and its own modules import one another in no circle."""
    modules = PLUGINS[package]
    wrong = [f"{module} imports {name}" for module in modules for name in sorted(imports(module, modules))
             if name in PLUGINS and name != package or name.split(".")[0] == "graspal" and (
                 name not in MODULES or any(part.startswith("_") for part in name.split(".")))]
    assert not wrong, "\n".join(wrong)
    found = cycles(plugin_graph(package))
    assert not found, "\n".join(found)


def test_graspal_imports_no_plugin() -> None:
    wrong = [f"{module} imports {name}" for module in MODULES for name in sorted(imports(module)) if name in PLUGINS]
    assert not wrong, "\n".join(wrong)


@pytest.mark.parametrize("source, expected", [
    ("from graspal.motivators import fast\n", {"graspal.motivators.fast"}),
    ("from graspal.app import schema\nimport omegaconf.errors\n", {"graspal.app.schema", "omegaconf"}),
    ("def f():\n    from hydra.utils import get_class\n", {"hydra"}),
])
def test_the_walk_sees_each_kind_of_import(tmp_path: Path, source: str, expected: set[str], monkeypatch) -> None:
    path = tmp_path / "probe.py"
    path.write_text(source)
    monkeypatch.setitem(MODULES, "graspal.probe", path)
    assert imports("graspal.probe") == expected
