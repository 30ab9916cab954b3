"""The label stage's library: labelled samples (x, γ), x = (z, g, s), from recorded trials (000 §IV-C).

A trial's label γ is its control program's terminal state (000 eq. 1): the recorded outcome by
default, or one re-derived from the stored φ, φ̇ traces with the configured ε1, ε2 (pass
``outcome=lambda trial: relabel(trial, eps1, eps2)``). Each frame chosen from a trial inherits
that label (001 §II-C). Trials without a label (UNDEFINED, or never settled) are left out and
reported with their reasons. Trials of different splits (``Trial.split``: training objects and each
set of novel objects) never share a :class:`Samples`.

A novel-object trial's samples are its pre-grasp frames (``Frame.pregrasp``): the images the robot
takes at rest before its program acts, which are what it has when it must predict γ (001 §III sums the
predictions of K = 5 of them; 001 Figs. 7–8: images "taken before the grasp action started"). 000 §IV-C
takes 10 samples from all of a test trial's frames instead; graspal keeps the test to what a prediction is
made from. A training trial's samples are drawn from all its frames, as below.

Frames are chosen by stratified sampling: a trial's eligible frames are cut into ``count``
equal, consecutive strata and one frame is drawn uniformly from each. The samples so span
the whole grasp, as 000 §IV-C's 20 samples per training trial do, without the
near-duplicates that neighbouring 10 Hz frames give a purely random draw (001 §II-C subsamples
for that reason), and the draw still varies with the seed where a fixed even spacing would
not. With ``include_first`` the first stratum always gives its first frame: the view before
the program acts, which is what the robot has when it must predict γ (001 Fig. 7; the
backend's ``new_scene`` observation).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import asdict, dataclass, field
from typing import Any, Callable, Collection, Iterable, Mapping

import numpy as np

from graspal.core.samples import Samples
from graspal.core.trial import ControllerState, GOAL_SIZE, Trial, label

Outcome = Callable[[Trial], ControllerState]


def recorded_outcome(trial: Trial) -> ControllerState:
    """The outcome classified online while the trial ran."""
    return trial.outcome


@dataclass(frozen=True)
class Excluded:
    """A trial left out of the dataset because its outcome gives no label γ."""

    trial_id: int
    split: str
    target: str
    outcome: ControllerState
    reason: str


@dataclass
class Dataset:
    """The labelled samples per split, and the trials left out."""

    samples: dict[str, Samples]  # split -> samples, rows by trial id, then in frame order
    excluded: list[Excluded] = field(default_factory=list)  # by trial id

    def balance(self) -> dict[str, Any]:
        """Counts of γ = 1 / 0 per split and per target object, in trials and in samples; the exclusions."""
        splits = {}
        for split, s in self.samples.items():
            first = np.unique(s.trial, return_index=True)[1]
            per_target = {
                name: _counts(s.y[s.target == name], s.y[first][s.target[first] == name])
                for name in sorted(set(s.target.tolist()))
            }
            splits[split] = {**_counts(s.y, s.y[first]), "by_target": per_target}
        return {
            "splits": splits,
            "excluded": {
                "trials": len(self.excluded),
                "by_reason": dict(sorted(Counter(e.reason for e in self.excluded).items())),
                "by_split": dict(sorted(Counter(e.split for e in self.excluded).items())),
                "list": [{**asdict(e), "outcome": e.outcome.value} for e in self.excluded],
            },
        }


def _counts(sample_y: np.ndarray, trial_y: np.ndarray) -> dict[str, dict[str, int]]:
    def by_label(y: np.ndarray) -> dict[str, int]:
        return {"1": int(np.sum(y == 1)), "0": int(np.sum(y == 0))}

    return {"trials": by_label(trial_y), "samples": by_label(sample_y)}


def select_frames(n: int, count: int, rng: np.random.Generator, include_first: bool = True) -> np.ndarray:
    """Sorted indices of ``count`` of ``n`` frames, one uniform draw per equal stratum (all if n ≤ count)."""
    if count <= 0:
        raise ValueError(f"count={count}: expected a positive number of frames per trial")
    if n <= count:
        return np.arange(n)
    edges = np.rint(np.linspace(0, n, count + 1)).astype(np.int64)  # strata of ≥ 1 frame since n > count
    picks = rng.integers(edges[:-1], edges[1:])
    if include_first:
        picks[0] = 0
    return picks


def target_name(trial: Trial) -> str:
    """The name of the trial's target object ("" when the scene has none)."""
    names = [o.name for o in trial.objects if o.role == "target"]
    if len(names) > 1:
        raise ValueError(f"trial {trial.trial_id}: {len(names)} target objects {names}: expected at most one")
    return names[0] if names else ""


