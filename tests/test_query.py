"""The pool-based query loop of 000 §IV-D on a small synthetic pool, with TinyNetwork.

Run as a script (``python tests/test_query.py DIR``) it is the episode the SIGKILL test kills.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from episode_process import kill_after, launch
from test_motivators import TinyNetwork

from graspal.app import schema
from graspal.backends.pybullet.backend import PybulletBackend
from graspal.control.programs import Grasp
from graspal.core.artifacts import CURVE_COLUMNS, CurveRow, read_curve
from graspal.core.errors import ConfigError
from graspal.core.pool import Candidates, Pool
from graspal.core.samples import Samples
from graspal.motivators.base import QueryContext
from graspal.motivators.entropy import InputNoise, MaxEntropy, MCDropout
from graspal.motivators.expected_error import ExpectedError, Hybrid
from graspal.motivators.random import Random
from graspal.networks.conv import ConvNet
from graspal.query.config import QueryConfig
from graspal.query.loop import run_episode
from graspal.query.sources import LiveSource, PoolSource
from graspal.query.update import TorchUpdate

SMALL = QueryConfig(budget=16, subset_size=8, evaluation_size=6, batch_size=4, lr=0.05, initial_steps=5, steps=2,
                    minibatch=8)


def synthetic(n: int, seed: int) -> Samples:
    """γ = 1 where g_0 + mean depth > 1 (learnable by TinyNetwork); a few depth pixels missing."""
    rng = np.random.default_rng(seed)
    z = rng.uniform(0.5, 1.5, (n, 4, 5)).astype(np.float32)
    z[rng.random(z.shape) < 0.05] = np.nan
    g = rng.normal(0, 0.5, (n, 7)).astype(np.float32)
    s = rng.normal(0, 0.3, (n, 1)).astype(np.float32)
    y = (g[:, 0] + np.nanmean(z, axis=(1, 2)) > 1.0).astype(np.int64)
    return Samples(z=z, g=g, s=s, y=y, trial=np.arange(n), target=np.array(["box"] * n), t=np.zeros(n, np.float32))


TRAIN, TEST = synthetic(60, 1), synthetic(30, 2)


class Probe:
    """A real (if simple-minded) motivator: picks the lowest pool row, and keeps what it was shown."""

    def __init__(self, subset: bool) -> None:
        self.subset = subset
        self.seen: list[tuple[list[int], list[int]]] = []

    def scores(self, network: TinyNetwork, context: QueryContext) -> torch.Tensor:
        self.seen.append((context.candidates.index.tolist(), context.evaluation.index.tolist()))
        return -context.candidates.index.float()


def motivators() -> dict:
    return {
        "random": (Random(Random.Config()), 0.0),
        "me": (MaxEntropy(MaxEntropy.Config()), 0.0),
        "medo": (MCDropout(MCDropout.Config(passes=4)), 0.3),
        "mein": (InputNoise(InputNoise.Config(samples=4)), 0.0),
        "ee": (ExpectedError(ExpectedError.Config()), 0.0),
        "hybrid": (Hybrid(Hybrid.Config()), 0.0),
    }


def saved_labelled(directory: Path) -> list[int]:
    return [int(i) for i in torch.load(directory / "state.pt", weights_only=True)["labelled"]]


def np_accuracy(net: TinyNetwork, test: Samples) -> float:
    W, b = net.linear.weight.detach().numpy(), net.linear.bias.detach().numpy()
    u = np.concatenate([np.nan_to_num(test.z).mean(axis=(1, 2))[:, None], test.g, test.s], axis=1)
    return float(((u @ W.T + b).argmax(axis=1) == test.y).mean())


@pytest.mark.parametrize("name", list(motivators()))
def test_episode_runs_to_the_budget(name: str, tmp_path: Path) -> None:
    motivator, dropout = motivators()[name]
    net = TinyNetwork(dropout=dropout)
    rows = run_episode(net, motivator, TRAIN, TEST, SMALL, seed=3, directory=tmp_path)
    assert [r.query for r in rows] == list(range(7)) and [r.labelled for r in rows] == list(range(10, 17))
    labelled = saved_labelled(tmp_path)
    initial, queried = labelled[:10], [r.index for r in rows[1:]]
    assert sorted(TRAIN.y[initial].tolist()) == [0] * 5 + [1] * 5  # 5 with γ = 0, 5 with γ = 1
    assert labelled[10:] == queried and len(set(labelled)) == 16  # each sample labelled once
    assert [r.label for r in rows[1:]] == TRAIN.y[queried].tolist()  # the recorded label is revealed
    assert rows[0].index is None and rows[0].selection_s == rows[0].robot_s == 0.0
    assert all(r.selection_s > 0 and r.robot_s > 0 and r.update_s > 0 for r in rows[1:])
    assert rows[-1].accuracy == pytest.approx(np_accuracy(net, TEST), abs=1e-9)
    assert read_curve(tmp_path) == rows
    assert (tmp_path / "curve.csv").read_text().splitlines()[0] == ",".join(CURVE_COLUMNS)


def test_candidates_are_fresh_subsets_of_u(tmp_path: Path) -> None:
    probe = Probe(subset=True)
    rows = run_episode(TinyNetwork(), probe, TRAIN, TEST, SMALL, seed=4, directory=tmp_path)
    labelled = saved_labelled(tmp_path)
    assert len(probe.seen) == 6
    for q, (u_s, u_e) in enumerate(probe.seen):
        u = set(range(60)) - set(labelled[: 10 + q])
        assert len(u_s) == len(set(u_s)) == 8 and set(u_s) <= u
        assert len(u_e) == len(set(u_e)) == 6 and set(u_e) <= u
        assert rows[q + 1].index == min(u_s)  # argmax of −row: the lowest candidate
    assert len({tuple(sorted(u_s)) for u_s, _ in probe.seen}) == 6


def test_a_motivator_without_subset_sees_all_of_u(tmp_path: Path) -> None:
    probe = Probe(subset=False)
    config = dataclasses.replace(SMALL, subset_size=1000)  # |U_s| is not used: no check against |U|
    rows = run_episode(TinyNetwork(), probe, TRAIN, TEST, config, seed=5, directory=tmp_path)
    initial = saved_labelled(tmp_path)[:10]
    rest = [i for i in range(60) if i not in initial]
    assert [r.index for r in rows[1:]] == rest[:6]
    assert probe.seen[0][0] == rest and probe.seen[5][0] == rest[5:]


def test_the_same_seed_gives_the_same_episode(tmp_path: Path) -> None:
    def run(seed: int, where: str) -> list[CurveRow]:
        motivator, dropout = motivators()["medo"]
        return run_episode(TinyNetwork(dropout=dropout), motivator, TRAIN, TEST, SMALL, seed, tmp_path / where)

    def strip(rows: list[CurveRow]) -> list[tuple]:
        return [(r.query, r.labelled, r.accuracy, r.index, r.label) for r in rows]

    assert strip(run(7, "a")) == strip(run(7, "b"))
    assert strip(run(8, "c")) != strip(run(7, "a"))


def test_a_finished_episode_is_returned_not_rerun(tmp_path: Path) -> None:
    motivator, _ = motivators()["me"]
    rows = run_episode(TinyNetwork(), motivator, TRAIN, TEST, SMALL, 3, tmp_path)
    stamp = (tmp_path / "state.pt").stat().st_mtime_ns
    assert run_episode(TinyNetwork(seed=9), motivator, TRAIN, TEST, SMALL, 3, tmp_path) == rows
    assert (tmp_path / "state.pt").stat().st_mtime_ns == stamp


def test_a_directory_of_other_settings_is_refused(tmp_path: Path) -> None:
    motivator, _ = motivators()["me"]
    run_episode(TinyNetwork(), motivator, TRAIN, TEST, dataclasses.replace(SMALL, budget=11), 3, tmp_path)
    with pytest.raises(ConfigError, match="seed: 3 -> 4"):
        run_episode(TinyNetwork(), motivator, TRAIN, TEST, SMALL, 4, tmp_path)


@pytest.mark.parametrize("change, motivator, key", [
    ({"subset_size": 46}, "me", "query.subset_size"),  # |U| = 60 − 16 + 1 = 45 at the last query
    ({"evaluation_size": 46}, "random", "query.evaluation_size"),
    ({"budget": 61}, "me", "query.budget"),
    ({"initial_positive": 35, "budget": 40}, "me", "query.initial_positive"),
    ({"initial_negative": 35, "budget": 40}, "me", "query.initial_negative"),
    ({}, "medo-without-dropout", "network.has_dropout"),
])
def test_impossible_settings_fail_before_any_work(change: dict, motivator: str, key: str, tmp_path: Path) -> None:
    positives = int(TRAIN.y.sum())
    assert max(positives, len(TRAIN) - positives) < 35  # so 35 is too many of either
    chosen = MCDropout(MCDropout.Config()) if motivator.startswith("medo") else motivators()[motivator][0]
    net = TinyNetwork()
    before = {k: v.clone() for k, v in net.state_dict().items()}
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        run_episode(net, chosen, TRAIN, TEST, dataclasses.replace(SMALL, **change), 3, tmp_path)
    assert list(tmp_path.iterdir()) == []
    assert all(torch.equal(before[k], v) for k, v in net.state_dict().items())


def test_a_subset_larger_than_u_is_fine_for_random(tmp_path: Path) -> None:
    config = dataclasses.replace(SMALL, subset_size=46)
    assert len(run_episode(TinyNetwork(), Random(Random.Config()), TRAIN, TEST, config, 3, tmp_path)) == 7


@pytest.mark.parametrize("node, key", [
    ({"budget": 9}, "query.budget"),
    ({"initial_positive": 0}, "query.initial_positive"),
    ({"subset_size": 0}, "query.subset_size"),
    ({"optimizer": "sgd"}, "query.optimizer"),
    ({"lr": 0.0}, "query.lr"),
    ({"steps": -1}, "query.steps"),
])
def test_bad_query_options_name_their_key(node: dict, key: str) -> None:
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        schema.to_schema(QueryConfig, node, "query")


def test_the_papers_defaults() -> None:
    c = QueryConfig()
    assert (c.budget, c.initial_positive, c.initial_negative, c.subset_size, c.evaluation_size, c.batch_size,
            c.optimizer, c.lr, c.lookahead_steps) == (1000, 5, 5, 200, 64, 128, "adam", 1e-4, 1)


def test_a_live_episodes_state_holds_what_resuming_needs_and_no_more(tmp_path: Path) -> None:
    """Real pybullet trials answer the queries; state.pt must not hold the pool's whole storage (DESIGN §12)."""
    config = QueryConfig(budget=6, initial_positive=2, initial_negative=2, subset_size=8, evaluation_size=4,
                         batch_size=8, initial_steps=2, steps=1, minibatch=8)
    net = ConvNet(ConvNet.Config(conv_layers=3))
    # stand-ins for 200 collected samples (15 MB of depth) and 20 novel-object ones, at the camera's 120×160
    pool, test = (dataclasses.replace(synthetic(n, seed), z=np.random.default_rng(seed).uniform(
        0.5, 2.5, (n, *net.input_size)).astype(np.float32)) for n, seed in ((200, 6), (20, 7)))
    backend = PybulletBackend(PybulletBackend.Config())
    backend.start(0)
    try:
        with LiveSource(backend, Grasp(Grasp.Config()), 3, config.subset_size, tmp_path / "trials.mcap", "{}") as live:
            update = TorchUpdate(net, config.optimizer, config.lr, config.minibatch)
            rows = run_episode(net, MaxEntropy(MaxEntropy.Config()), pool, test, config, 3, tmp_path,
                               update=update, source=live)
    finally:
        backend.stop()
    assert all(r.robot_s > r.selection_s for r in rows[1:])  # a scene, its rendering and a trial per query
    state = torch.load(tmp_path / "state.pt", weights_only=True)
    added = len(state["source"]["y"])
    assert added == sum(r.index is not None for r in rows[1:]) >= 1
    weights = sum(t.numel() * t.element_size() for t in net.state_dict().values())
    moments = sum(t.numel() * t.element_size() for s in update.state_dict()["state"].values() for t in s.values())
    labelled = sum(t.numel() * t.element_size() for t in state["source"].values()) + 8 * len(state["labelled"])
    assert (tmp_path / "state.pt").stat().st_size <= 2 * (weights + moments + labelled)
    resumed = Pool.of(pool)
    LiveSource(backend, Grasp(Grasp.Config()), 3, config.subset_size, tmp_path / "x.mcap", "{}").load_state_dict(
        resumed, state["source"])
    assert len(resumed) == 200 + added
    assert resumed.y[200:].tolist() == [r.label for r in rows[1:] if r.index is not None]


