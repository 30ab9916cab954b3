"""The run's Lightning loggers, built from the ``logger`` group (lightning-hydra-template's manner).

One set of loggers serves the whole run: the orchestrator's Fabric (each stage's headline figures, the
query curve) and the train stage's Trainer (losses per step, one row per epoch) log to the same
instances, so a run has one metrics file per logger (``<run>/logs/csv/metrics.csv`` for ``logger=csv``).
Each logger's ``save_dir`` is taken under ``<run>/logs/`` when it is relative. The resolved config
(``task_name`` and ``tags`` with it) goes to every logger as its hyperparameters.

A later invocation on the same run directory (a resume, a rerun) appends to the logs; none is overwritten.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any, Mapping

from lightning.pytorch.loggers import CSVLogger as LightningCSVLogger
from lightning.pytorch.loggers import Logger
from lightning.pytorch.loggers.csv_logs import ExperimentWriter

from graspal.app.rundir import paths_inside
from graspal.app.targets import built_group

LOGS = "logs"  # the run's folder of loggers' files
EXTRAS = ("tensorboard", "wandb", "mlflow")  # loggers whose package is an optional extra of graspal's


class AppendingWriter(ExperimentWriter):
    """Lightning's CSV writer, appending to the metrics file a previous invocation left (Lightning's deletes it)."""

    def _check_log_dir_exists(self) -> None:
        if self._fs.isfile(self.metrics_file_path):
            with self._fs.open(self.metrics_file_path, "r", newline="") as file:
                self.metrics_keys = next(csv.reader(file), [])


class CSVLogger(LightningCSVLogger):
    """Lightning's CSVLogger (``metrics.csv`` and ``hparams.yaml``), appending across invocations."""

    @property
    def experiment(self) -> AppendingWriter:
        if self._experiment is None:
            self._fs.makedirs(self.root_dir, exist_ok=True)
            self._experiment = AppendingWriter(log_dir=self.log_dir)
        return self._experiment


def build_loggers(nodes: Mapping[str, Any] | None, root: Path) -> list[Logger]:
    """Every logger the ``logger`` group chose (name -> node with ``_target_``), before any stage runs.

    A logger that cannot be built (its package missing, an unknown option) is a :class:`ConfigError`
    naming it; a missing optional package names graspal's extra that installs it. Its class is checked
    before it is built, and its directories (``save_dir``; relative ones under ``<root>/logs``) must lie in
    the run directory ``root``.
    """
    def paths(key: str, node: Mapping[str, Any]) -> dict[str, str]:
        return paths_inside({"save_dir": ".", **node}, key, root / LOGS, root)

    def hint(name: str, cause: BaseException) -> str:
        installable = isinstance(cause, ImportError) and name in EXTRAS
        return f"; install it with pip install 'graspal[{name}]'" if installable else ""

    return [logger for _, logger in built_group("logger", nodes, Logger, "lightning.pytorch.loggers.Logger", paths,
                                                hint=hint)]


def log_config(loggers: list[Logger], config: Mapping[str, Any]) -> None:
    """The resolved run config as every logger's hyperparameters (nested keys, as the loggers flatten them)."""
    for logger in loggers:
        logger.log_hyperparams(dict(config))
        logger.save()


def log_row(fabric: Any, metrics: Mapping[str, float], step: int | None = None) -> None:
    """``metrics`` to every logger of ``fabric`` (a lightning.fabric.Fabric), written out at once so that a
    killed run keeps every row it logged."""
    if not metrics:
        return
    fabric.log_dict(dict(metrics), step=step)
    for logger in fabric.loggers:
        logger.save()
