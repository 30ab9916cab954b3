"""The floors of graspal: every module has one, imports run only down or across, Hydra stays on top.

Read from the source with ``ast`` (nothing is imported), so the walk sees every import, those inside
functions and under ``TYPE_CHECKING`` included. A new module must be given a floor in :data:`FLOORS`:
an entry ``graspal.x.*`` places the package ``graspal.x`` and every module in it, a plain entry places
that one module (and wins over a package entry).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from conftest import REPO

PACKAGE = REPO / "graspal"

# Lowest first. A module may import modules of its own floor and of the floors below it, never above.
FLOORS: dict[str, tuple[str, ...]] = {
    # The vocabulary of both papers as plain data: trials, controller states and labels γ, samples,
    # the pool and its candidates, the errors of bad input, how an option is declared, progress bars, the
    # run's artifacts (each file's path, writer and checked reader), files replaced whole (unique temporary
    # names, full-disk errors), the command's signals, the numbers an option may hold.
    "ground": ("graspal.errors", "graspal.options", "graspal.trial", "graspal.samples", "graspal.pool",
               "graspal.progress", "graspal.artifacts", "graspal.atomic", "graspal.signals", "graspal.dataset_identity",
               "graspal.numbers"),
    # The robot and its records: Control Basis controllers, the robot model, backends (pybullet, recorded
    # trials), grasp networks, MCAP recording, labelling trials into samples.
    "robot": ("graspal.control.*", "graspal.robot_model", "graspal.backends.*", "graspal.networks.*",
              "graspal.recording.*", "graspal.labelling"),
    # Learning from samples: training and its gradient step, learning-curve statistics.
    "learning": ("graspal.training.*", "graspal.evaluation.*"),
    # Which sample to query next (000 §III-B).
    "motivators": ("graspal.motivators.*",),
    # Loops over the above: the query episode (000 §IV-D), the label diagnostics.
    "loops": ("graspal.query.*", "graspal.diagnostics.*"),
    # The run: config schemas and Hydra, the run directory, stages and their orchestration, the report,
    # the command lines, the Python API and the package face that exports it. Only this floor may import
    # hydra or omegaconf.
    "run": ("graspal.schema", "graspal.config", "graspal.plugins", "graspal.builtin_options", "graspal.help",
            "graspal.rundir", "graspal.orchestrator", "graspal.stage", "graspal.loggers", "graspal.trainer_groups",
            "graspal.stages.*", "graspal.report.*", "graspal.cli", "graspal.__main__",
            "graspal.diagnostics.cli", "graspal.training.cli", "graspal.api", "graspal", "graspal.targets",
            "graspal.job_dirs", "graspal.sweep_lock"),
}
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
    """The floor ``module`` is placed on: its own entry, else its innermost package's ``.*`` entry."""
    for floor_name, entries in FLOORS.items():
        if module in entries:
            return floor_name
    packages = [(entry[:-2], name) for name, entries in FLOORS.items() for entry in entries if entry.endswith(".*")]
    inside = [(len(package), name) for package, name in packages if module == package or module.startswith(package + ".")]
    return max(inside)[1] if inside else None


GRAPH = {module: sorted(name for name in imports(module) if name in MODULES) for module in MODULES}


def test_every_module_has_a_floor() -> None:
    unplaced = [module for module in MODULES if floor(module) is None]
    assert not unplaced, f"give these modules a floor in tests/test_architecture.py FLOORS: {unplaced}"
    entries = [entry.removesuffix(".*") for entries in FLOORS.values() for entry in entries]
    assert not [e for e in entries if e not in MODULES], "FLOORS names modules that do not exist"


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
    ("from graspal import schema\nimport omegaconf.errors\n", {"graspal.schema", "omegaconf"}),
    ("def f():\n    from hydra.utils import get_class\n", {"hydra"}),
])
def test_the_walk_sees_each_kind_of_import(tmp_path: Path, source: str, expected: set[str], monkeypatch) -> None:
    path = tmp_path / "probe.py"
    path.write_text(source)
    monkeypatch.setitem(MODULES, "graspal.probe", path)
    assert imports("graspal.probe") == expected
