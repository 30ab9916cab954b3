"""Plugin discovery through entry points.

Stages: a distribution (graspal itself included) registers each stage class in the entry-point group
``graspal.app.stages`` under the stage's name; :func:`stages` puts them in pipeline order.

Plugin options: a distribution (graspal itself included) names, in the entry-point group ``graspal.configs``,
a list of :class:`graspal.core.options.PluginOption` (``graspal_example.options:OPTIONS``): the options of the
config groups ``backend``, ``controller``, ``network`` and ``motivator`` it adds. graspal registers each in
Hydra's ConfigStore (graspal.app.schema.store_options), so a third party's options appear beside the built-in ones.
"""

from __future__ import annotations

from importlib.metadata import entry_points
from typing import TYPE_CHECKING, Mapping

from graspal.core.errors import InputError
from graspal.core.options import OPTION_GROUP, PluginOption

if TYPE_CHECKING:
    from graspal.app.stage import Stage

STAGE_GROUP = "graspal.stages"  # entry-point group naming stage classes
PLUGIN_GROUPS = ("backend", "controller", "network", "motivator")  # config groups whose options are plugins
PRIMARY_CONFIG = "pkg://graspal.app.conf.app"  # primary config: config.yaml and experiment/


def plugin_options() -> list[PluginOption]:
    """Every installed plugin option, graspal's own first, the rest by provider name (a stable order)."""
    found: dict[tuple[str, str], tuple[str, PluginOption]] = {}
    for ep in sorted(entry_points(group=OPTION_GROUP), key=lambda ep: (ep.name != "graspal", ep.name)):
        where = f"entry point {OPTION_GROUP} {ep.name} = {ep.value}"
        try:
            options = ep.load()
        except Exception as err:  # a broken third-party package: say which entry point
            raise InputError(f"{where}: cannot load it ({err})") from None
        if not isinstance(options, (list, tuple)) or not all(isinstance(o, PluginOption) for o in options):
            raise InputError(f"{where}: expected a list of graspal.core.options.PluginOption")
        for o in options:
            if o.group not in PLUGIN_GROUPS:
                raise InputError(f"{where}: option {o.name!r} of group {o.group!r}; expected one of "
                                 f"{', '.join(PLUGIN_GROUPS)}")
            if (o.group, o.name) in found:
                raise InputError(f"{where}: {o.group}={o.name} is declared by {found[o.group, o.name][0]} already")
            found[o.group, o.name] = (ep.name, o)
    return [o for _, o in found.values()]


def stages() -> dict[str, Stage]:
    """Every installed stage, one instance each, in pipeline order."""
    from graspal.app.stage import Stage

    found: dict[str, Stage] = {}
    for ep in entry_points(group=STAGE_GROUP):
        try:
            cls = ep.load()
        except Exception as err:  # a broken third-party package: say which entry point
            raise InputError(f"entry point {STAGE_GROUP} {ep.name} = {ep.value}: cannot load it ({err})") from None
        if not (isinstance(cls, type) and issubclass(cls, Stage)) or getattr(cls, "name", None) != ep.name:
            raise InputError(f"entry point {STAGE_GROUP} {ep.name} = {ep.value}: expected a graspal.app.stage.Stage"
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
