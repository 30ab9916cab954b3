"""Train a grasp network with a fresh Lightning Trainer: the train stage's work (001 §II-C–§IV).

``fit`` writes into ``out_dir``:

- ``checkpoint.json``: the run record (network class, resolved config, signature, train config, seed,
  data fingerprints), written before training so it stands beside every checkpoint;
- ``best.ckpt``: the weights of the epoch with the highest accuracy on ``val`` (earliest on ties), written
  by Lightning's ``ModelCheckpoint`` when an epoch improves on it (weights and record only); ``last.ckpt``:
  the whole training state, every ``checkpoint_every`` epochs and after the last epoch; each holds the run
  record and the history;
- ``epochs.csv`` (artifacts.METRICS: ``epoch,train_loss,val_loss,val_accuracy``, epoch counted from 1;
  ``val_*``: the set ``val`` the epoch is chosen on, per sample: the train stage's validation objects),
  written with each ``last.ckpt``, and
  ``val_accuracy.png``.

The Trainer is built from ``trainer`` (the user's options, graspal.training.trainer) with the run's
``loggers``, which receive the same rows (epoch counted from 1) and the losses every ``log_every_n_steps``.

Early stopping (``patience`` > 0, Lightning's ``EarlyStopping``) ends training after ``patience`` epochs
without a better accuracy on ``val``. A killed run resumes from ``last.ckpt`` when called again with the same network, data, seed and
config (``max_epochs`` may grow; a run that stopped early stays stopped); the resumed run's weights equal
the uninterrupted run's on the CPU, because shuffling and dropout draw from (seed, epoch) and the epochs
after ``last.ckpt`` are trained again. A directory holding another run is refused.
"""

from __future__ import annotations

import dataclasses
import hashlib
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import lightning as L
import numpy as np
import torch
from lightning.pytorch.callbacks import EarlyStopping, ModelCheckpoint
from lightning.pytorch.loggers import Logger
from torch import nn
from tqdm import tqdm

from graspal.core.artifacts import write_json, write_metrics
from graspal.core.errors import InputError
from graspal.core.pool import Pool
from graspal.core.progress import progress, show
from graspal.core.samples import Samples
from graspal.training.checkpoint import differences, load_checkpoint, load_weights, network_record
from graspal.training.config import OWN_DIRECTORY, TrainConfig
from graspal.training.data import loader, subsample_frames
from graspal.training.module import GraspModule, balance_weights
from graspal.training.plot import plot_val_accuracy
from graspal.training.trainer import TrainerFactory, build_trainer

RESUMABLE = ("eval_batch_size", "checkpoint_every")  # may change on resume (and the Trainer's max_epochs)
MONITOR = "val_accuracy"  # the epoch is chosen on the accuracy on ``val`` (GraspModule logs it each epoch)
BEST = "best"  # best.ckpt
# Lightning's advice that does not apply here: data in memory; `srun` from the probe for Slurm's own
# resume checkpoint that Trainer.fit makes whatever the cluster environment (graspal.training.trainer);
# Lightning's own deprecated use of torch's pytree LeafSpec; ModelCheckpoint's notes that the stage's
# directory holds files (checkpoint.json, a resumed run's own checkpoints) and that a copied run directory
# has another path (the state is set from the history: _selected_so_far).
QUIET = (".*does not have many workers.*", ".*smaller than the logging interval.*", ".*`srun` command is available.*",
         ".*LeafSpec.*", ".*exists and is not empty.*", ".*The dirpath has changed from.*")


