"""The privileged ceiling: how well a standard classifier predicts γ from the simulator's geometry.

A gradient-boosted classifier (scikit-learn's HistGradientBoostingClassifier) sees the privileged
features of :mod:`graspal.diagnostics.features` instead of (z, g, s). On held-out training-object
trials (k-fold by trial) it bounds what the data's size allows a learner that sees the geometry;
trained on the training objects and tested on the novel ones it is the transfer a network could
reach with perfect perception. Accuracies are per trial, as 001 Table I.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspal.diagnostics.features import Features
from graspal.errors import InputError


@dataclass(frozen=True)
class Ceiling:
    """Per-trial accuracies of the privileged classifier on one training-set size."""

    train_trials: int  # training-object trials it learned from
    held_out: float  # k-fold accuracy on held-out training-object trials (geometry and identity)
    held_out_geometry: float  # the same without the target's identity
    novel: float  # trained on all training-object trials, tested on the novel objects (geometry only)
    held_out_base: float  # majority-class accuracy of the training-object trials
    novel_base: float  # majority-class accuracy of the novel-object trials


def _classifier(seed: int):
    try:
        from sklearn.ensemble import HistGradientBoostingClassifier
    except ImportError as err:  # an optional extra
        raise InputError("graspal learnability needs scikit-learn: pip install 'graspal[diagnostics]'") from err
    return HistGradientBoostingClassifier(max_iter=200, learning_rate=0.1, min_samples_leaf=5, random_state=seed)


def _kfold(x: np.ndarray, y: np.ndarray, folds: int, seed: int) -> float:
    order = np.random.default_rng(seed).permutation(len(y))
    correct = 0
    for part in np.array_split(order, folds):
        rest = np.setdiff1d(order, part)
        correct += int((_classifier(seed).fit(x[rest], y[rest]).predict(x[part]) == y[part]).sum())
    return correct / len(y)


def _base(y: np.ndarray) -> float:
    return float(max(y.mean(), 1.0 - y.mean())) if len(y) else float("nan")


def ceiling(data: Features, train_trials: int | None = None, folds: int = 5, seed: int = 0) -> Ceiling:
    """The privileged classifier's accuracies on the first ``train_trials`` training-object trials."""
    train = np.flatnonzero(data.split == "train")[:train_trials]
    test = np.flatnonzero(data.split == "test")
    if len(train) < 2 * folds or len(np.unique(data.y[train])) < 2:
        raise InputError(f"learnability: {len(train)} training-object trials with labels "
                         f"{sorted(set(data.y[train].tolist()))}: need ≥ {2 * folds} and both γ")
    names = sorted(set(data.target[train].tolist()))
    geometry, y = data.geometry[train], data.y[train]
    full = np.hstack([geometry, data.identity(names)[train]])
    novel = float("nan")
    if len(test):
        fitted = _classifier(seed).fit(geometry, y)
        novel = float((fitted.predict(data.geometry[test]) == data.y[test]).mean())
    return Ceiling(len(train), _kfold(full, y, folds, seed), _kfold(geometry, y, folds, seed), novel,
                   _base(y), _base(data.y[test]))
