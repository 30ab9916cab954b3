"""The LightningModule of the train stage: categorical cross-entropy over γ (001 §II-D)."""

from __future__ import annotations

import math

import lightning as L
import torch
import torch.nn.functional as F
from torch import nn

from graspal.training.checkpoint import FORMAT
from graspal.training.config import OptimizerConfig
from graspal.training.data import DROPOUT, MIRROR, derive_seed
from graspal.training.step import Diverged, build_optimizer


def balance_weights(y: torch.Tensor) -> torch.Tensor:
    """Per-class weights N / (K N_j) of labels ``y`` (K classes present): each class weighs alike in the loss.

    A class absent from ``y`` gets 1, so a one-class training set is left unweighted.
    """
    counts = torch.bincount(y.cpu(), minlength=2).double()
    present = int((counts > 0).sum())
    return torch.where(counts > 0, counts.sum() / (present * counts.clamp(min=1)), 1.0).float()


def mirrored(z: torch.Tensor, flip: torch.Tensor) -> torch.Tensor:
    """Depth images (N, …, W) with the rows where ``flip`` (N,) bool is set mirrored left to right."""
    flip = flip.to(z.device).view(-1, *([1] * (z.dim() - 1)))
    return torch.where(flip, z.flip(-1), z)


class GraspModule(L.LightningModule):
    """Trains a grasp network with L = −(1/N) Σ_i Σ_j t_ij log p_ij (001 §II-D), RMSProp or Adam.

    ``class_weights`` (2,), when given, weighs each sample's term by its class (``balance_weights``);
    the validation loss stays unweighted. ``mirror``: each training image is flipped left to right
    with probability 1/2 (``TrainConfig.mirror``), the goal and head angle left as they are.

    Randomness: dropout masks and mirror draws come from generators reseeded from (seed, epoch) at
    every epoch, so a resumed run repeats the uninterrupted one. ``history`` holds one row per finished epoch
    (epoch counted from 1, mean train loss, val loss, val accuracy) and travels in checkpoints
    with ``record`` (the run's network/config record, plain types only). The loggers receive each
    row and every step's loss with ``epoch`` counted from 1 as well (Lightning's own counts from 0).
    """

    def __init__(self, network: nn.Module, optimizer: OptimizerConfig, seed: int, record: dict,
                 class_weights: torch.Tensor | None = None, mirror: bool = False) -> None:
        super().__init__()
        self.network = network
        self.register_buffer("class_weights", class_weights, persistent=False)
        self.optimizer_config = optimizer
        self.seed = seed
        self.record = record
        self.history: list[dict[str, float]] = []
        self.generator = torch.Generator()
        self.mirror = torch.Generator() if mirror else None
        self._train = torch.zeros(2, dtype=torch.float64)  # Σ loss·n, Σ n over the epoch
        self._val = torch.zeros(3, dtype=torch.float64)  # Σ loss·n, Σ correct, Σ n
        self.save_hyperparameters({"seed": seed}, logger=False)  # the run's whole config reaches the loggers apart

    def configure_optimizers(self) -> torch.optim.Optimizer:
        return build_optimizer(self.network.parameters(), self.optimizer_config)

    def on_train_epoch_start(self) -> None:
        self.generator.manual_seed(derive_seed(self.seed, DROPOUT, self.current_epoch))
        if self.mirror is not None:
            self.mirror.manual_seed(derive_seed(self.seed, MIRROR, self.current_epoch))
        self._train.zero_()

    def training_step(self, batch: tuple[torch.Tensor, ...], batch_idx: int) -> torch.Tensor:
        z, g, s, y = batch
        if self.mirror is not None:
            z = mirrored(z, torch.rand(len(z), generator=self.mirror) < 0.5)
        loss = F.cross_entropy(self.network(z, g, s, self.generator), y, weight=self.class_weights)
        value = loss.item()
        if not math.isfinite(value):
            self.diverged(f"at epoch {self.current_epoch + 1}, step {batch_idx + 1} (loss {value})")
        self._train += torch.tensor([value * len(y), len(y)], dtype=torch.float64)
        self.log_dict({"train_loss_step": loss, "epoch": float(self.current_epoch + 1)}, on_step=True,
                      on_epoch=False, batch_size=len(y))
        return loss

    def on_validation_epoch_start(self) -> None:
        self._val.zero_()

    def validation_step(self, batch: tuple[torch.Tensor, ...], batch_idx: int) -> None:
        z, g, s, y = batch
        logits = self.network(z, g, s)
        loss = F.cross_entropy(logits, y, reduction="sum")
        correct = (logits.argmax(1) == y).sum()
        self._val += torch.tensor([loss.item(), correct.item(), len(y)], dtype=torch.float64)

    def on_validation_epoch_end(self) -> None:
        """One history row per epoch: validation runs after the epoch's last training batch."""
        loss_sum, correct, n = self._val.tolist()
        if not math.isfinite(loss_sum):  # the epoch's last step: before best.ckpt or last.ckpt could keep it
            self.diverged(f"in epoch {self.current_epoch + 1} (validation loss {loss_sum})")
        train_sum, train_n = self._train.tolist()
        row = {
            "epoch": self.current_epoch + 1,
            "train_loss": train_sum / train_n if train_n else float("nan"),
            "val_loss": loss_sum / n,
            "val_accuracy": correct / n,
        }
        self.history.append(row)
        self.log_dict({k: float(v) for k, v in row.items()}, on_epoch=True)

    def diverged(self, when: str) -> None:
        """Stop training: a non-finite loss means the weights (the inputs are checked) went non-finite."""
        raise Diverged("train", when, "train.optimizer.lr", self.optimizer_config.learning_rate)

    def on_save_checkpoint(self, checkpoint: dict) -> None:
        checkpoint["graspal"] = {"format": FORMAT, **self.record, "history": list(self.history)}

    def on_load_checkpoint(self, checkpoint: dict) -> None:
        self.history = list(checkpoint["graspal"]["history"])
