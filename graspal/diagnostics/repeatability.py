"""Label repeatability: the same scene and goal replayed under small physical perturbations.

A real robot never meets a scene twice exactly: objects lie a few millimetres and degrees off, and
contacts differ. Each recorded trial is replayed ``replays`` times with its goal, its scene's objects
moved by N(0, position_sd²) in x and y and turned by N(0, yaw_sd²), and its γ (000 eq. 1) compared
with the recorded one. The agreement rate bounds the accuracy any predictor of γ can reach.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Iterable

import numpy as np

from graspal.control.base import Controller
from graspal.core.trial import Trial

if TYPE_CHECKING:  # pybullet is imported where a backend is built, not here
    from graspal.backends.pybullet.backend import PybulletBackend


@dataclass(frozen=True)
class Replay:
    """One recorded trial and the γ of each of its replays (None: no label)."""

    trial_id: int
    target: str
    recorded: int
    replayed: tuple[int | None, ...]

    @property
    def agreement(self) -> float:
        """Fraction of replays whose γ equals the recorded one."""
        return float(np.mean([g == self.recorded for g in self.replayed]))


def replay_trials(backend: PybulletBackend, controller: Controller, trials: Iterable[Trial], replays: int,
                  position_sd: float, yaw_sd: float, seed: int = 0) -> list[Replay]:
    """Replay each labelled trial ``replays`` times on ``backend`` (a started PybulletBackend)."""
    out = []
    for trial in trials:
        if trial.label is None:
            continue
        rng = np.random.default_rng([seed, trial.trial_id])
        labels = []
        for _ in range(replays):
            backend.replay_scene(trial.seed, trial.split, rng, position_sd, yaw_sd)
            labels.append(backend.execute(trial.goal, controller, trial.trial_id).label)
        target = next(o.name for o in trial.objects if o.role == "target")
        out.append(Replay(trial.trial_id, target, int(trial.label), tuple(labels)))
    return out


def agreement(replays: list[Replay]) -> tuple[float, float]:
    """(mean agreement of a replay with its recording, fraction of trials whose replays all agree)."""
    if not replays:
        return float("nan"), float("nan")
    return (float(np.mean([r.agreement for r in replays])),
            float(np.mean([r.agreement == 1.0 for r in replays])))
