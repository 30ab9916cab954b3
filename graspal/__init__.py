"""graspal: self-supervised, intrinsically motivated learning of grasp affordances.

Implements Wong, Takahashi & Grupen (Control Basis self-labelling, 1/3/5-conv predictors) and
Takahashi et al. (intrinsic motivators for active learning, ALC under Q_A and Q_t).

``from graspal import score, rank, choose, ActiveLoop``: the motivators and the usual heuristics (BALD,
margin, least confidence, variation ratio) on any PyTorch classifier or on predicted probabilities, and
a loop over a labelled/unlabelled split (graspal.app.api; ``albl`` builds ALBL over chosen motivators).

The package is built in floors, one folder each (ARCHITECTURE.md): ``core`` at the bottom, the domain packages
above it, ``app`` on top. Modules that once lay loose here keep their old names (:data:`MOVED`): importing
one gives its new module and a DeprecationWarning naming it.
"""

import importlib
import importlib.abc
import importlib.util
import sys
import warnings
from importlib.machinery import ModuleSpec
from importlib.metadata import version
from types import ModuleType
from typing import Any, Sequence

__version__ = version("graspal")  # pyproject.toml's, the one place it is written
__all__ = ["score", "rank", "choose", "ActiveLoop", "albl"]

_CORE = ("errors", "options", "numbers", "trial", "samples", "pool", "artifacts", "atomic", "progress", "signals",
         "dataset_identity")
_APP = ("schema", "config", "plugins", "builtin_options", "help", "rundir", "orchestrator", "stage", "loggers",
        "trainer_groups", "cli", "targets", "job_dirs", "sweep_lock", "api", "stages", "report", "conf")
# Each old name (a module or a package, its submodules with it) -> where it lives now: stated once, here.
MOVED: dict[str, str] = {
    **{f"graspal.{name}": f"graspal.core.{name}" for name in _CORE},
    **{f"graspal.{name}": f"graspal.app.{name}" for name in _APP},
    "graspal.robot_model": "graspal.robot.model",
    "graspal.labelling": "graspal.recording.labelling",
    "graspal.report.cli": "graspal.app.commands.report",
    "graspal.training.cli": "graspal.app.commands.evaluate",
    "graspal.diagnostics.cli": "graspal.app.commands.learnability",
}


def moved(name: str) -> str | None:
    """The module an old dotted ``name`` now is, or None: its own entry, else its innermost moved package's."""
    if name in MOVED:
        return MOVED[name]
    package = max((old for old in MOVED if name.startswith(old + ".")), key=len, default=None)
    return None if package is None else MOVED[package] + name[len(package):]


class _MovedLoader(importlib.abc.Loader):
    """Hands out the module under its new name; the old name becomes an alias of the same module object."""

    def __init__(self, new: str) -> None:
        self.new = new

    def create_module(self, spec: ModuleSpec) -> ModuleType:
        warnings.warn(f"{spec.name} is now {self.new}; the old name goes in a later release",
                      DeprecationWarning, stacklevel=2)
        return importlib.import_module(self.new)

    def exec_module(self, module: ModuleType) -> None:
        """The new module ran when it was imported."""


class _MovedFinder(importlib.abc.MetaPathFinder):
    def find_spec(self, name: str, path: Sequence[str] | None, target: ModuleType | None = None) -> ModuleSpec | None:
        new = moved(name) if name.startswith("graspal.") else None
        return None if new is None else importlib.util.spec_from_loader(name, _MovedLoader(new))


if not any(isinstance(finder, _MovedFinder) for finder in sys.meta_path):
    sys.meta_path.insert(0, _MovedFinder())


def __getattr__(name: str) -> Any:
    """graspal.app.api's functions and ActiveLoop, imported on first use: ``import graspal`` (which every Hydra app's
    plugin scan does, through hydra_plugins) stays free of torch."""
    if name in __all__:
        from graspal.app import api

        return getattr(api, name)
    raise AttributeError(f"module 'graspal' has no attribute {name!r}")
