"""How an option is declared, once: a dataclass field with its one-line description, and a plugin option.

A Config dataclass is both the schema and the documentation of its section: each field is declared
with :func:`option`, whose ``help`` is what ``graspal --help`` prints beside it. A :class:`PluginOption`
is one choice of a config group (``motivator=ee``): graspal registers it in Hydra's ConfigStore as its
class's ``_target_`` and every option's default (graspal.app.schema). Nothing here imports a plugin: a
plugin option names its class by dotted path and holds only its Config, which lives in a module light
enough to import when the command starts (no torch, no pybullet).
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import MISSING
from typing import Any, Mapping

HELP = "help"  # the field metadata key of an option's description
OPTION_GROUP = "graspal.configs"  # entry-point group naming lists of PluginOption (graspal.app.plugins reads it)


def option(default: Any = MISSING, help: str = "") -> Any:
    """A dataclass field with default ``default`` and the one-line description ``help``.

    A list or dict default is copied for each instance; a dataclass type stands for its default instance.
    Without ``default`` the option is mandatory.
    """
    require_help(help)
    metadata = {HELP: help}
    if isinstance(default, type) and dataclasses.is_dataclass(default):
        return dataclasses.field(default_factory=default, metadata=metadata)
    if isinstance(default, (list, dict)):
        return dataclasses.field(default_factory=lambda: copy.deepcopy(default), metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def require_help(help: str) -> None:
    """An option's description is one non-empty line."""
    if not help or "\n" in help:
        raise ValueError(f"an option's help must be one non-empty line, not {help!r}")


def help_of(field: dataclasses.Field) -> str:
    """The field's description ("" for a field not declared with :func:`option`)."""
    return str(field.metadata.get(HELP, ""))


@dataclasses.dataclass(frozen=True)
class PluginOption:
    """One option of a plugin config group: ``group=name`` builds ``target`` from ``config`` (with ``values``)."""

    group: str  # the config group: "backend", "controller", "network", "motivator"
    name: str  # the option's name on the command line: motivator=ee
    target: str  # the plugin class, by dotted path (its module is imported only when it is built)
    config: type  # the class's Config dataclass: every option and its description
    help: str  # one line: what choosing it means
    values: Mapping[str, Any] = dataclasses.field(default_factory=dict)  # defaults of this option over Config's

    def __post_init__(self) -> None:
        require_help(self.help)
        if not dataclasses.is_dataclass(self.config):
            raise TypeError(f"{self.group}={self.name}: config must be a dataclass, not {self.config!r}")
        fields = [f.name for f in dataclasses.fields(self.config)]
        if unknown := sorted(set(self.values) - set(fields)):
            raise TypeError(f"{self.group}={self.name}: values names {', '.join(unknown)}, not options of"
                            f" {self.config.__qualname__}; expected some of {', '.join(fields)}")
