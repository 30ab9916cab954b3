"""ALBL (motivator=albl): EXP4.P's floors, an unbiased IW-ACC, no pay for the own sample, a reward that
weighs time as ALC(Q_t) does, and episodes that resume and report.

Run as a script (``python tests/test_albl.py DIR``) it is the episode the SIGKILL test kills.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch
from conftest import SMALL_QUERY, compose_run, run_graspal
from episode_process import kill_after, launch
from test_motivators import TinyNetwork
from test_query import SMALL, TEST, TRAIN, synthetic
from torch import nn

from graspal.app import schema
from graspal.core.artifacts import CURVE_COLUMNS as COLUMNS
from graspal.core.artifacts import CurveRow, read_curve
from graspal.core.errors import ConfigError
from graspal.core.pool import Pool
from graspal.motivators.albl import ActiveLearningByLearning, Rewards, iw_accuracy
from graspal.motivators.bandit import Exp4
from graspal.motivators.base import QueryContext, UpdateRule
from graspal.motivators.config import ALBLConfig, ImplementedConfig
from graspal.motivators.entropy import MaxEntropy
from graspal.motivators.random import Random
from graspal.query.loop import run_episode

ME = {"_target_": "graspal.motivators.entropy.MaxEntropy"}
RANDOM = {"_target_": "graspal.motivators.random.Random"}
EPISODE = dataclasses.replace(SMALL, budget=34, initial_steps=20, steps=3)


def albl(**options) -> ActiveLearningByLearning:
    """ALBL built from its node as the query stage builds it: its arms built from theirs."""
    return schema.build({"_target_": "graspal.motivators.albl.ActiveLearningByLearning", **options}, "motivator")


def arms(directory: Path) -> list[str]:
    return [r.notes.get("arm", "") for r in read_curve(directory)]


def timeless(state: dict) -> dict:
    """A motivator's state without the arms' wall times (two runs of one seed differ in those alone at t = ∞)."""
    rewards = state["rewards"]
    return {**state, "costs": None, "rewards": {**rewards, "rounds": [{**r, "costs": None} for r in rewards["rounds"]]}}


def same(a: Any, b: Any) -> bool:
    """Equal plain data, tensors compared by value (a motivator's state holds f_{τ−1}'s weights)."""
    if isinstance(a, torch.Tensor) or isinstance(b, torch.Tensor):
        return isinstance(a, torch.Tensor) and isinstance(b, torch.Tensor) and torch.equal(a, b)
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b


# --- the bandit: EXP4.P's query distribution and its floors ----------------------------------

def test_probabilities_query_distribution_and_update_against_a_hand_computation() -> None:
    bandit = Exp4(3, p_min=0.2)
    assert bandit.probabilities() == pytest.approx([1 / 3] * 3, abs=1e-15)  # V = 0: uniform
    bandit.update([0.3, -0.1, 0.0], p=[0.5, 0.3, 0.2])
    assert bandit.gains == pytest.approx([0.3, -0.1, 0.0]) and bandit.variance == pytest.approx(0.5 * 0.09 + 0.3 * 0.01)
    eta = 0.5 * math.sqrt(math.log(3) / bandit.variance)
    w = [math.exp(eta * g) for g in (0.3, -0.1, 0.0)]
    p = [0.8 * wk / sum(w) + 0.2 / 3 for wk in w]  # (1 − p_min)·π_j + p_min/N
    assert bandit.probabilities() == pytest.approx(p, abs=1e-12)
    # arms 0 and 1 both advise x; arm 2 is uniform over |U_s| = 10
    assert bandit.queried([1.0, 1.0, 0.1], 10) == pytest.approx(0.8 * (p[0] + p[1] + p[2] / 10) + 0.2 / 10, abs=1e-12)
    assert bandit.queried([0.0, 0.0, 0.1], 10) == pytest.approx(0.8 * p[2] / 10 + 0.02, abs=1e-12)


def test_every_candidate_and_every_arm_stay_above_their_floors() -> None:
    bandit = Exp4(4, p_min=0.1)
    rng = np.random.default_rng(0)
    for _ in range(200):  # rewards of both signs and scales up to 1, one arm favoured by 2
        p = bandit.probabilities()
        assert sum(p) == pytest.approx(1.0, abs=1e-12) and min(p) >= 0.1 / 4 - 1e-15
        picks = rng.integers(0, 7, size=3).tolist()  # three argmax arms and a uniform one over |U_s| = 7
        q = [bandit.queried([float(pick == x) for pick in picks] + [1 / 7], 7) for x in range(7)]
        assert sum(q) == pytest.approx(1.0, abs=1e-12) and min(q) >= 0.1 / 7 - 1e-15
        bandit.update(rng.normal(0, 10.0 ** rng.integers(-3, 1), 4) + [2.0, 0, 0, 0], p)
    assert bandit.probabilities()[0] == pytest.approx(0.9 + 0.1 / 4, abs=1e-3)  # the favoured arm; the rest: floor


# --- the estimate: IW-ACC, unbiased with every arm's advice ----------------------------------

def monte_carlo_iw_acc(bandit: Exp4, picks: list[int], uniform: list[bool], right: np.ndarray, runs: int,
                       drawn_only: bool = False) -> tuple[float, float]:
    """Mean and standard error of eq. (3)'s estimate of the accuracy mean(right) over ``runs`` queries."""
    generator = torch.Generator().manual_seed(1)
    n = len(right)
    estimates = []
    for _ in range(runs):
        k = bandit.draw(generator)
        advice = [int(torch.randint(n, (1,), generator=generator)) if u else x for x, u in zip(picks, uniform)]
        if drawn_only:
            advice = [x if j == k else None for j, x in enumerate(advice)]
        x, hits = bandit.choose(k, advice, uniform, n, generator)
        estimates.append(iw_accuracy(bool(right[x]), bandit.queried(hits, n), n))
    return float(np.mean(estimates)), float(np.std(estimates) / math.sqrt(runs))


