"""Where a query's candidates come from and how the chosen x* is answered.

- :class:`PoolSource`, 000 §IV-D: U_s is a random subset of the unlabelled training pool U and the
  answer is x*'s recorded label γ.
- :class:`LiveSource` (beyond the paper): each query faces a new scene; the candidates are goals g
  sampled for that scene's depth image z and head angle s; x* is executed on the robot, labelled by
  its controller's terminal state (000 eq. 1), recorded to MCAP like a collected trial, and added to
  the pool as a new sample.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol

import numpy as np
import torch

from graspal.backends.base import LiveBackend
from graspal.control.base import Controller

from graspal.core.errors import require
from graspal.core.pool import Candidates, Pool
from graspal.core.samples import Samples
from graspal.core.trial import Goal, trial_seed
from graspal.query.config import QueryConfig
from graspal.recording import ShardWriter


class Source(Protocol):
    """The candidates of each query and the answer to it."""

    def check(self, config: QueryConfig, train: Samples, test: Samples, subset: bool) -> None:
        """Refuse settings this source cannot satisfy, before any work."""

    def candidates(self, pool: Pool, unlabelled: np.ndarray, rng: np.random.Generator, size: int | None,
                   query: int) -> Candidates:
        """U_s of query ``query`` (``size`` None: all of U)."""

    def answer(self, pool: Pool, candidates: Candidates, choice: int, query: int) -> int | None:
        """Reveal the label of candidate ``choice``; return its pool row (None: the trial gave no label)."""

    def state_dict(self, pool: Pool) -> dict[str, Any]:
        """What the source changed in ``pool`` and needs to continue identically (a live source: the samples its
        trials added), saved with every finished query; tensors only where the pool's are."""

    def load_state_dict(self, pool: Pool, state: dict[str, Any]) -> None:
        """Put :meth:`state_dict`'s ``state`` back into a fresh ``pool`` on resume (a live source: append its
        samples, in order)."""


class PoolSource:
    """000 §IV-D: candidates are pool rows, answers their recorded labels."""

    def check(self, config: QueryConfig, train: Samples, test: Samples, subset: bool) -> None:
        config.check_pool(train.y, len(test), subset)

    def candidates(self, pool: Pool, unlabelled: np.ndarray, rng: np.random.Generator, size: int | None,
                   query: int) -> Candidates:
        rows = rng.choice(unlabelled, size=size, replace=False) if size is not None else unlabelled
        return pool.candidates(rows)

    def answer(self, pool: Pool, candidates: Candidates, choice: int, query: int) -> int | None:
        return int(candidates.index[choice])

    def state_dict(self, pool: Pool) -> dict[str, Any]:
        return {}

    def load_state_dict(self, pool: Pool, state: dict[str, Any]) -> None:
        return None


LIVE_TRIALS = 1_000_000  # query k's scene seed and trial id: LIVE_TRIALS + k, apart from any collected trial's


class LiveSource:
    """Live queries on a robot: one new scene per query, |U_s| sampled goals, the choice executed."""

    def __init__(self, backend: LiveBackend, controller: Controller, seed: int, goals: int, shard: Path,
                 config_yaml: str) -> None:
        self.backend, self.controller, self.seed, self.goals = backend, controller, seed, goals
        self.shard, self.config_yaml = shard, config_yaml
        self._scene: tuple[int, list[Goal]] | None = None
        self._base = 0  # pool rows before the first live answer
        self._writer: ShardWriter | None = None

    def __enter__(self) -> "LiveSource":
        self._writer = ShardWriter(self.shard, self.config_yaml, {"source": "query"}, resume=True)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._writer is not None:
            self._writer.close()

    def check(self, config: QueryConfig, train: Samples, test: Samples, subset: bool) -> None:
        config.check_initial(train.y, len(test))
        left = len(train) - config.initial_size
        require(config.evaluation_size <= left, "query.evaluation_size", config.evaluation_size,
                f"at most the {left} unlabelled collected samples U_e is drawn from")
        self._base = len(train)

    def candidates(self, pool: Pool, unlabelled: np.ndarray, rng: np.random.Generator, size: int | None,
                   query: int) -> Candidates:
        seen = self.backend.new_scene(trial_seed(self.seed, LIVE_TRIALS + query), "train")
        goals = [self.backend.sample_goal(rng) for _ in range(size or self.goals)]
        self._scene = (query, goals)
        n, device = len(goals), pool.y.device
        z = torch.as_tensor(seen.depth, dtype=torch.float32, device=device).unsqueeze(0)
        g = torch.as_tensor(np.stack([goal.vector() for goal in goals]), device=device)
        s = torch.full((n, 1), float(seen.head_angle), device=device)
        return Candidates(z, g, s, torch.arange(n, device=device), z_index=torch.zeros(n, dtype=torch.long,
                                                                                            device=device))

    def answer(self, pool: Pool, candidates: Candidates, choice: int, query: int) -> int | None:
        assert self._scene is not None and self._scene[0] == query, "answer() before candidates()"
        trial = self.backend.execute(self._scene[1][choice], self.controller, trial_id=LIVE_TRIALS + query)
        assert self._writer is not None, "use LiveSource as a context manager"
        if trial.trial_id not in self._writer.trial_ids:  # a resumed run re-executes the same trial
            self._writer.write(trial)
        if trial.label is None:
            return None
        z, g, s = candidates.batch(torch.tensor([choice], device=candidates.index.device))
        return pool.append(z[0], g[0], s[0], int(trial.label))

    def state_dict(self, pool: Pool) -> dict[str, Any]:
        """The live samples added to the pool, cloned: torch.save of a slice would write the whole pool's storage."""
        rows = slice(self._base, len(pool))
        return {k: getattr(pool, k)[rows].cpu().clone() for k in ("z", "g", "s", "y")}

    def load_state_dict(self, pool: Pool, state: dict[str, Any]) -> None:
        for i in range(len(state["y"])):
            pool.append(state["z"][i], state["g"][i], state["s"][i], int(state["y"][i]))
