"""The ``trainer`` and ``callbacks`` groups (lightning-hydra-template's manner): checked when the run is
planned, instantiated with ``hydra.utils.instantiate`` for the train stage (graspal.training.trainer
adds graspal's own settings)."""

from __future__ import annotations

import inspect
import logging
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator, Mapping

import lightning as L
from hydra.utils import instantiate
from lightning.fabric.utilities.exceptions import MisconfigurationException
from omegaconf import DictConfig, OmegaConf

from graspal.app.rundir import paths_inside
from graspal.app.targets import built_group, checked_class
from graspal.app.trainer_numbers import check_trainer_numbers
from graspal.core.errors import ConfigError
from graspal.training.fit import twin_of_selection
from graspal.training.trainer import OWNED, TrainerFactory, build_trainer

log = logging.getLogger(__name__)


def trainer_factory(options: Mapping[str, Any], announce: bool = True) -> TrainerFactory:
    """The Trainer ``options`` describe (``_target_``: lightning.pytorch.Trainer or a subclass), waiting for
    graspal's own settings; options that are nodes with a ``_target_`` (a profiler) are instantiated too.
    ``announce``: log it (the train stage's build, not the plan's check)."""
    target = options.get("_target_")
    checked_class(target, "trainer", L.Trainer, "lightning.pytorch.Trainer")
    if announce:
        log.info("trainer: instantiating <%s>", target)
    return instantiate(options, _partial_=True, _convert_="all")


GRASPAL_CHOSEN = ("_target_", "max_epochs", "accelerator", "precision", "log_every_n_steps", "enable_model_summary")


def fingerprinted(options: Mapping[str, Any]) -> dict[str, Any]:
    """The Trainer options a run's results depend on: those graspal chooses (GRASPAL_CHOSEN) and every other
    at a value other than Lightning's default. trainer/default.yaml lists arguments at Lightning's defaults so
    that they override without ``+``; a run with one listed at its default is the run without it."""
    defaults = {k: p.default for k, p in inspect.signature(L.Trainer.__init__).parameters.items()}
    return {k: v for k, v in options.items() if k in GRASPAL_CHOSEN or k not in defaults or v != defaults[k]}


@contextmanager
def quiet_lightning() -> Iterator[None]:
    """Lightning's INFO records (``GPU available: …``) held back: a Trainer built to check the options at
    planning is built again by the train stage, which reports it."""
    loggers = [logging.getLogger(name) for name in ("lightning.pytorch", "lightning.fabric")]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.WARNING)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels):
            logger.setLevel(level)


def check_trainer(options: Mapping[str, Any] | None) -> None:
    """Refuse, before any work, Trainer options that Lightning or graspal would refuse later (the numbers
    again, as graspal.app.trainer_numbers checks them, for a caller that checks the section alone)."""
    check_trainer_numbers(options)
    make = trainer_factory(options, announce=False)
    arguments = inspect.signature(make.func.__init__).parameters
    for key in options:
        if key in OWNED:
            raise ConfigError(f"trainer.{key}: set by graspal ({OWNED[key]})")
        if key != "_target_" and key not in arguments:
            raise ConfigError(f"trainer.{key}: not an argument of {options['_target_']}")
    try:
        with quiet_lightning():
            build_trainer(make, [], [], None)
    except (TypeError, ValueError, RuntimeError, MisconfigurationException) as err:
        raise ConfigError(f"trainer ({_device(options)}): {str(err).strip().splitlines()[0]}") from None


def _device(options: Mapping[str, Any]) -> str:
    """``accelerator=…, precision=…`` of the Trainer ``options``, each naming the key it is taken from (the
    default's ``${fabric.precision}``)."""
    raw = OmegaConf.to_container(options, resolve=False) if isinstance(options, DictConfig) else dict(options)
    shown = []
    for key in ("accelerator", "precision"):
        source = str(raw.get(key))
        origin = f" from {source[2:-1]}" if source.startswith("${") and source.endswith("}") else ""
        shown.append(f"{key}={options.get(key)!r}{origin}")
    return ", ".join(shown)


def build_callbacks(nodes: Mapping[str, Any] | None, out: Path | None = None) -> list[L.Callback]:
    """The callbacks the ``callbacks`` group chose (name -> node with ``_target_``; a null node is left out),
    each class checked before it is built; with ``out`` (the train stage's directory), their relative paths
    lie under it (the orchestrator has checked that every path lies in the run), and each build is logged
    (without: the plan's check)."""
    def paths(key: str, node: Mapping[str, Any]) -> dict[str, str]:
        return paths_inside(node, key, out, out.parent) if out is not None else {}

    callbacks = []
    for name, callback in built_group("callbacks", nodes, L.Callback, "lightning.pytorch.Callback", paths,
                                      announce=out is not None):
        if (twin := twin_of_selection(callback, out)) is not None:
            raise ConfigError(f"callbacks.{name}: {twin}")
        callbacks.append(callback)
    return callbacks