@pytest.mark.parametrize("gains, p_min", [
    ([0.0, 0.0, 0.0, 0.0], 0.1),  # every arm at 1/N
    ([3.0, 3.0, 0.0, 0.0], 0.1),  # the two arms that agree on x* hold most of q
    ([0.0, 0.0, 3.0, 0.0], 0.1),  # the arm whose x* the classifier gets wrong
    ([0.0, 0.0, 0.0, 3.0], 0.1),  # the uniform arm (Random)
    ([3.0, -3.0, 1.0, 0.0], 0.5),  # a wide floor
])
def test_the_iw_acc_estimate_is_unbiased_for_every_arm_mix(gains: list[float], p_min: float) -> None:
    right = np.array([1, 1, 0, 1, 0, 0, 1, 1, 0, 1, 1, 0], dtype=bool)  # a classifier's accuracy over U_s: 7/12
    bandit = Exp4(4, p_min)
    bandit.load_state_dict({"gains": gains, "variance": 1.0})
    mean, se = monte_carlo_iw_acc(bandit, [0, 0, 2, 0], [False, False, False, True], right, runs=6000)
    assert abs(mean - 7 / 12) <= 2 * se, (mean, se)


def test_only_the_drawn_arm_overweights_what_the_arms_agree_on() -> None:
    """advice=drawn, measured against advice=all: where two arms agree, W is twice what it should be."""
    right = np.array([1, 1, 0, 1, 0, 0, 1, 1, 0, 1, 1, 0], dtype=bool)
    bandit = Exp4(4, 0.1)
    bandit.load_state_dict({"gains": [3.0, 3.0, 0.0, 0.0], "variance": 1.0})
    mean, se = monte_carlo_iw_acc(bandit, [0, 0, 2, 0], [False, False, False, True], right, 6000, drawn_only=True)
    assert mean - 7 / 12 > 5 * se, (mean, se)


class Memory(nn.Module):
    """A 'network' that predicts γ = 1 exactly for the samples taught γ = 1 (its id in g[:, 1]): it learns each
    sample it is taught and nothing about any other."""

    input_size = (4, 5)
    has_dropout = False

    def __init__(self, samples: int) -> None:
        super().__init__()
        self.register_buffer("taught", torch.zeros(samples, dtype=torch.long))
        self.scale = nn.Parameter(torch.ones(()))  # a parameter, as every network has (its device is theirs)

    def forward(self, z: torch.Tensor, g: torch.Tensor, s: torch.Tensor,
                generator: torch.Generator | None = None) -> torch.Tensor:
        one = self.taught[g[:, 1].long()].float()
        return torch.stack([1 - one, one], dim=1) * self.scale

    def signature(self) -> dict:
        return {"name": "memory"}


class Teach:
    """The update: Memory learns the γ of every sample of L."""

    def __call__(self, network: Memory, pool: Pool, labelled: np.ndarray, steps: int,
                 generator: torch.Generator) -> None:
        rows = torch.as_tensor(labelled)
        network.taught[pool.g[rows, 1].long()] = pool.y[rows]

    def state_dict(self) -> dict:
        return {}

    def load_state_dict(self, state: dict) -> None:
        pass


