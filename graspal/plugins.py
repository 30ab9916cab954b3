"""Plugin discovery through entry points.

Stages: a distribution (graspal itself included) registers each stage class in the entry-point group
``graspal.stages`` under the stage's name; :func:`stages` puts them in pipeline order.

Config groups: a distribution (graspal itself included) declares, in the entry-point group ``graspal.configs``,
a package holding Hydra config groups (``backend/``, ``controller/``, ``network/``,
``motivator/``, …) whose yaml files name their plugin classes by ``_target_``. graspal's
SearchPathPlugin (``hydra_plugins/graspal_searchpath``) appends each such package to Hydra's
search path, so a third party's options appear beside the built-in ones.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import TYPE_CHECKING, Mapping

from graspal.errors import InputError

if TYPE_CHECKING:
    from graspal.stage import Stage

CONFIG_GROUP = "graspal.configs"  # entry-point group naming packages of config groups
STAGE_GROUP = "graspal.stages"  # entry-point group naming stage classes
PLUGIN_GROUPS = ("backend", "controller", "network", "motivator")  # config groups whose options are plugins
PRIMARY_CONFIG = "pkg://graspal.conf.app"  # primary config: config.yaml and experiment/


@dataclass(frozen=True)
class ConfigProvider:
    """One entry point of ``graspal.configs``: a distribution's name and its config package."""

    name: str
    package: str

    @property
    def search_path(self) -> str:
        return f"pkg://{self.package}"


def config_providers() -> list[ConfigProvider]:
    """Every installed provider, graspal's own first, the rest by name (a stable search order)."""
    found = {ep.name: ConfigProvider(ep.name, ep.value) for ep in entry_points(group=CONFIG_GROUP)}
    return sorted(found.values(), key=lambda p: (p.name != "graspal", p.name))


def stages() -> dict[str, Stage]:
    """Every installed stage, one instance each, in pipeline order."""
    from graspal.stage import Stage

    found: dict[str, Stage] = {}
    for ep in entry_points(group=STAGE_GROUP):
        try:
            cls = ep.load()
        except Exception as err:  # a broken third-party package: say which entry point
            raise InputError(f"entry point {STAGE_GROUP} {ep.name} = {ep.value}: cannot load it ({err})") from None
        if not (isinstance(cls, type) and issubclass(cls, Stage)) or getattr(cls, "name", None) != ep.name:
            raise InputError(f"entry point {STAGE_GROUP} {ep.name} = {ep.value}: expected a graspal.stage.Stage"
                             f" subclass named {ep.name!r}")
        found[ep.name] = cls()
    return pipeline_order(found)


def pipeline_order(stages: Mapping[str, Stage]) -> dict[str, Stage]:
    """``stages`` ordered so that each comes after those of its ``after`` that are there (ties by name)."""
    left, ordered = dict(stages), {}
    while left:
        ready = sorted(n for n, s in left.items() if not any(a in left for a in s.after))
        if not ready:
            raise InputError(f"stages {sorted(left)}: their `after` declarations form a cycle")
        ordered[ready[0]] = left.pop(ready[0])
    return ordered
