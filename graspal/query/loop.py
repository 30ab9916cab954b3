"""Pool-based active-learning episodes, 000 §IV-D, resumable query by query: one alone, or any E in step (drive).

Initial L: ``initial_positive`` samples with γ = 1 and ``initial_negative`` with γ = 0 drawn at
random; U: the rest of the training pool. The network is trained on L (query 0), then each query
draws a fresh U_s ⊂ U (|U_s| = ``subset_size``; all of U for a motivator with subset = False) and
U_e ⊂ U (|U_e| = ``evaluation_size``), takes x* = argmax of the motivator's scores (ties: the
first candidate), reveals x*'s recorded γ, moves x* from U to L, updates the network and records
the novel-object test accuracy — until |L| = ``budget``.

Times of each query (curve.csv): ``selection_s`` is the motivator's scoring and argmax alone (000's
CT); ``robot_s`` the source's drawing of U_s, U_e and its answer (live: scene, rendering, trial);
``update_s`` the network's update; each in seconds the process ran, time it was stopped left out
(graspal.core.clock). A motivator with ``notes()`` adds its notes on each query (ALBL: its arm).

Randomness: ``numpy.random.SeedSequence(seed)`` spawns three streams: a numpy Generator for L,
U_s and U_e; a torch Generator for the motivator (QueryContext.generator); a torch Generator for
the update (minibatches, dropout masks). All three are saved with every finished query, and so is the
state of a motivator that keeps one (``state_dict``: ALBL's bandit).
"""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path
from typing import Any, Callable, Protocol, Sequence

import numpy as np
import torch

from graspal.core.artifacts import CurveRow, write_curve
from graspal.core.clock import device_clock
from graspal.core.pool import Pool
from graspal.core.samples import Samples
from graspal.motivators.base import Motivator, QueryContext, UpdateRule, x_star
from graspal.networks.base import GraspNetwork
from graspal.query.config import QueryConfig
from graspal.query.initial import initial_labelled
from graspal.query.sources import PoolSource, Source
from graspal.query.state import load_state, save_state
from graspal.query.update import TorchUpdate, Update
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


def episode_settings(network: GraspNetwork, motivator: Motivator, name: str, config: QueryConfig, seed: int,
                     train: Samples, test: Samples) -> dict[str, Any]:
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


class Learner(Protocol):
    """Updates and scores the networks of one or more episodes that query in step (000 §IV-D's
    "update the neural network" and its test accuracy). Episode ``e`` selects with ``networks[e]``."""

    networks: Sequence[GraspNetwork]

    def update(self, pools: Sequence[Pool], labelled: Sequence[np.ndarray], steps: int,
               generators: Sequence[torch.Generator]) -> None:
        """``steps`` updates of every episode's network on its pool rows ``labelled[e]`` (L)."""

    def score(self, tests: Sequence[Pool]) -> list[float]:
        """Each episode's novel-object test accuracy."""

    def state_dict(self, e: int) -> dict[str, Any]:
        """Episode ``e``'s update state besides its weights (the optimiser's), as an episode alone saves it."""

    def load_state_dicts(self, states: Sequence[dict[str, Any]]) -> None:
        """Every episode's update state (``states[e]`` as ``state_dict(e)`` gave it), its network's weights loaded."""


class Alone:
    """One episode's network, updated by ``update`` and scored by ``score`` (the query loop's defaults)."""

    def __init__(self, network: GraspNetwork, update: Update, score: Accuracy) -> None:
        self.networks, self._update, self._score = [network], update, score

    def update(self, pools: Sequence[Pool], labelled: Sequence[np.ndarray], steps: int,
               generators: Sequence[torch.Generator]) -> None:
        self._update(self.networks[0], pools[0], labelled[0], steps, generators[0])

    def score(self, tests: Sequence[Pool]) -> list[float]:
        return [self._score(self.networks[0], tests[0])]

    def state_dict(self, e: int) -> dict[str, Any]:
        return self._update.state_dict()

    def load_state_dicts(self, states: Sequence[dict[str, Any]]) -> None:
        self._update.load_state_dict(states[0])


