"""The outcome against the paddles' overlap with the target: how sharp the labels' edge is.

A grasp of a graspable object can converge only where the paddles face it
(:func:`graspal.diagnostics.features.paddle_overlap`, the share of the paddles' length against it).
Where γ turns from 0 to 1 over a narrow band of overlap, a learner that locates the object predicts
it; where even whole paddles against the target leave γ open, γ hinges on what the overlap does not
say (the object's shape, its yaw, contact), and the labels take many trials to learn, for any learner.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspal.diagnostics.features import GEOMETRY, Features

EDGES = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)  # band edges, in paddle lengths; the last band is the whole paddle


@dataclass(frozen=True)
class Band:
    """Training-object trials whose overlap lies in [low, high) paddle lengths, and their rate of γ = 1.

    ``low`` None: a gap (no overlap); ``high`` None: the whole paddle faces the target (overlap 1).
    """

    low: float | None
    high: float | None
    trials: int
    converged: float  # fraction ending CONVERGED (γ = 1); NaN for an empty band

    @property
    def name(self) -> str:
        if self.low is None:
            return "none (a gap)"
        return "whole paddle" if self.high is None else f"{self.low:g} – {self.high:g}"


def outcome_by_overlap(data: Features, edges: tuple[float, ...] = EDGES) -> list[Band]:
    """The rate of γ = 1 per overlap band on the training-object trials whose target's extents are known."""
    overlap = data.geometry[:, GEOMETRY.index("paddle_overlap")]
    known = (data.split == "train") & ~np.isnan(overlap)
    bands = []
    for low, high in zip((None, *edges), (*edges, None)):
        inside = known.copy()
        if low is not None:
            inside &= overlap >= low
        if high is not None:
            inside &= overlap < high
        rate = float(data.y[inside].mean()) if inside.any() else float("nan")
        bands.append(Band(low, high, int(inside.sum()), rate))
    return bands


def whole_paddle_by_target(data: Features) -> list[tuple[str, int, float]]:
    """(target, trials, rate of γ = 1) of the training-object trials that face whole paddles, per target.

    Below 1 for a graspable object: γ hinges on more than where it lies (its shape rolls it out, a
    distractor on top, contact).
    """
    overlap = data.geometry[:, GEOMETRY.index("paddle_overlap")]
    whole = (data.split == "train") & (overlap >= 1.0)
    return [(str(name), int((whole & (data.target == name)).sum()),
             float(data.y[whole & (data.target == name)].mean()))
            for name in sorted(set(data.target[whole].tolist()))]
