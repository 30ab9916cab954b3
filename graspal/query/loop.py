"""One pool-based active-learning episode, 000 §IV-D, resumable query by query.

Initial L: ``initial_positive`` samples with γ = 1 and ``initial_negative`` with γ = 0 drawn at
random; U: the rest of the training pool. The network is trained on L (query 0), then each query
draws a fresh U_s ⊂ U (|U_s| = ``subset_size``; all of U for a motivator with subset = False) and
U_e ⊂ U (|U_e| = ``evaluation_size``), takes x* = argmax of the motivator's scores (ties: the
first candidate), reveals x*'s recorded γ, moves x* from U to L, updates the network and records
the novel-object test accuracy — until |L| = ``budget``.

Times of each query (curve.csv): ``selection_s`` is the motivator's scoring and argmax alone (000's
CT); ``robot_s`` the source's drawing of U_s, U_e and its answer (live: scene, rendering, trial);
``update_s`` the network's update. A motivator with ``notes()`` adds its notes on each query (ALBL: its arm).

Randomness: ``numpy.random.SeedSequence(seed)`` spawns three streams: a numpy Generator for L,
U_s and U_e; a torch Generator for the motivator (QueryContext.generator); a torch Generator for
the update (minibatches, dropout masks). All three are saved with every finished query, and so is the
state of a motivator that keeps one (``state_dict``: ALBL's bandit).
"""

from __future__ import annotations

import dataclasses
import functools
import time
from pathlib import Path
from typing import Callable

import numpy as np
import torch

from graspal.artifacts import CurveRow, write_curve
from graspal.motivators.base import Motivator, QueryContext, UpdateRule
from graspal.networks.base import GraspNetwork
from graspal.pool import Pool
from graspal.query.config import QueryConfig
from graspal.query.initial import initial_labelled
from graspal.query.sources import PoolSource, Source
from graspal.query.state import load_state, save_state
from graspal.query.update import TorchUpdate, Update
from graspal.samples import Samples
from graspal.training.predict import accuracy

Accuracy = Callable[[GraspNetwork, Pool], float]  # novel-object test accuracy of the network


def episode_streams(seed: int) -> tuple[np.random.Generator, torch.Generator, torch.Generator]:
    """(selection, motivator, update) random streams of the episode ``seed``."""
    selection, motivator, update = np.random.SeedSequence(seed).spawn(3)
    return (
        np.random.default_rng(selection),
        torch.Generator().manual_seed(int(motivator.generate_state(1)[0])),
        torch.Generator().manual_seed(int(update.generate_state(1)[0])),
    )


def choose(scores: torch.Tensor, n: int, name: str) -> int:
    """x* = argmax (the first of equal maxima), refusing scores of the wrong shape or not finite."""
    if tuple(scores.shape) != (n,):
        raise RuntimeError(f"motivator {name}: {tuple(scores.shape)} scores for {n} candidates")
    if not bool(torch.isfinite(scores).all()):
        raise RuntimeError(f"motivator {name}: {int((~torch.isfinite(scores)).sum())} scores are not finite")
    return int(torch.argmax(scores))


def _clock(device: torch.device) -> float:
    """time.perf_counter after the device's queued work is done (CUDA runs asynchronously)."""
    if device.type == "cuda":
        torch.cuda.synchronize(device)
    return time.perf_counter()


def episode_settings(network: GraspNetwork, motivator: Motivator, name: str, config: QueryConfig, seed: int,
                     train: Samples, test: Samples) -> dict:
    """What an episode's results depend on, stored with its state so a resume with other settings is refused."""
    options = getattr(motivator, "config", None)
    return {
        "seed": seed,
        "query": dataclasses.asdict(config),
        "motivator": name,
        "motivator_config": dataclasses.asdict(options) if dataclasses.is_dataclass(options) else None,
        "network": network.signature(),
        "pool": len(train),
        "test": len(test),
    }