# --- SIGKILL and resume -----------------------------------------------------------------------

KILL_CONFIG = dataclasses.replace(SMALL, budget=34, initial_steps=20, steps=3)


def episode(directory: Path) -> list[CurveRow]:
    """The episode the subprocesses run: MEDO on a dropout network (every RNG stream in play)."""
    motivator = MCDropout(MCDropout.Config(passes=60))

    def report(row: CurveRow) -> None:
        print(f"row {row.query}", flush=True)

    return run_episode(TinyNetwork(dropout=0.3, seed=1), motivator, TRAIN, TEST, KILL_CONFIG, 11, directory,
                       on_row=report)




def test_sigkill_mid_episode_then_resume_gives_the_uninterrupted_episode(tmp_path: Path) -> None:
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    kill_after(__file__, killed, 3)
    first = read_curve(killed)
    assert 4 <= len(first) < 20
    kill_after(__file__, killed, len(first) + 5)  # resumed, then killed again
    finish, uninterrupted = launch(__file__, killed), launch(__file__, whole)
    assert finish.wait(timeout=120) == 0 and uninterrupted.wait(timeout=120) == 0

    def strip(rows: list[CurveRow]) -> list[tuple]:
        return [(r.query, r.labelled, r.accuracy, r.index, r.label) for r in rows]

    resumed, reference = read_curve(killed), read_curve(whole)
    assert len(reference) == 25 and strip(resumed) == strip(reference)
    a, b = (torch.load(d / "state.pt", weights_only=True) for d in (killed, whole))
    assert a["labelled"] == b["labelled"] and len(set(a["labelled"])) == 34
    assert all(torch.equal(a["network"][k], b["network"][k]) for k in b["network"])