class Teacher:
    """An arm that always picks a candidate with γ = 1: Memory had it wrong, and gets it right once taught."""

    subset = True

    def __init__(self, labels: np.ndarray) -> None:
        self.labels = torch.as_tensor(labels)

    def scores(self, network: Memory, context: QueryContext) -> torch.Tensor:
        return self.labels[context.candidates.index].float()


def test_an_arm_is_not_paid_for_the_sample_it_has_just_taught(tmp_path: Path) -> None:
    train, test = synthetic(60, 1), synthetic(30, 2)
    train.g[:, 1], test.g[:, 1] = np.arange(60), np.arange(60, 90)  # each sample's id, for Memory
    config = ALBLConfig(arms={"teacher": {"_target_": "tests.Teacher"}, "random": RANDOM}, query_time=1.0)
    motivator = ActiveLearningByLearning(config, {"teacher": Teacher(train.y), "random": Random(ImplementedConfig())})
    network = Memory(90)
    rows = run_episode(network, motivator, train, test, EPISODE, seed=3, directory=tmp_path, update=Teach())
    taught = [r for r in rows[1:] if r.notes["arm"] == "teacher"]
    assert len(taught) >= 5 and all(r.label == 1 for r in taught)  # wrong before its update, right after
    assert all(int(network.taught[r.index]) == 1 for r in taught)
    state = motivator.rewards.state_dict()  # 24 queries, all paid but the last two, none gained anything
    assert state["bandit"] == {"gains": [0.0, 0.0], "variance": 0.0} and state["gained"] == 0.0
    assert state["spent"] == pytest.approx(22 * 1.0, rel=0.01)


def test_three_rewards_of_a_real_episode_against_a_hand_computation() -> None:
    """The reward of query τ is paid at query τ + 2, on x_{τ+1}, by f_τ against f_{τ−1} (eqs. 3–6)."""
    t, p_min = 2.0, 0.2
    motivator = albl(arms={"me": ME, "random": RANDOM}, query_time=t, p_min=p_min)
    net, pool = TinyNetwork(), Pool.of(TRAIN)
    generator = torch.Generator().manual_seed(5)
    labelled, unlabelled = list(range(10)), list(range(10, 30))
    log = []

    def query(predicted: int) -> None:
        """Make the network predict ``predicted`` everywhere, let ALBL choose x*, answer it."""
        with torch.no_grad():
            net.linear.bias.copy_(torch.tensor([1.0, 0.0] if predicted == 0 else [0.0, 1.0]) * 100)
        context = QueryContext(pool.candidates(np.array(unlabelled[:8])), pool.candidates(np.array(unlabelled[8:12])),
                               UpdateRule("adam", 1e-3, 1), 4, generator, pool.candidates(np.array(labelled)),
                               pool.y[labelled])
        me_pick = int(torch.argmax(MaxEntropy(ImplementedConfig()).scores(net, context)))
        choice = int(torch.argmax(motivator.scores(net, context)))
        x = unlabelled.pop(choice)
        labelled.append(x)
        log.append({"y": int(TRAIN.y[x]), "predicted": predicted, "round": motivator.rewards.rounds[-1],
                    "hits": [float(me_pick == choice), 1 / 8]})

    for predicted in (0, 1, 0, 1, 0):
        query(predicted)
    gains, variance, gained, spent, rates = [0.0, 0.0], 0.0, 0.0, 0.0, []
    for tau in (0, 1, 2):  # paid at queries 3, 4, 5
        old, new = log[tau], log[tau + 1]
        assert old["round"].hits == old["hits"]
        assert old["round"].q == pytest.approx((1 - p_min) * np.dot(old["round"].p, old["hits"]) + p_min / 8)
        q_new = new["round"].q
        gain = ((new["predicted"] == new["y"]) - (old["predicted"] == new["y"])) / (8 * q_new)  # f_τ vs f_{τ−1}
        assert gain != 0
        rate = max(0.0, gained) / spent if spent else 0.0
        rates.append(rate)
        p, costs = old["round"].p, old["round"].costs
        reward = [h * gain / old["round"].q - rate * c for h, c in zip(old["hits"], costs)]
        gains = [g + r for g, r in zip(gains, reward)]
        variance += sum(pj * r * r for pj, r in zip(p, reward))
        gained, spent = gained + gain, spent + t + (1 - p_min) * sum(pj * c for pj, c in zip(p, costs))
    state = motivator.rewards.state_dict()
    assert state["bandit"]["gains"] == pytest.approx(gains, rel=1e-12)
    assert state["bandit"]["variance"] == pytest.approx(variance, rel=1e-12)
    assert (state["gained"], state["spent"]) == pytest.approx((gained, spent), rel=1e-12) and spent > 3 * t
    assert rates[0] == 0 and max(rates) > 0  # λ̂ of eq. (6): none before the first gain, then the cost counts
    assert all(entry["round"].costs[0] > 0 for entry in log)  # ME is timed every query


