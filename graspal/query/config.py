"""Options of the query stage: 000 §IV-D's pool-based protocol and the per-query update."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspal.core.errors import require
from graspal.core.options import option
from graspal.training.config import PAPER_LR


@dataclass
class QueryConfig:
    """query: one active-learning episode over the training pool (Takahashi et al. 2018 §IV-D)."""

    mode: str = option(
        "auto", '"pool" (Takahashi et al. 2018 §IV-D: U is the labelled pool), "live" (the robot runs each x*), '
        '"auto": live when the backend is a live robot, else pool')
    test_set: str = option(
        "test", 'the novel objects the curve is measured on: "test" (sealed: the curves a report states) or "val" '
        '(validation objects: for choosing a recipe or option)')
    budget: int = option(1000, '|L| at which the episode ends (Takahashi et al. 2018 §IV-D: "until |L| = 1000")')
    initial_positive: int = option(
        5, "samples with γ = 1 drawn at random into the initial L (Takahashi et al. 2018 §IV-D: 5)")
    initial_negative: int = option(
        5, "samples with γ = 0 drawn at random into the initial L (Takahashi et al. 2018 §IV-D: 5)")
    subset_size: int = option(
        200, "|U_s|: candidates drawn afresh from U for each query (Takahashi et al. 2018 §IV-D: 200)")
    evaluation_size: int = option(
        64, "|U_e|: samples of U over which EE and Hybrid average entropy (Takahashi et al. 2018: 64)")
    batch_size: int = option(
        128, "B: forward batch size of the motivators and of the accuracy (Takahashi et al. 2018 §IV-D: 128)")
    optimizer: str = option(
        "adam", "the network's optimiser, for the update and EE's look-ahead (Takahashi et al. 2018 §IV-B)")
    lr: float = option(1e-4, "its learning rate α (Takahashi et al. 2018 §IV-B: 1e-4)")
    lookahead_steps: int = option(
        1, "M_G: steps of EE's and Hybrid's one-sample retraining (Takahashi et al. 2018 §IV-D: 1)")
    # 000 says only "after each query, we update the neural network": the update below is ours.
    initial_steps: int = option(100, "steps on the initial L before query 0")
    steps: int = option(10, "steps after each query")
    minibatch: int = option(128, "samples of L per step, drawn without replacement (all of L while |L| ≤ this)")

    def __post_init__(self) -> None:
        require(self.mode in ("auto", "pool", "live"), "mode", self.mode, "auto, pool or live")
        require(self.test_set in ("test", "val"), "test_set", self.test_set, "test or val")
        for key in ("initial_positive", "initial_negative", "subset_size", "evaluation_size", "batch_size",
                    "lookahead_steps", "minibatch"):
            value = getattr(self, key)
            require(value > 0, key, value, "a positive integer")
        for key in ("initial_steps", "steps"):
            require(getattr(self, key) >= 0, key, getattr(self, key), "a non-negative number of steps")
        require(self.budget >= self.initial_size, "budget", self.budget,
                f"at least the initial |L| = initial_positive + initial_negative = {self.initial_size}")
        require(self.optimizer in PAPER_LR, "optimizer", self.optimizer, f"one of {', '.join(PAPER_LR)}")
        require(self.lr > 0, "lr", self.lr, "a positive learning rate")

    @property
    def initial_size(self) -> int:
        return self.initial_positive + self.initial_negative

    def check_initial(self, labels: np.ndarray, test_size: int, path: str = "query") -> None:
        """Refuse an initial L the pool's labels γ cannot give, or an empty test set."""
        require(test_size > 0, "len(test)", test_size, "at least one novel-object test sample")
        for key, want, gamma in (("initial_positive", self.initial_positive, 1),
                                 ("initial_negative", self.initial_negative, 0)):
            have = int((labels == gamma).sum())
            require(want <= have, f"{path}.{key}", want, f"at most the {have} samples with γ = {gamma} in the pool")

    def check_pool(self, labels: np.ndarray, test_size: int, subset: bool, path: str = "query") -> None:
        """Refuse settings the training pool (its labels γ) and the test set cannot satisfy."""
        n = int(labels.shape[0])
        require(bool(np.isin(labels, (0, 1)).all()), "train.y", sorted(set(labels.tolist())), "labels γ in {0, 1}")
        self.check_initial(labels, test_size, path)
        require(self.budget <= n, f"{path}.budget", self.budget, f"at most the pool's {n} samples")
        last = n - self.budget + 1  # |U| before the last query
        keys = (("subset_size", self.subset_size),) if subset else ()
        for key, size in (*keys, ("evaluation_size", self.evaluation_size)):
            require(size <= last, f"{path}.{key}", size,
                    f"at most |U| = {last} left before the last query (pool {n}, budget {self.budget})")
