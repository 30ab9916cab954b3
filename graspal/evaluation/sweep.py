"""000's comparison of motivators over episodes: ALC per setting, Table II and Table I."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from graspal.evaluation.alc import alc, shared_horizon
from graspal.evaluation.curves import LearningCurve, Setting, mean_curve
from graspal.evaluation.significance import TESTS, RandomizationResult, paired_test, randomization_test


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class SettingResult:
    """One setting (Q_A or Q_t) over all compared episodes."""

    setting: Setting
    horizon: float  # shared horizon (HORIZON_RULE), in the setting's unit
    horizon_set_by: tuple[str, int]  # (motivator, episode position) of the run that ends first
    alc: dict[str, np.ndarray]  # motivator -> (episodes,) ALC, episodes in the given order
    curves: dict[str, tuple[np.ndarray, np.ndarray]]  # motivator -> mean curve (x, accuracy)


def mean_std(values: Sequence[float]) -> tuple[float, float]:
    """Mean and sample standard deviation (ddof = 1; NaN for one value) over episodes."""
    values = np.asarray(values, dtype=np.float64)
    if values.size == 0:
        raise ValueError("mean_std: expected at least one value")
    std = float(values.std(ddof=1)) if values.size > 1 else float("nan")
    return float(values.mean()), std


def evaluate_setting(episodes: Mapping[str, Sequence[LearningCurve]], setting: Setting) -> SettingResult:
    """Per-episode ALC over the shared horizon, and each motivator's mean curve, for one setting."""
    owners = [(name, i) for name, curves in episodes.items() for i in range(len(curves))]
    if not owners:
        raise ValueError(f"{setting.name}: expected at least one episode")
    xs = {name: [setting.x(c) for c in curves] for name, curves in episodes.items()}
    horizon, first = shared_horizon([xs[name][i][-1] for name, i in owners])
    if not horizon > 0:
        raise ValueError(f"{setting.name}: the shared horizon is {horizon!r} {setting.unit}; ALC is undefined")
    scores = {
        name: np.array([alc(x, c.accuracy, horizon) for x, c in zip(xs[name], curves)])
        for name, curves in episodes.items()
    }
    curves = {name: mean_curve(list(c), setting) for name, c in episodes.items()}
    return SettingResult(setting, horizon, owners[first], scores, curves)


def pairwise(
    alcs: Mapping[str, np.ndarray],
    seed: int = 0,
    *,
    test: str = "unpaired",
    seeds: Mapping[str, Sequence[int | None]] | None = None,
) -> dict[tuple[str, str], RandomizationResult]:
    """The ``test`` of TESTS for every ordered pair (row, column) of motivators (000 Table I).

    ``paired`` pairs the episodes of row and column that ran with the same seed (``seeds[name][i]``
    is the seed of episode ``alcs[name][i]``); seeds only one of them ran are left out.
    """
    if test not in TESTS:
        raise ValueError(f"test={test!r}: expected one of {', '.join(TESTS)}")
    if test == "paired":
        if seeds is None:
            raise ValueError("test='paired': expected the seeds of every motivator's episodes")
        by_seed = {name: _by_seed(name, alcs[name], seeds.get(name)) for name in alcs}
    out: dict[tuple[str, str], RandomizationResult] = {}
    for row in alcs:
        for col in alcs:
            if row == col:
                continue
            if test == "unpaired":
                out[row, col] = randomization_test(alcs[row], alcs[col], seed=seed)
                continue
            shared = sorted(set(by_seed[row]) & set(by_seed[col]))
            if not shared:
                raise ValueError(f"test='paired': {row} and {col} share no seed; nothing to pair")
            out[row, col] = paired_test([by_seed[row][k] for k in shared], [by_seed[col][k] for k in shared],
                                        seed=seed)
    return out


def _by_seed(name: str, alcs: np.ndarray, seeds: Sequence[int | None] | None) -> dict[int, float]:
    """{seed: ALC} of one motivator's episodes, refusing missing or repeated seeds (no pair is then defined)."""
    if seeds is None or len(seeds) != len(alcs):
        raise ValueError(f"test='paired': seeds of {name}: expected one per episode ({len(alcs)}), got {seeds!r}")
    if any(s is None for s in seeds) or len(set(seeds)) != len(seeds):
        raise ValueError(f"test='paired': seeds of {name} {list(seeds)}: expected distinct integers, one per episode")
    return {int(s): float(a) for s, a in zip(seeds, alcs)}