def _reason(trial: Trial, outcome: ControllerState) -> str:
    if outcome is trial.outcome:
        return trial.reason or outcome.value
    return f"{outcome.value} under the configured ε1, ε2 (recorded {trial.outcome.value})"


def build_dataset(
    trials: Iterable[Trial],
    frames_per_trial: Mapping[str, int],
    rng: np.random.Generator,
    outcome: Outcome = recorded_outcome,
    controllers: Collection[str] = (),
    include_first: bool = True,
    pregrasp_splits: Collection[str] = (),
) -> Dataset:
    """Samples per split from ``trials`` (streamed: only the chosen frames are kept).

    ``frames_per_trial``: frames per trial drawn by strata for each such split, e.g. ``{"train": 20}``
    (000 §IV-C); ``pregrasp_splits``: splits whose samples are each trial's pre-grasp frames (a trial with
    none is left out, with its reason); a trial of any other split is an error. ``outcome``: the trial's
    terminal state γ^T. ``controllers``: only frames taken while one of these ran are eligible for a
    drawn split (empty: every frame). The frames of trial k are drawn from a generator seeded by (one draw
    from ``rng``, k): the same ``rng`` state picks the same frames of a trial whichever shards, order or
    other trials come with it.
    """
    for split, count in frames_per_trial.items():
        if count <= 0:
            raise ValueError(f"frames_per_trial[{split!r}]={count}: expected a positive number of frames")
    if set(frames_per_trial) & set(pregrasp_splits):
        raise ValueError(f"splits {sorted(set(frames_per_trial) & set(pregrasp_splits))}: drawn and pre-grasp both")
    root = int(rng.integers(2**63))
    splits = [*frames_per_trial, *pregrasp_splits]
    rows: dict[str, list[tuple[int, dict[str, np.ndarray]]]] = {split: [] for split in splits}
    excluded: list[Excluded] = []
    seen: set[int] = set()
    shape: tuple[int, ...] | None = None
    for trial in trials:
        tid = trial.trial_id
        if trial.split not in rows:
            raise ValueError(f"trial {tid}: split {trial.split!r}: expected one of {sorted(rows)}")
        if tid in seen:
            raise ValueError(f"trial {tid} appears twice among the trials")
        seen.add(tid)
        target = target_name(trial)
        state = outcome(trial)
        gamma = label(state)
        pregrasp = trial.split in pregrasp_splits
        eligible = [i for i, f in enumerate(trial.frames)
                    if (f.pregrasp if pregrasp else not controllers or f.controller in controllers)]
        if gamma is None or not eligible:
            why = _reason(trial, state) if gamma is None else (
                "no pre-grasp frames (recorded before graspal took them: collect again)" if pregrasp
                else "no eligible frames")
            excluded.append(Excluded(tid, trial.split, target, state, why))
            continue
        if pregrasp:
            chosen = [trial.frames[i] for i in eligible]
        else:
            trial_rng = np.random.default_rng([root, tid])
            picks = select_frames(len(eligible), frames_per_trial[trial.split], trial_rng, include_first)
            chosen = [trial.frames[eligible[i]] for i in picks]
        z = np.stack([f.depth for f in chosen]).astype(np.float32, copy=False)
        shape = shape or z.shape[1:]
        if z.shape[1:] != shape:
            raise ValueError(f"trial {tid}: depth frames of {z.shape[1:]}: expected {shape} like the others")
        n = len(chosen)
        columns = {
            "z": z,
            "g": np.tile(trial.goal.vector(), (n, 1)),
            "s": np.array([[f.head_angle] for f in chosen], dtype=np.float32),
            "y": np.full(n, gamma, dtype=np.int64),
            "trial": np.full(n, tid, dtype=np.int64),
            "target": np.full(n, target),
            "t": np.array([f.t for f in chosen], dtype=np.float32),
        }
        rows[trial.split].append((tid, columns))
    excluded.sort(key=lambda e: e.trial_id)
    return Dataset({split: _samples(parts, shape) for split, parts in rows.items()}, excluded)


def _samples(parts: list[tuple[int, dict[str, np.ndarray]]], shape: tuple[int, ...] | None) -> Samples:
    """Concatenate per-trial rows in trial-id order (an empty split gets 0 rows of the common shape)."""
    parts = sorted(parts, key=lambda p: p[0])
    if not parts:
        return Samples(
            z=np.zeros((0, *(shape or (0, 0))), dtype=np.float32),
            g=np.zeros((0, GOAL_SIZE), dtype=np.float32),
            s=np.zeros((0, 1), dtype=np.float32),
            y=np.zeros(0, dtype=np.int64),
            trial=np.zeros(0, dtype=np.int64),
            target=np.zeros(0, dtype=np.str_),
            t=np.zeros(0, dtype=np.float32),
        )
    return Samples(**{key: np.concatenate([p[1][key] for p in parts]) for key in parts[0][1]})