@dataclass
class FitResult:
    """What one fit produced; ``network`` (trained in place) holds the last epoch's weights."""

    out_dir: Path
    best_checkpoint: Path
    last_checkpoint: Path
    history: list[dict]  # one row per epoch, as epochs.csv
    best_epoch: int  # epoch (from 1) of best_checkpoint
    best_val_accuracy: float  # its accuracy on ``val``, per sample
    epochs_trained: int  # epochs in history: ``max_epochs``, or fewer when early stopping ended the run
    stopped_early: bool
    train_size: int  # training samples after subsampling
    val_size: int  # ``val`` samples after subsampling
    seconds: float  # wall time of this call

    def summary(self) -> dict:
        """JSON-ready digest for the stage's summary.json (the accuracy goes beside its base rate there)."""
        out = dataclasses.asdict(self)
        out.pop("history"), out.pop("best_val_accuracy")
        return {k: str(v) if isinstance(v, Path) else v for k, v in out.items()}


def best_row(history: list[dict]) -> dict:
    """The epoch of highest val_accuracy, the earliest of equal ones (as best.ckpt)."""
    return max(history, key=lambda r: r["val_accuracy"])


def stops(history: list[dict], patience: int) -> bool:
    """Whether early stopping ended (or ends) the run of ``history``: ``patience`` > 0 epochs have passed since
    the best one, as Lightning's EarlyStopping counts them (:func:`selection`)."""
    return patience > 0 and bool(history) and history[-1]["epoch"] - best_row(history)["epoch"] >= patience


def selection(out_dir: Path, patience: int) -> list[L.Callback]:
    """Lightning's own callbacks that choose the epoch: ``ModelCheckpoint`` writes best.ckpt (weights and
    record) when ``val_accuracy`` beats every earlier epoch (a tie keeps the earlier), and, with ``patience``
    > 0, ``EarlyStopping`` ends training after ``patience`` epochs without a better one. Both act as
    validation ends, so the last.ckpt of the same epoch holds their state."""
    callbacks: list[L.Callback] = [ModelCheckpoint(
        dirpath=out_dir, filename=BEST, monitor=MONITOR, mode="max", save_top_k=1, save_weights_only=True,
        enable_version_counter=False, save_on_train_epoch_end=False)]
    if patience > 0:
        callbacks.append(EarlyStopping(monitor=MONITOR, mode="max", patience=patience, check_on_train_epoch_end=False))
    return callbacks


def twin_of_selection(callback: L.Callback, out_dir: Path | None = None) -> str | None:
    """Why ``callback`` cannot join :func:`selection`'s (None: it can): a second EarlyStopping would end a run
    that a rerun then takes for unfinished (the history alone tells a finished run), a ModelCheckpoint of the
    same kind as best.ckpt's would share its state in last.ckpt, and one writing into ``out_dir`` (the stage's
    directory) could overwrite best.ckpt or last.ckpt."""
    if isinstance(callback, EarlyStopping):
        return ("an EarlyStopping; the train stage stops early itself, with Lightning's EarlyStopping on"
                f" {MONITOR}: set train.patience (0: never)")
    if isinstance(callback, ModelCheckpoint) and callback.state_key == selection(Path("."), 0)[0].state_key:
        return (f"a ModelCheckpoint on {MONITOR}, max, every epoch, as the train stage's own best.ckpt; give it"
                " another monitor or every_n_epochs, or take train/best.ckpt")
    if (isinstance(callback, ModelCheckpoint) and out_dir is not None and callback.dirpath is not None
            and Path(callback.dirpath) == Path(out_dir).resolve()):
        return f"a ModelCheckpoint writing into {OWN_DIRECTORY}"
    return None


