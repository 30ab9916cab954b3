"""The train stage's Lightning Trainer: the user's options (the ``trainer`` group) and graspal's own.

The user's options reach :func:`build_trainer` as a factory (``hydra.utils.instantiate(cfg.trainer,
_partial_=True)``, graspal.app.trainer_groups); graspal adds the settings in :data:`OWNED`: its loggers
come from the ``logger`` group, its checkpoints and one validation per epoch are the train stage's,
and it runs in one process on one device under :class:`LightningEnvironment`. The environment is
explicit because graspal's Slurm jobs are launched by Hydra's submitit launcher, one process per job:
Lightning's own detection would look for ``srun`` on every Trainer (and warn that it is available but
not used), or, inside a Slurm job, take ``SLURMEnvironment`` and install its SIGUSR1 requeue handler,
which is submitit's business there. (``Trainer.fit`` still probes for Slurm's own resume checkpoint;
graspal resumes from last.ckpt, and fit keeps that probe's warning quiet.) Lightning's advertisement
for its cloud logger, logged at every Trainer, is left out of graspal's logs. Checkpoints are written whole
beside their target (:class:`AtomicCheckpointIO`), never through ``$TMPDIR``: a kill or a full disk leaves
the previous ``last.ckpt`` intact, and a full disk is one line naming the file and its file system.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Callable, Iterable

import lightning as L
from lightning.fabric.plugins.environments import LightningEnvironment
from lightning.pytorch.plugins.io import TorchCheckpointIO

from graspal.core import atomic
from graspal.training.checkpoint import load_checkpoint, save_plain

TrainerFactory = Callable[..., L.Trainer]  # the user's Trainer options, waiting for graspal's own (OWNED)

_ONE_VALIDATION = "graspal validates once at each epoch's end; max_epochs and train.patience end training"
_ONE_PROCESS = "the train stage runs in one process on one device"
OWNED = {  # Trainer arguments graspal sets, and why
    "logger": "choose loggers with the logger group, e.g. logger=tensorboard",
    "callbacks": "add callbacks with the callbacks group, e.g. callbacks=lr_monitor",
    "enable_checkpointing": "the train stage writes best.ckpt and last.ckpt (train.checkpoint_every)",
    "default_root_dir": "the train stage writes into its own directory",
    "enable_progress_bar": "graspal shows its own progress",
    **dict.fromkeys(("devices", "num_nodes", "strategy", "plugins", "use_distributed_sampler"), _ONE_PROCESS),
    **dict.fromkeys(("num_sanity_val_steps", "check_val_every_n_epoch", "val_check_interval", "limit_val_batches",
                     "fast_dev_run", "min_epochs", "max_steps", "min_steps", "max_time"), _ONE_VALIDATION),
}


class _NoTips(logging.Filter):
    """Drops Lightning's "💡 Tip: …" records (an advertisement, not about the run)."""

    def filter(self, record: logging.LogRecord) -> bool:
        return not str(record.msg).startswith("💡 Tip")


_NO_TIPS = _NoTips()


class AtomicCheckpointIO(TorchCheckpointIO):
    """Lightning's checkpoints through graspal's atomic writer: a temporary file beside the checkpoint, then a
    rename (Lightning's own writes through fsspec's temporary file in ``$TMPDIR`` and copies it across file
    systems, so a full disk leaves a cut checkpoint); read back with ``weights_only=True``, so a resumed
    checkpoint runs no code."""

    def save_checkpoint(self, checkpoint: dict[str, Any], path: Any, storage_options: Any | None = None) -> None:
        if storage_options is not None:
            raise TypeError(f"{type(self).__name__} takes no storage_options")
        try:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise atomic.disk_error(Path(path), err) from None
        save_plain(Path(path), checkpoint)

    def load_checkpoint(self, path: Any, map_location: Any = None, weights_only: bool | None = None) -> dict[str, Any]:
        """The checkpoint through graspal's checked reader, tensors and plain data only (``weights_only=True``
        whatever Lightning asks), onto the CPU; Lightning moves it to the device."""
        return load_checkpoint(Path(path))


def build_trainer(make: TrainerFactory, loggers: Iterable[Any], callbacks: list[L.Callback],
                  out_dir: Path | None) -> L.Trainer:
    """A fresh Trainer from the user's options (``make``) and graspal's own settings (:data:`OWNED`)."""
    logging.getLogger("lightning.pytorch.utilities.rank_zero").addFilter(_NO_TIPS)  # once: a set of filters
    return make(
        logger=list(loggers) or False,
        callbacks=callbacks,
        plugins=[LightningEnvironment(), AtomicCheckpointIO()],
        devices=1,
        enable_checkpointing=True,  # the train stage's own ModelCheckpoint (graspal.training.fit.selection) only
        default_root_dir=str(out_dir) if out_dir is not None else None,
        num_sanity_val_steps=0,
        use_distributed_sampler=False,
        enable_progress_bar=False,
    )
