"""The run's config schema, built from the registered stages and stored in Hydra's ConfigStore.

Top-level keys, then one section per stage that has options (its ``Config``, declared beside the
stage), then the plugin groups, each checked against its chosen plugin class's own ``Config``
(graspal.app.schema), then Lightning's groups in lightning-hydra-template's manner (``trainer``,
``logger``, ``callbacks``: nodes with ``_target_``, checked when the run is planned). Ranges are
checked in ``__post_init__``.

Every section is checked whether or not its stage runs (:func:`check_sections`), and a configuration Hydra
refuses while composing it (an unknown key, a value of the wrong type, an unknown group option, an override it
cannot parse) is one line naming the key and what it takes (:func:`config_error`); a renamed option names its
new name (:data:`RENAMED`).
"""

from __future__ import annotations

import dataclasses
import difflib
import re
import typing
from dataclasses import dataclass, make_dataclass
from typing import Any, Mapping, Optional

from hydra.core.config_store import ConfigStore
from hydra.errors import MissingConfigException, OverrideParseException
from omegaconf import DictConfig
from omegaconf.errors import ConfigKeyError, OmegaConfBaseException, ValidationError

from graspal.app import schema
from graspal.app.plugins import PLUGIN_GROUPS
from graspal.app.plugins import stages as registered_stages
from graspal.app.stage import Stage
from graspal.core.errors import ConfigError
from graspal.core.options import option

RENAMED = {  # an option's earlier name -> its name now
    "train.epochs": "trainer.max_epochs",
    "train.log_every_n_steps": "trainer.log_every_n_steps",
}


@dataclass
class FabricConfig:
    """Lightning Fabric settings for the whole run."""

    accelerator: str = option("auto", '"auto" takes a GPU when one is present, else the CPU')
    precision: str = option("32-true", 'Fabric precision, e.g. "32-true", "bf16-mixed"')


def _summary(schema: type) -> str:
    """The first paragraph of a Config's docstring, on one line and without markup: its section's description
    in --help."""
    paragraph = (schema.__doc__ or "").strip().split("\n\n")[0]
    return " ".join(paragraph.split()).replace("``", "")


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
        ("callbacks", Any, option(None, "Lightning callbacks of the train stage by name (callbacks group), beside its own"
                                    " ModelCheckpoint (best.ckpt) and EarlyStopping (train.patience)")),
    ])


def store(stages: Mapping[str, Stage]) -> None:
    """Register the schema as ``graspal_schema`` for conf/config.yaml's defaults list."""
    ConfigStore.instance().store(name="graspal_schema", node=root_config(stages))


def check_sections(cfg: DictConfig, stages: Mapping[str, Stage]) -> dict[str, Any]:
    """Every stage's section checked against its Config, and its cross-section checks, whether or not the stage
    is chosen; keys of no section and options renamed refused. Return each stage's settings (None: no Config)."""
    known = {f.name for given in (registered_stages(), stages) for f in dataclasses.fields(root_config(given))}
    for old, new in RENAMED.items():
        section, _, key = old.partition(".")
        if isinstance(cfg.get(section), DictConfig) and key in cfg[section]:
            raise ConfigError(renamed(old))
    unknown = sorted(set(cfg) - known)
    if unknown:
        raise ConfigError(unknown_key(unknown[0], known))
    settings = {}
    for name, stage in stages.items():
        settings[name] = schema.to_schema(stage.Config, cfg.get(name), name) if stage.Config else None
        stage.check(cfg, settings[name])
    return settings


def check_libraries(cfg: DictConfig, stages: Mapping[str, Stage], settings: Mapping[str, Any]) -> None:
    """Every stage's checks that need the libraries its work loads (Stage.check_libraries), whether or not the
    stage is chosen: the plan's last, after every check that needs none."""
    for name, stage in stages.items():
        stage.check_libraries(cfg, settings[name])


def renamed(old: str) -> str:
    return f"{old}: renamed {RENAMED[old]}; use {RENAMED[old]}=…"


def unknown_key(key: str, known: typing.Iterable[str], where: str = "the run") -> str:
    """``key: unknown key`` with the closest known one, and what ``where`` takes."""
    name = key.rpartition(".")[2]
    known = sorted(known)
    close = difflib.get_close_matches(name, known, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return f"{key}: unknown key{hint}; {where} takes {', '.join(known)}"


def _omegaconf_line(err: OmegaConfBaseException) -> str:
    """One line of an OmegaConf error met composing the config: the key, and what it takes."""
    key, owner = str(getattr(err, "full_key", "") or getattr(err, "key", "") or "?"), getattr(err, "object_type", None)
    if key in RENAMED:
        return renamed(key)
    parent = getattr(err, "parent_node", None)
    if isinstance(err, (ConfigKeyError, AttributeError)) and "not in" in str(err):
        known = ([f.name for f in dataclasses.fields(owner)] if dataclasses.is_dataclass(owner)
                 else list(parent.keys()) if isinstance(parent, DictConfig) else [])
        section = key.rpartition(".")[0]
        line = unknown_key(key, known, section or "the run")
        return line if dataclasses.is_dataclass(owner) else f"{line} (add another with +{key}=…)"
    if isinstance(err, ValidationError) and dataclasses.is_dataclass(owner):
        hint = typing.get_type_hints(owner).get(str(err.key))
        if hint is not None:
            return f"{key}={err.value!r}: expected {schema.type_name(hint)}"
    return f"{key}: {str(err).splitlines()[0]}" if key != "?" else str(err).splitlines()[0]


_OWN_CALLBACKS = ("; the train stage runs Lightning's EarlyStopping and ModelCheckpoint itself (best.ckpt on"
                  " val_accuracy): set train.patience and train.checkpoint_every")
INSTEAD = {  # group options a lightning-hydra-template user looks for, and what graspal has instead
    "callbacks/early_stopping": _OWN_CALLBACKS,
    "callbacks/model_checkpoint": _OWN_CALLBACKS,
    "callbacks/none": "; callbacks=none is now callbacks=default (no callbacks beyond the train stage's own)",
}


def config_error(err: Exception) -> ConfigError:
    """A Hydra or OmegaConf error met composing the config, as one line naming the key or override."""
    lines = [line.strip() for line in str(err).splitlines() if line.strip()]
    if isinstance(err, MissingConfigException) and err.options is not None:
        found = re.search(r"Could not find '([^']+)'", str(err))
        group, _, name = (found.group(1) if found else "?/?").rpartition("/")
        return ConfigError(f"{group}={name}: Could not find '{group}/{name}'. Available options in '{group}':"
                           f" {', '.join(sorted(err.options))}"  # Hydra's words, on one line
                           f"{INSTEAD.get(f'{group}/{name}', '')}")
    if isinstance(err, OverrideParseException):
        where = f"{err.override}: " if err.override else ""
        return ConfigError(f"{where}cannot parse this override ({lines[1] if len(lines) > 2 else lines[0]});"
                           " expected key=value")
    if isinstance(err.__cause__, OmegaConfBaseException):
        return ConfigError(_omegaconf_line(err.__cause__))
    if isinstance(err, OmegaConfBaseException):
        return ConfigError(_omegaconf_line(err))
    return ConfigError(lines[0] if lines else type(err).__name__)