# --- the reward: time as ALC(Q_t) weighs it, on a synthetic bandit ----------------------------

def synthetic_bandit(gains: list[float], costs: list[float], t: float, rounds: int, seed: int,
                     sd: float = 0.01, candidates: int = 20) -> list[float]:
    """The arms' p_j after ``rounds`` queries, each arm picking a distinct candidate of |U_s| = 20 per query.

    A query of arm j's pick gains N(gains[j], sd²) in accuracy, a floor pick no arm advised N(0, sd²), and
    each arm's CT is costs[j] seconds: the gain is observed directly here, in place of eq. (4)'s estimate
    on x_{τ+1} (whose unbiasedness is tested above), and goes through ALBL's reward and bandit as it is.
    """
    rewards = Rewards(len(gains), p_min=0.1, query_time=t)
    rng, generator = np.random.default_rng(seed), torch.Generator().manual_seed(seed)
    for _ in range(rounds):
        picks = rng.choice(candidates, size=len(gains), replace=False).tolist()
        x, hits = rewards.bandit.choose(rewards.bandit.draw(generator), picks, [False] * len(gains), candidates,
                                        generator)
        mean = gains[picks.index(x)] if x in picks else 0.0
        rewards.pay(rewards.round(hits, candidates, costs, 0), float(rng.normal(mean, sd)))
    return rewards.bandit.probabilities()


def shares(gains: list[float], costs: list[float], t: float, rounds: int) -> np.ndarray:
    """p_j after ``rounds`` queries, mean over 20 episodes."""
    return np.mean([synthetic_bandit(gains, costs, t, rounds, seed) for seed in range(20)], axis=0)


def test_the_cheaper_of_two_equally_informative_arms_wins_at_q1_not_at_q30() -> None:
    """One arm 30× costlier (3 s against 0.1 s, as EE against ME on the quick preset): at t = 1 s a query of it
    takes 4 s against 1.1 s, at t = 30 s 33 s against 30.1 s."""
    fast, slow = shares([0.02, 0.02], [0.1, 3.0], 1.0, 100)
    assert fast >= 0.8, (fast, slow)
    assert min(shares([0.02, 0.02], [0.1, 3.0], 30.0, 100)) >= 0.3


def test_a_worthless_arm_falls_to_its_floor() -> None:
    """An arm whose picks teach nothing (random labels: as many predictions fixed as broken) gets no more
    than its floor p_min/N = 0.033, to within a tenth, after 300 queries."""
    worthless = shares([0.02, 0.02, 0.0], [0.1, 0.1, 0.1], math.inf, 300)[2]
    assert worthless <= 1.1 * 0.1 / 3, worthless


def test_the_time_of_a_costly_arm_is_charged_whatever_its_gain() -> None:
    """Eq. (5): the same loss costs the costlier arm more (a factor t/(t + c) would have shrunk it)."""
    rewards = Rewards(2, p_min=0.1, query_time=1.0)
    rewards.gained, rewards.spent = 0.05, 10.0  # λ̂ = 0.005 accuracy per second
    rewards.pay(rewards.round([1.0, 1.0], 10, [0.1, 3.0], 0), gain=-0.02)  # both arms advised the lost query
    cheap, costly = rewards.bandit.gains
    assert costly < cheap < 0 and cheap - costly == pytest.approx(0.005 * 2.9)


# --- real episodes ----------------------------------------------------------------------------

