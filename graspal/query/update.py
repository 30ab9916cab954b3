"""How the network learns from L after each query (its test accuracy: graspal.training.predict.accuracy).

000 §IV-D says only "after each query, we update the neural network". The query loop calls an
:class:`Update` with the rows of L and a step count (``initial_steps`` before query 0, ``steps``
after each query); :class:`TorchUpdate` is the plain-torch default. Another learner plugs in by
implementing the same three methods (its optimiser state goes through state_dict, so a resumed
episode continues it exactly).
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
import torch

from graspal.core.pool import Pool
from graspal.networks.base import GraspNetwork
from graspal.training.step import optimizer, require_finite_weights, train_step


class Update(Protocol):
    """Trains the network on the labelled set L."""

    def __call__(self, network: GraspNetwork, pool: Pool, labelled: np.ndarray, steps: int,
                 generator: torch.Generator) -> None:
        """``steps`` updates of ``network`` on pool rows ``labelled`` (L); all randomness from ``generator``."""

    def state_dict(self) -> dict[str, Any]:
        """Everything besides the network's weights needed to continue identically (optimiser state)."""

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore :meth:`state_dict`'s ``state`` on resume, the network's weights already loaded."""


class TorchUpdate:
    """``steps`` optimiser steps, each on a minibatch of L drawn without replacement (all of L when small);
    weights that went non-finite stop the episode (:class:`graspal.training.step.Diverged`, naming ``query.lr``)."""

    def __init__(self, network: GraspNetwork, optimizer_name: str, lr: float, minibatch: int) -> None:
        self.optimizer = optimizer(optimizer_name, lr, network.parameters())
        self.lr, self.minibatch = lr, minibatch

    def __call__(self, network: GraspNetwork, pool: Pool, labelled: np.ndarray, steps: int,
                 generator: torch.Generator) -> None:
        rows = torch.as_tensor(labelled, dtype=torch.long)
        for _ in range(steps):
            batch = rows
            if len(rows) > self.minibatch:
                batch = rows[torch.randperm(len(rows), generator=generator)[: self.minibatch]]
            batch = batch.to(pool.y.device)
            train_step(network, self.optimizer, (pool.z[batch], pool.g[batch], pool.s[batch]), pool.y[batch],
                       generator)
        if steps:
            require_finite_weights(network, "query", f"in an update on |L| = {len(rows)}", "query.lr", self.lr)

    def state_dict(self) -> dict[str, Any]:
        return self.optimizer.state_dict()

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.optimizer.load_state_dict(state)
