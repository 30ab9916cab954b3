"""The run's config schema, built from the registered stages and stored in Hydra's ConfigStore.

Top-level keys, then one section per stage that has options (its ``Config``, declared beside the
stage), then the plugin groups, each checked against its chosen plugin class's own ``Config``
(graspal.schema), then Lightning's groups in lightning-hydra-template's manner (``trainer``,
``logger``, ``callbacks``: nodes with ``_target_``, checked when the run is planned). Ranges are
checked in ``__post_init__``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, make_dataclass
from typing import Any, Mapping, Optional

from hydra.core.config_store import ConfigStore

from graspal.plugins import PLUGIN_GROUPS
from graspal.stage import Stage


@dataclass
class FabricConfig:
    """Lightning Fabric settings for the whole run."""

    accelerator: str = "auto"  # "auto" takes a GPU when one is present, else the CPU
    precision: str = "32-true"  # Fabric precision, e.g. "32-true", "bf16-mixed"


def root_config(stages: Mapping[str, Stage]) -> type:
    """The top level of a graspal run over ``stages`` (in pipeline order)."""
    chosen = [name for name, stage in stages.items() if stage.default]
    return make_dataclass("RootConfig", [
        ("seed", int, field(default=0)),  # seeds trials, labels' frame choice, network init and queries
        ("task_name", str, field(default="graspal")),  # names the run: its output directory, logs and report
        ("tags", list[str], field(default_factory=list)),  # labels of the run in its manifest, logs and report
        ("stages", list[str], field(default_factory=lambda: list(chosen))),  # which stages to run
        ("from_run", Optional[str], field(default=None)),  # an earlier run whose artifacts later stages may read
        ("fabric", FabricConfig, field(default_factory=FabricConfig)),
        *((name, stage.Config, field(default_factory=stage.Config)) for name, stage in stages.items() if stage.Config),
        *((group, Any, field(default=None)) for group in PLUGIN_GROUPS),
        ("trainer", Any, field(default=None)),  # Lightning Trainer options of the train stage (trainer group)
        ("logger", Any, field(default=None)),  # the run's Lightning loggers by name (logger group; null: none)
        ("callbacks", Any, field(default=None)),  # Lightning callbacks of the train stage by name (callbacks group)
    ])


def store(stages: Mapping[str, Stage]) -> None:
    """Register the schema as ``graspal_schema`` for conf/config.yaml's defaults list."""
    ConfigStore.instance().store(name="graspal_schema", node=root_config(stages))