def _selected_so_far(callbacks: list[L.Callback], history: list[dict]) -> None:
    """Set the state of :func:`selection`'s callbacks to where ``history`` left them. Lightning restores the
    same state from last.ckpt, except in a run directory that was copied or moved (its ModelCheckpoint then
    keeps nothing but the old path) and in a last.ckpt written before these callbacks chose the epoch.
    best.ckpt is named as ModelCheckpoint names it (its real, absolute directory): under another name for the
    same file it would remove the best.ckpt it had just written. (In a copied directory Lightning then sets
    ``best_model_path`` back to the old directory's file, which nothing here reads.)"""
    top = best_row(history)
    score = torch.tensor(top["val_accuracy"], dtype=torch.get_default_dtype())
    for callback in callbacks:
        if isinstance(callback, ModelCheckpoint):
            best = str(Path(callback.dirpath) / f"{BEST}{callback.FILE_EXTENSION}")
            callback.best_k_models = {best: score}
            callback.best_model_path = callback.kth_best_model_path = best
            callback.best_model_score = callback.kth_value = score
        elif isinstance(callback, EarlyStopping):
            callback.best_score, callback.wait_count = score, history[-1]["epoch"] - top["epoch"]


class Epochs(L.Callback):
    """At each epoch's end, once validation and :func:`selection`'s callbacks are done: last.ckpt and
    epochs.csv every ``checkpoint_every`` epochs and at the last (``max_epochs``, or the one early stopping
    ends on), and the progress bar (shown while the Trainer fits, from the epochs a resumed run restored).

    Runs in ``on_train_epoch_end``, so a run resumed from last.ckpt starts at the next epoch. Its state is
    the module's history alone.
    """

    def __init__(self, out_dir: Path, config: TrainConfig) -> None:
        self.out_dir, self.config = out_dir, config
        self.bar: tqdm | None = None

    def on_fit_start(self, trainer: L.Trainer, module: GraspModule) -> None:
        self.bar = progress(total=trainer.max_epochs, initial=len(module.history), desc="train", unit="epoch")

    def on_fit_end(self, trainer: L.Trainer, module: GraspModule) -> None:
        self.bar.close()

    def on_exception(self, trainer: L.Trainer, module: GraspModule, exception: BaseException) -> None:
        if self.bar is not None:
            self.bar.close()

    def on_train_epoch_end(self, trainer: L.Trainer, module: GraspModule) -> None:
        history = module.history
        row = history[-1]
        last = row["epoch"] == trainer.max_epochs or trainer.should_stop
        if last or row["epoch"] % self.config.checkpoint_every == 0:
            trainer.save_checkpoint(self.out_dir / "last.ckpt")
            write_metrics(self.out_dir, history)
        self.bar.update(len(history) - self.bar.n)
        show(self.bar, val_acc=float(row["val_accuracy"]))


def fingerprint(samples: Samples) -> str:
    """BLAKE2 digest of every array of ``samples``: a resumed run must see the same data."""
    digest = hashlib.blake2b(digest_size=16)
    for field in dataclasses.fields(samples):
        array = np.ascontiguousarray(getattr(samples, field.name))
        digest.update(f"{field.name}{array.dtype}{array.shape}".encode())
        digest.update(array.astype(str).tobytes() if array.dtype.kind in "OU" else array.tobytes())
    return digest.hexdigest()


def run_record(network: nn.Module, train: Samples, val: Samples, config: TrainConfig, seed: int) -> dict:
    """Everything a checkpoint's weights follow from, in plain types."""
    return {
        "network": network_record(network),
        "train": dataclasses.asdict(config),
        "seed": seed,
        "data": {"train": fingerprint(train), "val": fingerprint(val), "train_size": len(train), "val_size": len(val)},
    }


def _resume_from(last: Path, record: dict, epochs: int) -> list[dict] | None:
    """The history in ``last`` when it continues this very run (None: no checkpoint); raise when it is another's."""
    if not last.exists():
        return None
    stored = load_checkpoint(last)["graspal"]
    mine = {k: v for k, v in record.items() if k != "train"}
    theirs = {k: stored.get(k) for k in mine}
    names = ("checkpoint", "this run")
    diffs = differences(theirs, mine, names=names) + differences(
        {k: v for k, v in stored["train"].items() if k not in RESUMABLE},
        {k: v for k, v in record["train"].items() if k not in RESUMABLE}, "train", names)
    if diffs:
        raise InputError(f"{last.parent}: holds another run, refusing to resume or overwrite it "
                         f"(use a fresh directory); differs in {'; '.join(diffs)}")
    if len(stored["history"]) > epochs:
        raise InputError(f"{last}: already trained {len(stored['history'])} epochs,"
                         f" more than trainer.max_epochs={epochs}")
    return list(stored["history"])