def test_the_arm_column_lands_in_curve_csv_and_only_for_albl(tmp_path: Path) -> None:
    motivator = albl(query_time=30.0)
    rows = run_episode(TinyNetwork(dropout=0.3), motivator, TRAIN, TEST, SMALL, seed=3, directory=tmp_path / "albl")
    header, *lines = (tmp_path / "albl" / "curve.csv").read_text().splitlines()
    assert header.split(",") == [*COLUMNS, "arm"]
    assert lines[0].endswith(",") and all(line.split(",")[-1] in [*motivator.names, "floor"] for line in lines[1:])
    assert read_curve(tmp_path / "albl") == rows
    assert [r.notes for r in rows] == [{}] + [{"arm": a} for a in arms(tmp_path / "albl")[1:]]
    p = motivator.rewards.bandit.probabilities()
    assert sum(p) == pytest.approx(1.0, abs=1e-12) and min(p) >= 0.1 / 5
    other = schema.build({"_target_": "graspal.motivators.entropy.MaxEntropy"}, "motivator")
    run_episode(TinyNetwork(), other, TRAIN, TEST, SMALL, seed=3, directory=tmp_path / "me")
    assert (tmp_path / "me" / "curve.csv").read_text().splitlines()[0].split(",") == list(COLUMNS)


@pytest.mark.parametrize("advice", ["all", "drawn"])
def test_the_arms_ct_is_in_albls_ct_and_in_the_state(advice: str, tmp_path: Path) -> None:
    motivator = albl(query_time=1.0, advice=advice)
    rows = run_episode(TinyNetwork(dropout=0.3), motivator, TRAIN, TEST, SMALL, seed=3, directory=tmp_path)
    saved = torch.load(tmp_path / "state.pt", weights_only=True)["motivator"]
    assert same(saved, motivator.state_dict())
    costs = dict(zip(motivator.names, saved["costs"]))
    if advice == "all":  # every arm ran for the last query: all of their CT is ALBL's
        assert all(c > 0 for c in costs.values()) and sum(costs.values()) <= rows[-1].selection_s
    else:  # an arm runs only when drawn: those never drawn have no CT yet
        assert {n for n, c in costs.items() if c > 0} == set(arms(tmp_path)[1:]) - {"floor"}


def test_no_test_set_label_reaches_the_reward(tmp_path: Path) -> None:
    flipped = dataclasses.replace(TEST, y=1 - TEST.y)
    runs = {}
    for name, test in (("test", TEST), ("flipped", flipped)):
        motivator = albl()
        rows = run_episode(TinyNetwork(dropout=0.3), motivator, TRAIN, test, EPISODE, seed=7, directory=tmp_path / name)
        runs[name] = (rows, motivator.state_dict())
    (a, state_a), (b, state_b) = runs["test"], runs["flipped"]
    assert [r.accuracy for r in a] == pytest.approx([1 - r.accuracy for r in b], abs=1e-12)  # the test set differs
    assert [r.notes for r in a] == [r.notes for r in b] and [r.index for r in a] == [r.index for r in b]
    assert same(timeless(state_a), timeless(state_b)) and len({r.notes.get("arm") for r in a[1:]}) > 1
    assert state_a["rewards"]["bandit"]["variance"] > 0  # the rewards were not all 0


@pytest.mark.parametrize("options, key", [
    ({"p_min": 0.0}, "motivator.p_min"),
    ({"p_min": 1.5}, "motivator.p_min"),
    ({"query_time": -1.0}, "motivator.query_time"),
    ({"query_time": 0.0}, "motivator.query_time"),
    ({"advice": "some"}, "motivator.advice"),
    ({"arms": {"me": ME}}, "motivator.arms"),
    ({"arms": {"Me-2": ME, "random": RANDOM}}, "motivator.arms"),
    ({"arms": {"floor": ME, "random": RANDOM}}, "motivator.arms"),
    ({"arms": {"me": {"_target_": "graspal.motivators.nope.Nope"}, "random": RANDOM}}, "motivator.arms.me._target_"),
    ({"arms": {"me": {**ME, "passes": 3}, "random": RANDOM}}, "motivator.arms.me.passes"),
])
def test_bad_options_name_their_key(options: dict, key: str) -> None:
    node = {"_target_": "graspal.motivators.albl.ActiveLearningByLearning", **options}
    with pytest.raises(ConfigError) as err:
        schema.check(node, "motivator")
    assert str(err.value).startswith(key) and "\n" not in str(err.value)


def test_an_arm_that_needs_dropout_refuses_a_network_without_it_before_any_work(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="network.has_dropout"):
        run_episode(TinyNetwork(), albl(), TRAIN, TEST, SMALL, seed=3, directory=tmp_path)
    assert not any(tmp_path.iterdir())


# --- SIGKILL and resume -----------------------------------------------------------------------

