"""Options of the train stage and of the optimisers both papers name (plain data: no torch here, so the
command line starts without it)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from graspal.core.errors import require
from graspal.core.options import option

# The learning rate each paper trains with: RMSProp α = 1e-5 (001 §II-D), Adam α = 1e-4 (000 §IV-B).
PAPER_LR = {"rmsprop": 1e-5, "adam": 1e-4}
# A user's checkpoint callback may not write where the train stage's own best.ckpt and last.ckpt lie.
OWN_DIRECTORY = ("the train stage's own directory, where its best.ckpt and last.ckpt lie; give the callback a folder"
                 " of its own (dirpath=checkpoints)")


@dataclass
class OptimizerConfig:
    """The weight update rule: Wong et al. 2016's RMSProp or Takahashi et al. 2018's Adam."""

    name: str = option("rmsprop", '"rmsprop" (Wong et al. 2016 §II-D) or "adam" (Takahashi et al. 2018 §IV-B)')
    lr: float | None = option(None, "α; None: the paper's for this optimiser (rmsprop 1e-5, adam 1e-4)")
    alpha: float = option(0.99, "RMSProp decay factor ρ (Wong et al. 2016 §II-D); unused by adam")
    eps: float = option(1e-8, "term added to the RMS / second-moment denominator (torch's default)")
    weight_decay: float = option(0.0, "L2 penalty; neither paper uses one")

    def __post_init__(self) -> None:
        require(self.name in PAPER_LR, "name", self.name, f"one of {', '.join(PAPER_LR)}")
        require(self.lr is None or self.lr > 0, "lr", self.lr, "a positive learning rate or null")
        require(0.0 < self.alpha < 1.0, "alpha", self.alpha, "a decay factor in (0, 1)")
        require(self.eps > 0, "eps", self.eps, "a positive number")
        require(self.weight_decay >= 0, "weight_decay", self.weight_decay, "a non-negative number")

    @property
    def learning_rate(self) -> float:
        """α: ``lr``, or the paper's for this optimiser when ``lr`` is null."""
        return PAPER_LR[self.name] if self.lr is None else self.lr


@dataclass
class TrainConfig:
    """How the train stage fits a network to the labelled training set (Wong et al. 2016 §II-C–§IV); the
    Trainer's own options (``max_epochs``, ``log_every_n_steps``, …) are the ``trainer`` group's."""

    batch_size: int = option(128, "minibatch size (neither paper gives one; B = 128 of Takahashi et al. 2018 §IV-D)")
    optimizer: OptimizerConfig = option(OptimizerConfig, "the update rule")
    trials: Optional[int] = option(None, "use the first N labelled training-object trials (by id); null: all of them")
    subsample: float = option(
        1.0, "fraction of each trial's frames kept, evenly spaced in time (Wong et al. 2016 §II-C: 0.25)")
    val_fraction: float = option(
        0.2, "share of training trials held out (split_by_trial), scored at the epoch the validation objects chose")
    predictions_per_trial: int = option(
        5, "K pre-grasp frames whose summed predictions decide a trial (Wong et al. 2016 §III)")
    eval_batch_size: int = option(256, "forward batch size for validation and prediction")
    class_balance: bool = option(False, "weight the cross-entropy by inverse class frequency of the training set")
    mirror: bool = option(
        False, "mirror each training image left to right with probability 1/2 (a robot symmetric about the "
        "camera's vertical plane, whose goals mirror too: the mirrored scene has the same γ)")
    patience: int = option(
        0, "stop after this many epochs without a better validation-object accuracy; 0: train every epoch")
    checkpoint_every: int = option(
        10, "last.ckpt every this many epochs (and at the last); best.ckpt on each improvement")

    def __post_init__(self) -> None:
        require(self.batch_size > 0, "batch_size", self.batch_size, "a positive integer")
        require(self.trials is None or self.trials >= 2, "trials", self.trials,
                "null (all) or at least 2 training-object trials (some are held out)")
        require(0.0 < self.subsample <= 1.0, "subsample", self.subsample, "a fraction in (0, 1]")
        require(0.0 < self.val_fraction < 1.0, "val_fraction", self.val_fraction, "a fraction in (0, 1)")
        require(self.predictions_per_trial > 0, "predictions_per_trial", self.predictions_per_trial,
                "a positive integer")
        require(self.eval_batch_size > 0, "eval_batch_size", self.eval_batch_size, "a positive integer")
        require(isinstance(self.class_balance, bool), "class_balance", self.class_balance, "true or false")
        require(isinstance(self.mirror, bool), "mirror", self.mirror, "true or false")
        require(isinstance(self.patience, int) and self.patience >= 0, "patience", self.patience,
                "a non-negative number of epochs (0: no early stopping)")
        require(self.checkpoint_every > 0, "checkpoint_every", self.checkpoint_every, "a positive number of epochs")
