"""The initial labelled set L of 000 §IV-D."""

from __future__ import annotations

import numpy as np


def initial_labelled(labels: np.ndarray, positives: int, negatives: int, rng: np.random.Generator) -> np.ndarray:
    """000 §IV-D: draw ``positives`` rows with γ = 1, then ``negatives`` with γ = 0, without replacement."""
    ones = rng.choice(np.flatnonzero(labels == 1), size=positives, replace=False)
    zeros = rng.choice(np.flatnonzero(labels == 0), size=negatives, replace=False)
    return np.concatenate([ones, zeros]).astype(np.int64)