class Episode:
    """One episode of 000 §IV-D between its queries: pool, L, random streams, motivator and curve.

    A query is split where a learner may serve several episodes at once: :meth:`ask` draws U_s and U_e,
    scores them with the motivator and reveals x*'s label; the learner updates; :meth:`record` appends
    the row with the test accuracy.
    """

    def __init__(self, network: GraspNetwork, motivator: Motivator, train: Samples, test: Samples,
                 config: QueryConfig, seed: int, directory: Path, *, device: torch.device | str = "cpu",
                 on_row: Callable[[CurveRow], None] | None = None, source: Source | None = None) -> None:
        self.device = torch.device(device)
        self.name = f"{type(motivator).__module__}.{type(motivator).__qualname__}"
        self.source = source if source is not None else PoolSource()
        self.source.check(config, train, test, motivator.subset)
        check = getattr(motivator, "check", None)  # optional: refuse an unusable network before any work
        if check is not None:
            check(network)
        self.settings = episode_settings(network, motivator, self.name, config, seed, train, test)
        self.motivator, self.config, self.on_row = motivator, config, on_row
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.pool, self.test_pool = Pool.of(train, self.device), Pool.of(test, self.device)
        self.rule = UpdateRule(config.optimizer, config.lr, config.lookahead_steps)
        self.selection, self.generator, self.update_generator = episode_streams(seed)
        self.labelled: list[int] = []
        self.curve: list[CurveRow] = []
        self.unlabelled = np.ones(len(self.pool), dtype=bool)
        self._pending: tuple[float, float, dict, int | None] = (0.0, 0.0, {}, None)  # the open query's
        # selection_s, robot_s, notes and x*'s pool row (None: no label)

    @property
    def done(self) -> bool:
        return len(self.labelled) >= self.config.budget

    def begin(self) -> np.ndarray:
        """Draw the initial L (5 with γ = 1, 5 with γ = 0, 000 §IV-D); the learner trains on it before query 0."""
        self.labelled = initial_labelled(self.pool.y.cpu().numpy(), self.config.initial_positive,
                                         self.config.initial_negative, self.selection).tolist()
        self.unlabelled[self.labelled] = False
        return np.asarray(self.labelled)

    def state(self, network: GraspNetwork, update: dict[str, Any]) -> dict[str, Any]:
        """Everything a resume needs (graspal.query.state), after the last finished query."""
        return {
            "settings": self.settings,
            "network": network.state_dict(),
            "update": update,
            "labelled": self.labelled,
            "source": self.source.state_dict(self.pool),
            "rng": {"selection": self.selection.bit_generator.state, "motivator": self.generator.get_state(),
                    "update": self.update_generator.get_state()},
            "curve": [row.as_dict() for row in self.curve],
            "motivator": self.motivator.state_dict() if hasattr(self.motivator, "state_dict") else {},
        }

    def restore(self, state: dict[str, Any], network: GraspNetwork) -> dict[str, Any]:
        """Continue from ``state``: the network's weights loaded, the update's state returned for its learner."""
        network.load_state_dict(state["network"])
        self.source.load_state_dict(self.pool, state["source"])
        self.labelled = [int(i) for i in state["labelled"]]
        self.selection.bit_generator.state = state["rng"]["selection"]
        self.generator.set_state(state["rng"]["motivator"])
        self.update_generator.set_state(state["rng"]["update"])
        if hasattr(self.motivator, "load_state_dict"):
            self.motivator.load_state_dict(state["motivator"])
        self.curve = [CurveRow(**row) for row in state["curve"]]
        self.unlabelled = np.ones(len(self.pool), dtype=bool)
        self.unlabelled[self.labelled] = False
        return state["update"]

    def ask(self, network: GraspNetwork) -> int | None:
        """One query up to its answer: U_s and U_e drawn, x* = argmax of the motivator's scores, its label
        revealed and x* moved to L; its pool row, or None for a live trial that ended without a label."""
        config, pool = self.config, self.pool
        start = device_clock(self.device)
        u = np.flatnonzero(self.unlabelled)
        candidates = self.source.candidates(pool, u, self.selection, config.subset_size if self.motivator.subset
                                            else None, len(self.curve))
        u_e = self.selection.choice(u, size=config.evaluation_size, replace=False)
        known = pool.candidates(np.asarray(self.labelled)), pool.y[self.labelled]  # L and its γ
        drawn = device_clock(self.device)
        context = QueryContext(candidates, pool.candidates(u_e), self.rule, config.batch_size, self.generator, *known)
        choice = x_star(self.motivator.scores(network, context), len(candidates), self.name, config.lr)
        chosen = device_clock(self.device)
        notes = self.motivator.notes() if hasattr(self.motivator, "notes") else {}
        index = self.source.answer(pool, candidates, choice, len(self.curve))  # x*'s pool row, its label revealed
        self._pending = (chosen - drawn, (drawn - start) + (device_clock(self.device) - chosen), notes, index)
        if index is None:  # a live trial that ended without a label: the query is spent, L unchanged
            if len(self.curve) > 2 * (config.budget - config.initial_size):
                raise RuntimeError(f"{len(self.curve)} queries for |L| = {len(self.labelled)}: most trials end"
                                   " without a label (UNDEFINED); check the backend's goals and scenes")
            return None
        self.unlabelled = np.append(self.unlabelled, np.zeros(len(pool) - len(self.unlabelled), dtype=bool))
        self.labelled.append(index)
        self.unlabelled[index] = False
        return index

    def record(self, accuracy: float, update_s: float) -> CurveRow:
        """Append the row of the query just asked (query 0: the initial L's) and return it; a query without a
        label keeps the last accuracy and had no update."""
        if not self.curve:
            row = CurveRow(0, len(self.labelled), accuracy, 0.0, 0.0, update_s, None, None)
        else:
            selection_s, robot_s, notes, index = self._pending
            if index is None:
                accuracy, update_s = self.curve[-1].accuracy, 0.0
            row = CurveRow(len(self.curve), len(self.labelled), accuracy, selection_s, robot_s, update_s, index,
                           None if index is None else int(self.pool.y[index]), notes)
        self.curve.append(row)
        return row

    def finished(self) -> None:
        """The curve written beside the state, and the newest row shown."""
        write_curve(self.directory, self.curve)
        if self.on_row is not None:
            self.on_row(self.curve[-1])