def run_episode(
    network: GraspNetwork,
    motivator: Motivator,
    train: Samples,
    test: Samples,
    config: QueryConfig,
    seed: int,
    directory: Path,
    *,
    update: Update | None = None,
    score: Accuracy | None = None,
    device: torch.device | str = "cpu",
    on_row: Callable[[CurveRow], None] | None = None,
    source: Source | None = None,
) -> list[CurveRow]:
    """Run (or resume) the episode into ``directory``; return its whole curve.

    ``network`` must be freshly built the same way on every start (its weights are replaced by the
    saved ones on resume) and live on ``device``. ``update`` defaults to :class:`TorchUpdate`
    (config.optimizer, config.lr, config.minibatch), ``score`` to :func:`accuracy` on ``test``.
    ``directory`` receives ``state.pt`` after every finished query and ``curve.csv``; ``on_row``
    sees each newly finished row. ``source`` gives each query's candidates and answers it: the pool
    (000's protocol, the default) or a live robot. Settings it cannot satisfy fail before any work.
    """
    device = torch.device(device)
    name = f"{type(motivator).__module__}.{type(motivator).__qualname__}"
    source = source if source is not None else PoolSource()
    source.check(config, train, test, motivator.subset)
    check = getattr(motivator, "check", None)  # optional: refuse an unusable network before any work
    if check is not None:
        check(network)
    settings = episode_settings(network, motivator, name, config, seed, train, test)
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    if update is None:
        update = TorchUpdate(network, config.optimizer, config.lr, config.minibatch)
    if score is None:
        score = functools.partial(accuracy, batch_size=config.batch_size)
    pool, test_pool = Pool.of(train, device), Pool.of(test, device)
    rule = UpdateRule(config.optimizer, config.lr, config.lookahead_steps)
    selection, generator, update_generator = episode_streams(seed)

    def save(labelled: list[int], curve: list[CurveRow]) -> None:
        save_state(directory, {
            "settings": settings,
            "network": network.state_dict(),
            "update": update.state_dict(),
            "labelled": labelled,
            "source": source.state_dict(pool),
            "rng": {"selection": selection.bit_generator.state, "motivator": generator.get_state(),
                    "update": update_generator.get_state()},
            "curve": [row.as_dict() for row in curve],
            "motivator": motivator.state_dict() if hasattr(motivator, "state_dict") else {},
        })
        write_curve(directory, curve)
        if on_row is not None:
            on_row(curve[-1])

    state = load_state(directory, settings)
    if state is None:
        labelled = initial_labelled(train.y, config.initial_positive, config.initial_negative, selection).tolist()
        start = _clock(device)
        update(network, pool, np.asarray(labelled), config.initial_steps, update_generator)
        update_s = _clock(device) - start
        curve = [CurveRow(0, len(labelled), score(network, test_pool), 0.0, 0.0, update_s, None, None)]
        save(labelled, curve)
    else:
        network.load_state_dict(state["network"])
        update.load_state_dict(state["update"])
        source.load_state_dict(pool, state["source"])
        labelled = [int(i) for i in state["labelled"]]
        selection.bit_generator.state = state["rng"]["selection"]
        generator.set_state(state["rng"]["motivator"])
        update_generator.set_state(state["rng"]["update"])
        if hasattr(motivator, "load_state_dict"):
            motivator.load_state_dict(state["motivator"])
        curve = [CurveRow(**row) for row in state["curve"]]
        write_curve(directory, curve)

    unlabelled = np.ones(len(pool), dtype=bool)
    unlabelled[labelled] = False
    while len(labelled) < config.budget:
        start = _clock(device)
        u = np.flatnonzero(unlabelled)
        candidates = source.candidates(pool, u, selection, config.subset_size if motivator.subset else None,
                                       len(curve))
        u_e = selection.choice(u, size=config.evaluation_size, replace=False)
        known = pool.candidates(np.asarray(labelled)), pool.y[labelled]  # L and its γ, for a motivator that learns
        drawn = _clock(device)
        context = QueryContext(candidates, pool.candidates(u_e), rule, config.batch_size, generator, *known)
        choice = choose(motivator.scores(network, context), len(candidates), name)
        chosen = _clock(device)
        notes = motivator.notes() if hasattr(motivator, "notes") else {}
        index = source.answer(pool, candidates, choice, len(curve))  # x*'s pool row, its label revealed
        selection_s, robot_s = chosen - drawn, (drawn - start) + (_clock(device) - chosen)
        if index is None:  # a live trial that ended without a label: the query is spent, L unchanged
            if len(curve) > 2 * (config.budget - config.initial_size):
                raise RuntimeError(f"{len(curve)} queries for |L| = {len(labelled)}: most trials end without a"
                                   " label (UNDEFINED); check the backend's goals and scenes")
            curve.append(CurveRow(len(curve), len(labelled), curve[-1].accuracy, selection_s, robot_s, 0.0, None,
                                  None, notes))
            save(labelled, curve)
            continue
        unlabelled = np.append(unlabelled, np.zeros(len(pool) - len(unlabelled), dtype=bool))
        label = int(pool.y[index])
        labelled.append(index)
        unlabelled[index] = False
        start = _clock(device)
        update(network, pool, np.asarray(labelled), config.steps, update_generator)
        update_s = _clock(device) - start
        curve.append(CurveRow(len(curve), len(labelled), score(network, test_pool), selection_s, robot_s, update_s,
                              index, label, notes))
        save(labelled, curve)
    return curve
