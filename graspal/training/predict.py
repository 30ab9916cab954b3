"""Predictions of a trained network: P(γ | x) per sample, accuracy, and 001 §III's K-frame trial decision."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from graspal.core.pool import Pool
from graspal.core.samples import Samples
from graspal.networks.base import kept_mode


@torch.no_grad()
def probabilities(network: nn.Module, data: Samples | Pool, batch_size: int = 256) -> torch.Tensor:
    """(N, 2) softmax P(γ = 0), P(γ = 1) per sample, in eval mode (each submodule's mode restored after), on CPU."""
    pool = data if isinstance(data, Pool) else Pool.of(data)
    device = next(network.parameters()).device
    with kept_mode(network):
        network.eval()
        out = [
            torch.softmax(network(*(t.to(device) for t in pool[rows][:3])), dim=1).cpu()
            for rows in torch.arange(len(pool)).split(batch_size)
        ]
    return torch.cat(out) if out else torch.empty(0, 2)


def accuracy(network: nn.Module, data: Samples | Pool, batch_size: int = 256) -> float:
    """Fraction of samples whose most probable γ is their label (000's test accuracy)."""
    pool = data if isinstance(data, Pool) else Pool.of(data)
    if len(pool) == 0:
        raise ValueError("accuracy: no samples to evaluate")
    return float((probabilities(network, pool, batch_size).argmax(1) == pool.y.cpu()).double().mean())


def decide(p: torch.Tensor) -> int:
    """001 §III: argmax_j Σ_i^K p(γ^{t_i} = j) over K predictions (K, 2); a tie goes to γ = 0."""
    return int(p.sum(0).argmax())


@dataclass
class TrialPredictions:
    """One row per trial: its target object, true γ, decided γ and the summed probabilities."""

    trial: np.ndarray  # (T,) trial ids
    target: np.ndarray  # (T,) target object names
    y: np.ndarray  # (T,) γ the controller reached
    predicted: np.ndarray  # (T,) γ decided from K frames
    score: np.ndarray  # (T, 2) Σ_i^K p(γ = j) per trial


def first_frames(samples: Samples, k: int) -> dict[int, np.ndarray]:
    """Rows of the first ``k`` frames in time of each trial (all when it has fewer), in row order on ties."""
    out = {}
    for trial in np.unique(samples.trial):
        rows = np.flatnonzero(samples.trial == trial)
        out[int(trial)] = rows[np.argsort(samples.t[rows], kind="stable")[:k]]
    return out


def predict_trials(network: nn.Module, samples: Samples, k: int = 5, batch_size: int = 256) -> TrialPredictions:
    """Decide each trial's γ from its first K frames (001 §III, K = 5; images taken before the
    grasp, 001 Figs. 7–8).

    A novel-object set's samples (the label stage's val, test and near) are exactly each trial's pre-grasp
    frames: taken at the start pose, all at t = 0, before the first controller command, each a new read of
    the sensor (graspal.control.closed_loop); so its first K are K pre-grasp frames. Every frame of a trial
    inherits its trial's label (001 §II-C); a trial whose frames disagree is refused.
    """
    groups = first_frames(samples, k)
    for trial in groups:
        labels = np.unique(samples.y[np.flatnonzero(samples.trial == trial)])
        if labels.size != 1:
            raise ValueError(f"trial {trial}: frames carry different labels {labels.tolist()}; expected one γ")
    rows = np.concatenate(list(groups.values()))
    chunks = probabilities(network, samples.subset(rows), batch_size).split([len(r) for r in groups.values()])
    first = np.array([r[0] for r in groups.values()])
    return TrialPredictions(
        trial=np.array(list(groups), dtype=np.int64),
        target=samples.target[first],
        y=samples.y[first],
        predicted=np.array([decide(chunk) for chunk in chunks], dtype=np.int64),
        score=torch.stack([chunk.sum(0) for chunk in chunks]).numpy(),
    )
