"""Privileged inputs of a trial: what the simulator knows and no depth image states outright.

The geometry baseline (:mod:`graspal.diagnostics.geometry_baseline`) learns γ from these instead of from
(z, g, s): the target's identity, its pose, the goal relative to it (000 §IV-C's g in the target's frame),
its extents where the backend's object catalog knows them, how high distractors stack on it, and how
much of the paddles' length faces the target (:func:`paddle_overlap`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Iterable

import numpy as np

from graspal.core.trial import Goal, Trial
from graspal.recording.labelling import target_name
from graspal.robot.model import paddle_extents

Extents = Callable[[str], tuple[float, float, float] | None]  # an object's upright (x, y, z) extents, m

GEOMETRY = ("goal_dx", "goal_dy", "goal_dz", "target_x", "target_y", "target_yaw", "extent_along",
            "extent_across", "extent_up", "stack_top", "distractors", "paddle_overlap")


def yaw_of(quaternion: tuple[float, float, float, float]) -> float:
    """Rotation about z of an xyzw quaternion, rad."""
    x, y, z, w = quaternion
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


@dataclass(frozen=True)
class Features:
    """One row per labelled trial: geometry columns (GEOMETRY), the target's name, γ and the split."""

    geometry: np.ndarray  # (T, len(GEOMETRY)) float64, NaN where unknown
    target: np.ndarray  # (T,) names
    y: np.ndarray  # (T,) γ
    split: np.ndarray  # (T,) graspal.core.trial.SPLITS: "train", "val", "test", "near"
    trial: np.ndarray  # (T,) trial ids

    def identity(self, names: list[str]) -> np.ndarray:
        """(T, len(names)) one-hot of the target among ``names`` (all zero for an unseen one)."""
        return (self.target[:, None] == np.asarray(names)[None, :]).astype(np.float64)


def trial_features(trial: Trial, extents: Extents) -> list[float]:
    """GEOMETRY of one trial: the left hand's goal in the target's frame, the target's pose and size."""
    target = next(o for o in trial.objects if o.role == "target")
    yaw = yaw_of(target.orientation)
    c, s = math.cos(yaw), math.sin(yaw)
    d = np.asarray(trial.goal.left) - np.asarray(target.position)
    size = extents(target.name)
    along, across, up = (math.nan,) * 3 if size is None else size
    if size is not None:  # the extents seen along the hands' closing axis (y) and across it (x)
        along = abs(s) * size[0] + abs(c) * size[1]
        across = abs(c) * size[0] + abs(s) * size[1]
    near = [o.position[2] for o in trial.objects
            if o.role != "target" and math.dist(o.position[:2], target.position[:2]) < 0.1]
    top = max(near, default=target.position[2])
    overlap = paddle_overlap(trial.goal, target.position[0], across)
    return [c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2], target.position[0], target.position[1], yaw,
            along, across, up, top, len(trial.objects) - 1, overlap]


def paddle_overlap(goal: Goal, target_x: float, across: float) -> float:
    """The share of the paddles' length, along x, that lies against the target at the goal (000 §IV-C's g).

    Each paddle spans goal x ± half its length (the robot model's paddle); the target spans
    target_x ± across / 2. 1: both whole paddles face the target; negative: the gap, in paddle lengths.
    The smaller of the two hands'; NaN where the target's extent is unknown.
    """
    if math.isnan(across):
        return math.nan
    length = paddle_extents()[0]
    share = min(min(x + length / 2, target_x + across / 2) - max(x - length / 2, target_x - across / 2)
                for x in (goal.left[0], goal.right[0])) / length
    return round(share, 9)  # whole paddles give exactly 1


def features(trials: Iterable[Trial], extents: Extents) -> Features:
    """Features of the trials that carry a label γ (the others give no training signal)."""
    rows, names, ys, splits, ids = [], [], [], [], []
    for trial in trials:
        if trial.label is None:
            continue
        rows.append(trial_features(trial, extents))
        names.append(target_name(trial))
        ys.append(trial.label)
        splits.append(trial.split)
        ids.append(trial.trial_id)
    return Features(np.asarray(rows, dtype=np.float64).reshape(len(rows), len(GEOMETRY)), np.asarray(names),
                    np.asarray(ys, dtype=np.int64), np.asarray(splits), np.asarray(ids, dtype=np.int64))
