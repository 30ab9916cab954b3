"""The geometry baseline: a standard classifier that predicts γ from the simulator's privileged geometry.

A gradient-boosted classifier (scikit-learn's HistGradientBoostingClassifier) sees the privileged
features of :mod:`graspal.diagnostics.features` (the target, its pose and size, the goal relative to
it) instead of (z, g, s): k-fold by trial on the training-object trials, and trained on them and
tested on the novel objects. A reference a depth network is read beside, not a bound on it: a depth
image shows the object's shape, which these few numbers do not, and depth networks have beaten it on
novel objects. Accuracies are per trial, as 001 Table I.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspal.core.errors import InputError
from graspal.diagnostics.features import Features


@dataclass(frozen=True)
class GeometryBaseline:
    """Per-trial accuracies of the geometry classifier on one training-set size."""

    train_trials: int  # training-object trials it learned from
    held_out: float  # k-fold accuracy on held-out training-object trials (geometry and identity)
    held_out_geometry: float  # the same without the target's identity
    novel: float  # trained on all training-object trials, tested on the validation objects (geometry only)
    held_out_base: float  # majority-class accuracy of the training-object trials
    novel_base: float  # majority-class accuracy of the validation-object trials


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


def geometry_baseline(data: Features, train_trials: int | None = None, folds: int = 5,
                      seed: int = 0) -> GeometryBaseline:
    """The geometry classifier's accuracies on the first ``train_trials`` training-object trials; its novel
    objects are the validation objects (a diagnostic informs choices, so it never reads the sealed test set)."""
    train = np.flatnonzero(data.split == "train")[:train_trials]
    test = np.flatnonzero(data.split == "val")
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
    return GeometryBaseline(len(train), _kfold(full, y, folds, seed), _kfold(geometry, y, folds, seed), novel,
                            _base(y), _base(data.y[test]))