if __name__ == "__main__":
    episode(Path(sys.argv[1]))


class Unanswered(PoolSource):
    """The pool, except that query 2's trial gives no label, as a live trial whose controller ends UNDEFINED."""

    def answer(self, pool: Pool, candidates: Candidates, choice: int, query: int) -> int | None:
        return None if query == 2 else super().answer(pool, candidates, choice, query)


def test_a_query_without_a_label_is_spent_with_l_and_the_network_as_they_were(tmp_path: Path) -> None:
    seen: list[CurveRow] = []
    rows = run_episode(TinyNetwork(), Random(Random.Config()), TRAIN, TEST, SMALL, 3, tmp_path, on_row=seen.append,
                       source=Unanswered())
    spent = rows[2]
    assert [r.labelled for r in rows] == [10, 11, 11, 12, 13, 14, 15, 16]  # one query more for the same budget
    assert spent.index is None and spent.label is None and spent.update_s == 0.0 and spent.selection_s > 0
    assert spent.accuracy == rows[1].accuracy  # no update: the accuracy of the network as it was
    assert seen == rows and read_curve(tmp_path) == rows  # each row shown once, and written
    assert saved_labelled(tmp_path)[10:] == [r.index for r in rows[1:] if r.index is not None]


def test_on_start_says_how_many_queries_are_done_before_the_first_new_one(tmp_path: Path) -> None:
    motivator, _ = motivators()["me"]

    class Interrupted(Exception):
        pass

    def interrupt(row: CurveRow) -> None:
        if row.query == 3:
            raise Interrupted

    starts: list[int] = []
    with pytest.raises(Interrupted):
        run_episode(TinyNetwork(), motivator, TRAIN, TEST, SMALL, 3, tmp_path, on_row=interrupt, on_start=starts.append)
    done = len(read_curve(tmp_path)) - 1
    rows = run_episode(TinyNetwork(), motivator, TRAIN, TEST, SMALL, 3, tmp_path, on_start=starts.append)
    run_episode(TinyNetwork(), motivator, TRAIN, TEST, SMALL, 3, tmp_path, on_start=starts.append)  # finished
    assert done >= 2 and starts == [0, done, len(rows) - 1]