def episode(directory: Path) -> list[CurveRow]:
    """The episode the subprocesses run: ALBL over its five default arms, for Q_A (t = ∞: no wall time in
    its rewards, so two runs of one seed agree exactly)."""

    def report(row: CurveRow) -> None:
        print(f"row {row.query}", flush=True)

    return run_episode(TinyNetwork(dropout=0.3, seed=1), albl(), TRAIN, TEST, EPISODE, 11, directory, on_row=report)


def test_sigkill_mid_episode_then_resume_gives_the_uninterrupted_episode(tmp_path: Path) -> None:
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    kill_after(__file__, killed, 3)
    first = read_curve(killed)
    assert 4 <= len(first) < 20
    kill_after(__file__, killed, len(first) + 5)
    finish, uninterrupted = launch(__file__, killed), launch(__file__, whole)
    assert finish.wait(timeout=300) == 0 and uninterrupted.wait(timeout=300) == 0

    def strip(rows: list[CurveRow]) -> list[tuple]:
        return [(r.query, r.labelled, r.accuracy, r.index, r.label, r.notes) for r in rows]

    resumed, reference = read_curve(killed), read_curve(whole)
    assert len(reference) == 25 and strip(resumed) == strip(reference)
    assert len(set(arms(whole)[1:])) > 1
    a, b = (torch.load(d / "state.pt", weights_only=True) for d in (killed, whole))
    assert same(timeless(a["motivator"]), timeless(b["motivator"])) and a["labelled"] == b["labelled"]
    assert a["motivator"]["rewards"]["bandit"]["variance"] > 0


# --- the command and the report ---------------------------------------------------------------

def test_a_query_time_sweep_of_albl_runs_on_the_quick_preset_and_the_report_shows_arm_shares(
        tmp_path: Path, collected: Path) -> None:
    sweep = tmp_path / "sweep"
    small = [o for o in SMALL_QUERY if not o.startswith("query.budget")]
    out = run_graspal("-m", "+experiment=takahashi2018_quick", f"from_run={collected}", f"hydra.sweep.dir={sweep}",
                      "seed=0,1", "network=conv1", "stages=[query]", *small, "query.budget=14", "motivator=albl",
                      "motivator.query_time=1,30", cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    curves = sorted(sweep.glob("*/query/curve.csv"))
    assert len(curves) == 4 and all(len(arms(c.parent)) == 5 for c in curves)
    rep = run_graspal("report", str(sweep), "--out", str(tmp_path / "report"), cwd=tmp_path)
    assert rep.returncode == 0, rep.stderr
    text = (tmp_path / "report" / "report.md").read_text()
    assert "## Arms chosen (ALBL)" in text
    shares = (tmp_path / "report" / "arms.csv").read_text().splitlines()
    assert shares[0] == "motivator,arm,episodes,share,share_sd"
    for option in ("albl query_time=1", "albl query_time=30"):
        rows = [line.split(",") for line in shares[1:] if line.startswith(option + ",")]
        assert rows and sum(float(r[3]) for r in rows) == pytest.approx(1.0)
        assert all(r[2] == "2" for r in rows)
        assert (tmp_path / "report" / f"arms_{option.replace(' ', '_').replace('=', '_')}.png").stat().st_size > 1000
        assert f"| {option} | " in text
    per_episode = [line.split(",") for line in (tmp_path / "report" / "arms_per_episode.csv").read_text().splitlines()]
    assert per_episode[0] == ["motivator", "seed", "arm", "share"]
    for option in ("albl query_time=1", "albl query_time=30"):
        for seed in ("0", "1"):  # each episode's shares are its own and sum to one
            rows = [r for r in per_episode[1:] if r[0] == option and r[1] == seed]
            assert rows and sum(float(r[3]) for r in rows) == pytest.approx(1.0)
    assert "each episode's share of its queries per arm" in text


def test_the_override_form_composes() -> None:
    cfg = compose_run(["+experiment=takahashi2018_quick", "motivator=albl", "motivator.query_time=30",
                       "motivator.advice=drawn", "~motivator.arms.medo", "motivator.arms.hybrid.lookahead=full"])
    motivator = schema.build(cfg.motivator, "motivator")
    assert motivator.names == ["me", "mein", "hybrid", "random"] and motivator.config.query_time == 30.0
    assert motivator.arms[2].config.lookahead == "full" and motivator.config.advice == "drawn"
    assert motivator.uniform == [False, False, False, True]
    assert compose_run(["motivator=albl"]).motivator.query_time == math.inf


if __name__ == "__main__":
    episode(Path(sys.argv[1]))