def drive(episodes: Sequence[Episode], learner: Learner, restored: Sequence[dict[str, Any]] | None,
          save: Callable[[], None]) -> None:
    """Run ``episodes``, which query in step with ``learner`` (episode e selects with ``learner.networks[e]``), until
    their budget: the initial L trained on (query 0), then ask, update, test, record, query by query. ``restored``:
    their update states from a resume (None: a fresh start); ``save()`` stores their resume state after each
    finished query, before each episode's curve is written. ``update_s`` is the update's time over E, each
    episode's share."""
    config, device = episodes[0].config, episodes[0].device

    def finish() -> None:
        save()
        for episode in episodes:
            episode.finished()

    def step(labelled: list[np.ndarray], steps: int) -> None:
        """``steps`` updates on each L, timed; the test accuracies after them; the state saved."""
        start = device_clock(device)
        learner.update([e.pool for e in episodes], labelled, steps, [e.update_generator for e in episodes])
        share = (device_clock(device) - start) / len(episodes)
        for episode, tested in zip(episodes, learner.score([e.test_pool for e in episodes])):
            episode.record(tested, share)
        finish()

    if restored is None:
        step([e.begin() for e in episodes], config.initial_steps)
    else:
        learner.load_state_dicts(restored)
        for episode in episodes:
            write_curve(episode.directory, episode.curve)
    while not episodes[0].done:
        answers = [e.ask(network) for e, network in zip(episodes, learner.networks)]
        if None in answers:  # a live trial that ended without a label: no update (a live episode runs alone)
            if len(episodes) > 1:
                raise RuntimeError("a query without a label in a batch of episodes: only a live source, which runs "
                                   "alone, leaves one")
            episodes[0].record(float("nan"), 0.0)
            finish()
            continue
        step([np.asarray(e.labelled) for e in episodes], config.steps)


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
    on_start: Callable[[int], None] | None = None,
    source: Source | None = None,
) -> list[CurveRow]:
    """Run (or resume) the episode into ``directory``; return its whole curve.

    ``network`` must be freshly built the same way on every start (its weights are replaced by the
    saved ones on resume) and live on ``device``. ``update`` defaults to :class:`TorchUpdate`
    (config.optimizer, config.lr, config.minibatch), ``score`` to :func:`accuracy` on ``test``.
    ``directory`` receives ``state.pt`` after every finished query and ``curve.csv``; ``on_row``
    sees each newly finished row; ``on_start``, before the first, how many queries are already done (0, or
    those a resume restored). ``source`` gives each query's candidates and answers it: the pool
    (000's protocol, the default) or a live robot. Settings it cannot satisfy fail before any work.
    """
    episode = Episode(network, motivator, train, test, config, seed, directory, device=device, on_row=on_row,
                      source=source)
    if update is None:
        update = TorchUpdate(network, config.optimizer, config.lr, config.minibatch)
    if score is None:
        score = functools.partial(accuracy, batch_size=config.batch_size)
    learner: Learner = Alone(network, update, score)
    state = load_state(episode.directory, episode.settings)
    if on_start is not None:
        on_start(0 if state is None else len(state["curve"]) - 1)
    restored = None if state is None else [episode.restore(state, network)]

    def save() -> None:
        save_state(episode.directory, episode.state(network, learner.state_dict(0)))

    drive([episode], learner, restored, save)
    return episode.curve
