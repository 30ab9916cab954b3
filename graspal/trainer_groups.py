"""The ``trainer`` and ``callbacks`` groups (lightning-hydra-template's manner): checked when the run is
planned, instantiated with ``hydra.utils.instantiate`` for the train stage (graspal.training.trainer
adds graspal's own settings)."""

from __future__ import annotations

import inspect
import logging
from typing import Any, Mapping

import lightning as L
from hydra.utils import get_class, instantiate
from lightning.fabric.utilities.exceptions import MisconfigurationException

from graspal.errors import ConfigError, require
from graspal.training.trainer import OWNED, TrainerFactory, build_trainer

log = logging.getLogger(__name__)


def trainer_factory(options: Mapping[str, Any]) -> TrainerFactory:
    """The Trainer ``options`` describe (``_target_``: lightning.pytorch.Trainer or a subclass), waiting for
    graspal's own settings; options that are nodes with a ``_target_`` (a profiler) are instantiated too."""
    target = options.get("_target_")
    try:
        cls = get_class(str(target))
    except Exception:  # Hydra's error for a path that does not import
        cls = None
    if not (isinstance(cls, type) and issubclass(cls, L.Trainer)):
        raise ConfigError(f"trainer._target_={target!r}: expected lightning.pytorch.Trainer or a subclass")
    log.info("trainer: instantiating <%s>", target)
    return instantiate(options, _partial_=True, _convert_="all")


def check_trainer(options: Mapping[str, Any] | None) -> None:
    """Refuse, before any work, Trainer options that Lightning or graspal would refuse later."""
    if options is None:
        raise ConfigError("trainer: missing; expected the trainer group's options (trainer=default)")
    make = trainer_factory(options)
    arguments = inspect.signature(make.func.__init__).parameters
    for key in options:
        if key in OWNED:
            raise ConfigError(f"trainer.{key}: set by graspal ({OWNED[key]})")
        if key != "_target_" and key not in arguments:
            raise ConfigError(f"trainer.{key}: not an argument of {options['_target_']}")
    epochs, steps = options.get("max_epochs"), options.get("log_every_n_steps", 50)
    require(isinstance(epochs, int) and epochs > 0, "trainer.max_epochs", epochs, "a positive number of epochs")
    require(isinstance(steps, int) and steps > 0, "trainer.log_every_n_steps", steps, "a positive integer")
    try:
        build_trainer(make, [], [], None)
    except (TypeError, ValueError, RuntimeError, MisconfigurationException) as err:
        raise ConfigError(f"trainer: {str(err).strip().splitlines()[0]}") from None


def build_callbacks(nodes: Mapping[str, Any] | None) -> list[L.Callback]:
    """The callbacks the ``callbacks`` group chose (name -> node with ``_target_``; a null node is left out)."""
    callbacks = []
    for name, node in (nodes or {}).items():
        if node is None:
            continue
        log.info("callbacks.%s: instantiating <%s>", name, node.get("_target_"))
        try:
            callback = instantiate(node)
        except Exception as err:  # Hydra wraps the callback's own error
            raise ConfigError(f"callbacks.{name}: {str(err.__cause__ or err).strip().splitlines()[-1]}") from None
        if not isinstance(callback, L.Callback):
            raise ConfigError(f"callbacks.{name}: {node.get('_target_')} is not a lightning.pytorch.Callback")
        callbacks.append(callback)
    return callbacks
