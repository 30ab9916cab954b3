"""What a stage is (:class:`Stage`, with its defaults) and what it sees when it runs (:class:`StageContext`).

A stage is a plugin like any other: a class registered in the entry-point group ``graspal.stages``
(graspal's own five are registered there too), found by :func:`graspal.app.plugins.stages`. Its place in
the pipeline is declared by ``after``: the stages it runs after whenever both are chosen.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Mapping

from omegaconf import DictConfig

from graspal.app import schema
from graspal.app.rundir import RunDir


class Stage:
    """One step of the pipeline. A stage sets ``name`` and ``run``; every other member has a default."""

    name: ClassVar[str]
    after: ClassVar[tuple[str, ...]] = ()  # stages it runs after when both are chosen (its place in the order)
    inputs: ClassVar[tuple[str, ...]] = ()  # earlier stages whose artifacts it reads
    optional_inputs: ClassVar[tuple[str, ...]] = ()  # earlier stages read when present (their fingerprints count)
    sections: ClassVar[tuple[str, ...]] = ()  # config sections whose values the stage's artifacts depend on
    needs_backend: ClassVar[bool] = False  # whether `backend` must be chosen (`+backend=…`)
    derived: ClassVar[bool] = False  # it only summarises others: a changed fingerprint reruns it, never refuses
    default: ClassVar[bool] = True  # whether `stages` holds it unless the command chooses
    Config: ClassVar[type | None] = None  # dataclass schema of cfg[name]; None: the stage has no section

    def check(self, cfg: DictConfig, settings: Any) -> None:
        """Refuse, at planning, settings that depend on other sections (the stage's own are checked already)."""

    def check_libraries(self, cfg: DictConfig, settings: Any) -> None:
        """Refuse, last in the plan, settings that only a library the work loads can judge (the train stage's
        Trainer arguments: Lightning), so that a command refused for anything else is refused before it loads."""

    def sections_for(self, cfg: DictConfig, settings: Any) -> tuple[str, ...]:
        """The sections its artifacts depend on, where they depend on the settings; ``sections`` by default."""
        return self.sections

    def fingerprinted(self, sections: dict[str, Any]) -> dict[str, Any]:
        """The resolved sections as the fingerprint and the manifest take them: the sections themselves by
        default; a stage may leave out values its results do not depend on."""
        return sections

    def run(self, ctx: StageContext) -> dict[str, Any]:
        """Do the stage's work into ``ctx.out``; return its headline figures."""
        raise NotImplementedError(f"stage {self.name!r} has no run()")


@dataclass
class StageContext:
    """What a stage sees: the config, its output directory, its inputs and the Fabric."""

    cfg: DictConfig
    run: RunDir
    out: Path
    inputs: dict[str, Path]
    fabric: Any  # lightning.fabric.Fabric
    settings: Any = None  # the stage's own checked Config instance
    options: Mapping[str, str] = field(default_factory=dict)  # plugin group -> the option the command chose
    _plugins: dict[tuple, Any] = field(default_factory=dict)

    def option(self, group: str) -> str:
        """The name of the plugin chosen in ``group``: its option ("ee"), else (a config not composed from
        options) its class's name."""
        return self.options.get(group) or str(self.cfg[group]._target_).rsplit(".", 1)[-1]

    def plugin(self, group: str, **extra: Any) -> Any:
        """The plugin chosen in ``group``, built once per set of keyword arguments from its checked config."""
        key = (group, tuple(sorted(extra.items())))
        if key not in self._plugins:
            self._plugins[key] = schema.build(self.cfg[group], group, **extra)
        return self._plugins[key]
