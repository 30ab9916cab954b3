"""The run's config schema, built from the registered stages and stored in Hydra's ConfigStore.

Top-level keys, then one section per stage that has options (its ``Config``, declared beside the
stage), then the plugin groups, each checked against its chosen plugin class's own ``Config``
(graspal.schema), then Lightning's groups in lightning-hydra-template's manner (``trainer``,
``logger``, ``callbacks``: nodes with ``_target_``, checked when the run is planned). Ranges are
checked in ``__post_init__``.
"""

from __future__ import annotations

from dataclasses import dataclass, make_dataclass
from typing import Any, Mapping, Optional

from hydra.core.config_store import ConfigStore

from graspal.options import option
from graspal.plugins import PLUGIN_GROUPS
from graspal.stage import Stage


@dataclass
class FabricConfig:
    """Lightning Fabric settings for the whole run."""

    accelerator: str = option("auto", '"auto" takes a GPU when one is present, else the CPU')
    precision: str = option("32-true", 'Fabric precision, e.g. "32-true", "bf16-mixed"')


def _summary(schema: type) -> str:
    """The first line of a Config's docstring: its section's description in --help."""
    return (schema.__doc__ or "").strip().splitlines()[0]


def root_config(stages: Mapping[str, Stage]) -> type:
    """The top level of a graspal run over ``stages`` (in pipeline order)."""
    chosen = [name for name, stage in stages.items() if stage.default]
    return make_dataclass("RootConfig", [
        ("seed", int, option(0, "seeds trials, labels' frame choice, network init and queries")),
        ("task_name", str, option("graspal", "names the run: its output directory, logs and report")),
        ("tags", list[str], option([], "labels of the run in its manifest, logs and report")),
        ("stages", list[str], option(chosen, "which stages to run (they run in pipeline order)")),
        ("from_run", Optional[str], option(None, "an earlier run whose artifacts later stages may read")),
        ("fabric", FabricConfig, option(FabricConfig, _summary(FabricConfig))),
        *((name, stage.Config, option(stage.Config, _summary(stage.Config))) for name, stage in stages.items()
          if stage.Config),
        *((group, Any, option(None, f"the chosen {group} plugin ({group}=<option>), checked against its class's Config"))
          for group in PLUGIN_GROUPS),
        ("trainer", Any, option(None, "Lightning Trainer options of the train stage (trainer group)")),
        ("logger", Any, option(None, "the run's Lightning loggers by name (logger group; ~logger: none)")),
        ("callbacks", Any, option(None, "Lightning callbacks of the train stage by name (callbacks group)")),
    ])


def store(stages: Mapping[str, Stage]) -> None:
    """Register the schema as ``graspal_schema`` for conf/config.yaml's defaults list."""
    ConfigStore.instance().store(name="graspal_schema", node=root_config(stages))