def fit(network: nn.Module, train: Samples, val: Samples, config: TrainConfig, out_dir: Path, seed: int, *,
        trainer: TrainerFactory, loggers: Sequence[Logger] = (), callbacks: Sequence[L.Callback] = ()) -> FitResult:
    """Train ``network`` on ``train``, validating on ``val`` each epoch (both subsampled per ``config.subsample``).

    ``trainer`` makes a Trainer from graspal's own settings (graspal.training.trainer), e.g.
    ``functools.partial(lightning.pytorch.Trainer, max_epochs=10)``; ``loggers`` and ``callbacks`` join it.
    """
    start = time.perf_counter()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    # 001 §II-C subsamples the images before they are split, so the validation trials keep the same share.
    train, val = subsample_frames(train, config.subsample), subsample_frames(val, config.subsample)
    if len(val) == 0:
        raise InputError("fit: the validation set is empty")
    if len(train) == 0:
        raise InputError("fit: the training set is empty")
    for samples, what in ((train, "fit: the training samples"), (val, "fit: the validation samples")):
        samples.require_depth_size(network.input_size, what)
    for callback in callbacks:
        if (twin := twin_of_selection(callback, out_dir)) is not None:
            raise InputError(f"fit: callback {type(callback).__name__}: {twin}")
    chosen = selection(out_dir, config.patience)
    lightning = build_trainer(trainer, loggers, [*callbacks, *chosen, Epochs(out_dir, config)], out_dir)
    epochs = lightning.max_epochs
    if not (isinstance(epochs, int) and epochs > 0):
        raise InputError(f"fit: trainer max_epochs={epochs!r}; expected a positive number of epochs")
    record = run_record(network, train, val, config, seed)
    last = out_dir / "last.ckpt"
    stored = _resume_from(last, record, epochs)
    write_json(out_dir / "checkpoint.json", record)
    if stored is not None and (len(stored) == epochs or stops(stored, config.patience)):
        history = stored  # finished before: nothing left to train
        load_weights(network, last)
    else:
        if stored:
            _selected_so_far(chosen, stored)
        history = _train(network, train, val, config, seed, record, last if stored else None, lightning)
    write_metrics(out_dir, history)
    name = record["network"]["signature"].get("architecture", record["network"]["target"])
    plot_val_accuracy({name: history}, out_dir / "val_accuracy.png")
    top = best_row(history)
    return FitResult(
        out_dir=out_dir,
        best_checkpoint=out_dir / "best.ckpt",
        last_checkpoint=last,
        history=history,
        best_epoch=int(top["epoch"]),
        best_val_accuracy=float(top["val_accuracy"]),
        epochs_trained=len(history),
        stopped_early=len(history) < epochs,
        train_size=len(train),
        val_size=len(val),
        seconds=time.perf_counter() - start,
    )


def _train(network: nn.Module, train: Samples, val: Samples, config: TrainConfig, seed: int, record: dict,
           resume: Path | None, trainer: L.Trainer) -> list[dict]:
    """Lightning's fit from scratch or from ``resume``; the history of every epoch."""
    train_pool = Pool.of(train)
    weights = balance_weights(train_pool.y) if config.class_balance else None
    module = GraspModule(network, config.optimizer, seed, record, weights, config.mirror)
    with warnings.catch_warnings():
        for message in QUIET:
            warnings.filterwarnings("ignore", message=message)
        trainer.fit(
            module,
            train_dataloaders=loader(train_pool, config.batch_size, seed),
            val_dataloaders=loader(Pool.of(val), config.eval_batch_size),
            ckpt_path=resume,
        )
    return module.history
