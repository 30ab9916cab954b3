"""Training batches: seeded epoch shuffling over a Pool, 001's frame subsampling, the split by trial."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import torch

from graspal.core.errors import InputError
from graspal.core.pool import Pool
from graspal.core.samples import Samples

# Stream tags for derive_seed, so shuffling, dropout and mirroring of one run never share a random stream.
SHUFFLE, DROPOUT, MINIBATCH, MIRROR = 0, 1, 2, 3


def derive_seed(seed: int, *keys: int) -> int:
    """A 63-bit seed for the stream (seed, *keys); independent streams for different keys."""
    return int(np.random.SeedSequence([seed, *keys]).generate_state(1, np.uint64)[0] >> np.uint64(1))


class Batches(torch.utils.data.Sampler):
    """Rows of a pool in batches: in order, or in a permutation drawn anew for each epoch from (seed, epoch).

    Drawing each epoch's permutation from its own seed (not from a running generator) makes a run
    resumed at epoch e shuffle exactly as the uninterrupted run; Lightning calls ``set_epoch``.
    """

    def __init__(self, size: int, batch_size: int, seed: int | None = None) -> None:
        self.size, self.batch_size, self.seed, self.epoch = size, batch_size, seed, 0

    def set_epoch(self, epoch: int) -> None:
        self.epoch = epoch

    def __len__(self) -> int:
        return -(-self.size // self.batch_size)

    def __iter__(self) -> Iterator[torch.Tensor]:
        if self.seed is None:
            order = torch.arange(self.size)
        else:
            generator = torch.Generator().manual_seed(derive_seed(self.seed, SHUFFLE, self.epoch))
            order = torch.randperm(self.size, generator=generator)
        yield from order.split(self.batch_size)


def loader(pool: Pool, batch_size: int, seed: int | None = None) -> torch.utils.data.DataLoader:
    """A DataLoader yielding (z, g, s, y) batches of ``pool``; shuffled per epoch when ``seed`` is given.

    Its own generator keeps the DataLoader's per-iterator base seed off the global RNG.
    """
    return torch.utils.data.DataLoader(pool, sampler=Batches(len(pool), batch_size, seed), batch_size=None,
                                       generator=torch.Generator().manual_seed(0))


def subsample_frames(samples: Samples, fraction: float) -> Samples:
    """Keep ``fraction`` of each trial's frames, evenly spaced in time (001 §II-C: 4556 of 17,714 images).

    Consecutive frames of a trial are nearly the same image; spreading the kept ones over the trial
    keeps the variety while dropping the near-duplicates. Every trial keeps at least one frame.
    """
    if fraction >= 1.0:
        return samples
    keep = []
    for trial in np.unique(samples.trial):
        rows = np.flatnonzero(samples.trial == trial)
        rows = rows[np.argsort(samples.t[rows], kind="stable")]
        count = max(1, int(round(fraction * rows.size)))
        keep.append(rows[np.unique(np.round(np.linspace(0, rows.size - 1, count)).astype(int))])
    return samples.subset(np.sort(np.concatenate(keep)))


def first_trials(samples: Samples, count: int | None) -> Samples:
    """The samples of the first ``count`` trials by id (all when None); refuses a count beyond the set."""
    if count is None:
        return samples
    trials = np.unique(samples.trial)
    if count > trials.size:
        raise InputError(f"train.trials={count}: the labelled training set has only {trials.size} trials")
    return samples.subset(np.flatnonzero(np.isin(samples.trial, trials[:count])))


def split_by_trial(samples: Samples, fraction: float, seed: int) -> tuple[Samples, Samples]:
    """(rest, held-out): about ``fraction`` of the trials, all frames of a trial on the same side."""
    trials = np.unique(samples.trial)
    if not 0.0 < fraction < 1.0 or trials.size < 2:
        raise InputError(f"split_by_trial: need 0 < fraction < 1 and ≥ 2 trials, got {fraction} and {trials.size}")
    count = min(trials.size - 1, max(1, int(round(fraction * trials.size))))
    held = np.random.default_rng(seed).choice(trials, size=count, replace=False)
    mask = np.isin(samples.trial, held)
    return samples.subset(np.flatnonzero(~mask)), samples.subset(np.flatnonzero(mask))
