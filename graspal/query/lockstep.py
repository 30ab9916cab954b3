"""Episodes in lockstep: E episodes of 000 §IV-D (E seeds of one motivator, or any E motivators) run at once,
their ConvNets stacked as one model (graspal.networks.stacked), so the update and the test pass — most of a
query's time — run once for all E: for a device whose small convolutions leave it idle (a GPU). On this
project's CPU (docs/results/takahashi2018/bench_query.txt) the stack is slower per episode than one episode
alone at every E > 1 (oneDNN's grouped convolutions), so there one 1-thread process per core runs fastest.

Each episode keeps everything it has alone: its weights, optimiser state, minibatches, dropout masks, U_s
and U_e draws, motivator and motivator stream (graspal.query.loop.Episode); its motivator scores with its
own network, a copy of its slice of the stack. So an episode in a batch is the episode alone, up to float
rounding in the stacked passes: with one CPU thread, to the last bit (tests/test_lockstep.py: the same x*,
curve, weights and optimiser state; bench_query.py checks it at 000's sizes); with more threads the grouped
convolutions may sum in another order. Pool mode only: every
episode adds one sample to L per query, so all E minibatches have one size.

``curve.csv`` goes to each episode's directory after every query; the resume state of all E goes to one
file, atomically, so a kill leaves them at one query; when the batch ends each directory also gets its
own ``state.pt``, as an episode alone leaves it. ``update_s`` is the stacked update's time over E, each
episode's share; ``selection_s`` its motivator's own time.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F

from graspal.core.artifacts import CurveRow
from graspal.core.errors import require
from graspal.core.pool import Pool
from graspal.core.samples import Samples
from graspal.motivators.base import Motivator
from graspal.networks.conv import ConvNet
from graspal.networks.stacked import StackedConvNet, episode_optimizer_state, stacked_optimizer_state
from graspal.query.config import QueryConfig
from graspal.query.loop import Episode, Learner, drive
from graspal.query.state import load_batch, save_batch, save_state
from graspal.training.step import optimizer, require_finite_weights


class Lockstep:
    """The Learner of E episodes: their ConvNets stacked, one optimiser over the stack (elementwise, so each
    episode's steps are its own), one update pass and one test pass for all E."""

    def __init__(self, networks: Sequence[ConvNet], config: QueryConfig) -> None:
        self.networks = list(networks)
        self.model = StackedConvNet(self.networks).to(next(self.networks[0].parameters()).device)
        self.optimizer = optimizer(config.optimizer, config.lr, self.model.parameters())
        self.lr = config.lr
        self.minibatch, self.batch_size = config.minibatch, config.batch_size

    def update(self, pools: Sequence[Pool], labelled: Sequence[np.ndarray], steps: int,
               generators: Sequence[torch.Generator]) -> None:
        """``steps`` steps of every episode on its L, each minibatch drawn from its own generator as
        graspal.query.update.TorchUpdate draws it; then each episode's network gets its new weights."""
        sizes = {len(rows) for rows in labelled}
        require(len(sizes) == 1, "|L|", sorted(sizes), "one |L| for every episode in lockstep (pool mode)")
        rows = [torch.as_tensor(r, dtype=torch.long) for r in labelled]
        self.model.train()
        for _ in range(steps):
            batches = [r if len(r) <= self.minibatch else r[torch.randperm(len(r), generator=gen)[: self.minibatch]]
                       for r, gen in zip(rows, generators)]
            parts = [pool[b.to(pool.y.device)] for pool, b in zip(pools, batches)]
            z, g, s, y = (torch.stack(t) for t in zip(*parts))
            logits = self.model(z, g, s, generators)
            loss = F.cross_entropy(logits.flatten(0, 1), y.flatten(), reduction="none").view(y.shape).mean(1).sum()
            self.optimizer.zero_grad(set_to_none=True)
            loss.backward()
            self.optimizer.step()
        require_finite_weights(self.model, "query", f"a lockstep update on |L| = {len(rows[0])}", "query.lr", self.lr)
        self.model.eval()
        self.model.unstack_into(self.networks)

    @torch.no_grad()
    def score(self, tests: Sequence[Pool]) -> list[float]:
        """Each episode's test accuracy (graspal.training.predict.accuracy), one stacked pass B rows at a time."""
        test = tests[0]
        self.model.eval()
        correct = torch.zeros(self.model.count, dtype=torch.long)
        for rows in torch.arange(len(test), device=test.y.device).split(self.batch_size):
            z, g, s, y = test[rows]
            p = torch.softmax(self.model(z, g, s), dim=-1)
            correct += (p.argmax(-1) == y).sum(1).cpu()
        return [float(c) / len(test) for c in correct.tolist()]

    def state_dict(self, e: int) -> dict[str, Any]:
        return episode_optimizer_state(self.optimizer.state_dict(), e)

    def load_state_dicts(self, states: Sequence[dict[str, Any]]) -> None:
        """Every episode's optimiser state; the stack was built from the episodes' restored networks."""
        self.optimizer.load_state_dict(stacked_optimizer_state(states))


def run_lockstep(
    networks: Sequence[ConvNet],
    motivators: Sequence[Motivator],
    train: Samples,
    test: Samples,
    config: QueryConfig,
    seeds: Sequence[int],
    directories: Sequence[Path],
    state: Path,
    *,
    device: torch.device | str = "cpu",
    on_row: Callable[[int, CurveRow], None] | None = None,
) -> list[list[CurveRow]]:
    """Run (or resume from ``state``) episode e = (networks[e], motivators[e], seeds[e]) into directories[e],
    all E in lockstep; return their curves. ``on_row(e, row)`` sees each newly finished row."""
    require(len(networks) == len(motivators) == len(seeds) == len(directories) >= 1, "episodes",
            (len(networks), len(motivators), len(seeds), len(directories)),
            "as many networks, motivators, seeds and directories, at least one of each")
    require(len({Path(d).resolve() for d in directories}) == len(directories), "directories",
            [str(d) for d in directories], "one directory per episode")
    episodes = [Episode(n, m, train, test, config, seed, d, device=device,
                        on_row=None if on_row is None else functools.partial(on_row, i))
                for i, (n, m, seed, d) in enumerate(zip(networks, motivators, seeds, directories))]
    saved = load_batch(Path(state), [e.settings for e in episodes])
    restored = None if saved is None else [e.restore(s, n) for e, s, n in zip(episodes, saved, networks)]
    learner: Learner = Lockstep(networks, config)

    def save() -> None:
        save_batch(Path(state), [e.state(n, learner.state_dict(i)) for i, (e, n) in enumerate(zip(episodes, networks))])

    drive(episodes, learner, restored, save)
    for i, (e, network) in enumerate(zip(episodes, networks)):
        save_state(e.directory, e.state(network, learner.state_dict(i)))
    return [e.curve for e in episodes]
