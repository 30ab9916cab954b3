"""ALBL (motivator=albl): its bandit by hand, its reward blind to the test set, its episodes resumable and reported.

Run as a script (``python tests/test_albl.py DIR``) it is the episode the SIGKILL test kills.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import SMALL_QUERY, compose_run, run_graspal
from episode_process import kill_after, launch
from test_motivators import TinyNetwork
from test_query import SMALL, TEST, TRAIN

from graspal import schema
from graspal.artifacts import CURVE_COLUMNS as COLUMNS
from graspal.artifacts import CurveRow, read_curve
from graspal.errors import ConfigError
from graspal.motivators.albl import ActiveLearningByLearning
from graspal.motivators.bandit import Exp3
from graspal.motivators.base import QueryContext, UpdateRule
from graspal.pool import Pool
from graspal.query.loop import run_episode

ME = {"_target_": "graspal.motivators.entropy.MaxEntropy"}
RANDOM = {"_target_": "graspal.motivators.random.Random"}
EPISODE = dataclasses.replace(SMALL, budget=34, initial_steps=20, steps=3)


def albl(**options) -> ActiveLearningByLearning:
    """ALBL built from its node as the query stage builds it: its arms built from theirs."""
    return schema.build({"_target_": "graspal.motivators.albl.ActiveLearningByLearning", **options}, "motivator")


def arms(directory: Path) -> list[str]:
    return [r.notes.get("arm", "") for r in read_curve(directory)]


# --- the bandit -------------------------------------------------------------------------------

def test_one_bandit_update_against_a_hand_computation() -> None:
    bandit = Exp3(3, p_min=0.1, learning_rate=2.0)
    assert bandit.probabilities().tolist() == pytest.approx([1 / 3] * 3, abs=1e-15)
    bandit.update(1, reward=0.06, p=1 / 3)  # log w_1 = η·r/p_1 = 2·0.06·3 = 0.36
    w = [1.0, math.exp(0.36), 1.0]
    hand = [0.7 * wk / sum(w) + 0.1 for wk in w]  # (1 − K·p_min)·w_k/Σw + p_min
    assert bandit.probabilities().tolist() == pytest.approx(hand, abs=1e-12)
    assert bandit.log_weights == pytest.approx([0.0, 0.36, 0.0], abs=1e-15)


def test_arm_probabilities_sum_to_one_and_stay_above_the_floor() -> None:
    bandit = Exp3(5, p_min=0.05, learning_rate=50.0)
    rng = np.random.default_rng(0)
    generator = torch.Generator().manual_seed(0)
    for _ in range(300):  # rewards of both signs and far larger than an accuracy gain
        k, p = bandit.draw(generator)
        bandit.update(k, float(rng.normal(0.5 if k == 3 else -0.5, 2.0)), p)
        probs = bandit.probabilities()
        assert float(probs.sum()) == pytest.approx(1.0, abs=1e-12) and float(probs.min()) >= 0.05 - 1e-15
    assert float(probs[3]) == pytest.approx(1 - 4 * 0.05, abs=1e-6)  # the rewarded arm, the rest at the floor


def test_the_reward_of_two_queries_against_a_hand_computation() -> None:
    """ALBL's IW-ACC gain per unit of Q_t time and its EXP3 update, on a real network and pool, by hand."""
    t, rate, eta = 2.0, 1.0e3, 1.5
    motivator = albl(arms={"me": ME, "random": RANDOM}, query_time=t, p_min=0.1, learning_rate=eta,
                     flops_per_second=rate)
    net, pool = TinyNetwork(), Pool.of(TRAIN)
    generator = torch.Generator().manual_seed(5)
    labelled = list(range(10))
    unlabelled = list(range(10, 30))

    def query(bias: list[float]) -> tuple[int, int]:
        """Set the network to predict argmax(bias) everywhere, let ALBL choose x*, answer it."""
        with torch.no_grad():
            net.linear.bias.copy_(torch.tensor(bias) * 100)
        context = QueryContext(pool.candidates(np.array(unlabelled[:8])), pool.candidates(np.array(unlabelled[8:12])),
                               UpdateRule("adam", 1e-3, 1), 4, generator, pool.candidates(np.array(labelled)),
                               pool.y[labelled])
        choice = int(torch.argmax(motivator.scores(net, context)))
        x = unlabelled.pop(choice)
        labelled.append(x)
        k = motivator.names.index(motivator.notes()["arm"])
        return k, x

    def queried(k: int) -> float:
        """q(x*): ME's argmax is x* with probability p_me, Random's draw with p_random/|U_s| (|U_s| = 8)."""
        p = motivator.bandit.probabilities().tolist()
        return p[1] / 8 if motivator.names[k] == "random" else p[0] + p[1] / 8

    q1 = queried(motivator.names.index("me")), queried(motivator.names.index("random"))
    k1, x1 = query([1.0, 0.0])  # f_0 predicts 0
    p1 = motivator.pending["p"]
    assert p1 == pytest.approx(0.5)  # uniform before any reward
    assert q1 == pytest.approx((0.5 + 0.5 / 8, 0.5 / 8))
    w1 = 1 / q1[k1]
    assert motivator.pending["q"] == pytest.approx(1 / w1, abs=1e-15)
    k2, x2 = query([0.0, 1.0])  # f_1 predicts 1: the reward of query 1 is now paid
    p2 = motivator.pending["p"]
    w2 = 1 / motivator.pending["q"]
    assert w2 == pytest.approx(1 / queried(k2), abs=1e-12)  # p as drawn, after query 1's reward
    y1, y2 = int(TRAIN.y[x1]), int(TRAIN.y[x2])
    cost = {"me": 2 * 9 * 2 * 8 / rate, "random": 0.0}  # ME: one Linear(9, 2) over |U_s| = 8; Random: none
    c1 = cost[motivator.names[k1]]
    delta1 = w1 * ((y1 == 1) - (y1 == 0)) / w1  # Σ W_t·([f_1 right] − [f_0 right]) / Σ W_t
    log_w = [0.0, 0.0]
    log_w[k1] += eta * (delta1 * t / (t + c1)) / p1
    assert motivator.bandit.log_weights == pytest.approx(log_w, abs=1e-12)
    query([1.0, 0.0])  # f_2 predicts 0 again: query 2's reward, over both queried samples
    c2 = cost[motivator.names[k2]]
    right = {1: [y1 == 1, y2 == 1], 0: [y1 == 0, y2 == 0]}
    delta2 = sum(w * (a - b) for w, a, b in zip((w1, w2), right[0], right[1])) / (w1 + w2)
    log_w[k2] += eta * (delta2 * t / (t + c2)) / p2
    assert motivator.bandit.log_weights == pytest.approx(log_w, abs=1e-12)
    assert motivator.flops == {n: round(cost[n] * rate) for n in {motivator.names[k1], motivator.names[k2]}}


# --- real episodes ----------------------------------------------------------------------------

def test_the_arm_column_lands_in_curve_csv_and_only_for_albl(tmp_path: Path) -> None:
    motivator = albl(query_time=30.0)
    rows = run_episode(TinyNetwork(dropout=0.3), motivator, TRAIN, TEST, SMALL, seed=3, directory=tmp_path / "albl")
    header, *lines = (tmp_path / "albl" / "curve.csv").read_text().splitlines()
    assert header.split(",") == [*COLUMNS, "arm"]
    assert lines[0].endswith(",") and all(line.split(",")[-1] in motivator.names for line in lines[1:])
    assert read_curve(tmp_path / "albl") == rows
    assert [r.notes for r in rows] == [{}] + [{"arm": a} for a in arms(tmp_path / "albl")[1:]]
    probs = motivator.bandit.probabilities()
    assert float(probs.sum()) == pytest.approx(1.0, abs=1e-12) and float(probs.min()) >= 0.05
    other = schema.build({"_target_": "graspal.motivators.entropy.MaxEntropy"}, "motivator")
    run_episode(TinyNetwork(), other, TRAIN, TEST, SMALL, seed=3, directory=tmp_path / "me")
    assert (tmp_path / "me" / "curve.csv").read_text().splitlines()[0].split(",") == list(COLUMNS)


def test_measured_arm_costs_are_wall_times_kept_in_the_state(tmp_path: Path) -> None:
    motivator = albl(query_time=1.0, arm_cost="measured")
    rows = run_episode(TinyNetwork(dropout=0.3), motivator, TRAIN, TEST, SMALL, seed=3, directory=tmp_path)
    saved = torch.load(tmp_path / "state.pt", weights_only=True)["motivator"]
    assert saved["flops"] == {} and 0 < saved["pending"]["cost_s"] <= rows[-1].selection_s  # the arm's part of CT
    assert saved == motivator.state_dict()


def test_no_test_set_label_reaches_the_reward(tmp_path: Path) -> None:
    flipped = dataclasses.replace(TEST, y=1 - TEST.y)
    runs = {}
    for name, test in (("test", TEST), ("flipped", flipped)):
        motivator = albl(query_time=1.0, learning_rate=20.0)
        rows = run_episode(TinyNetwork(dropout=0.3), motivator, TRAIN, test, EPISODE, seed=7, directory=tmp_path / name)
        runs[name] = (rows, motivator.state_dict())
    (a, state_a), (b, state_b) = runs["test"], runs["flipped"]
    assert [r.accuracy for r in a] == pytest.approx([1 - r.accuracy for r in b], abs=1e-12)  # the test set differs
    assert [r.notes for r in a] == [r.notes for r in b] and [r.index for r in a] == [r.index for r in b]
    assert state_a == state_b and len({r.notes.get("arm") for r in a[1:]}) > 1


@pytest.mark.parametrize("options, key", [
    ({"p_min": 0.3}, "motivator.p_min"),
    ({"query_time": -1.0}, "motivator.query_time"),
    ({"query_time": 0.0}, "motivator.query_time"),
    ({"arm_cost": "wall"}, "motivator.arm_cost"),
    ({"flops_per_second": 0.0}, "motivator.flops_per_second"),
    ({"learning_rate": -1.0}, "motivator.learning_rate"),
    ({"arms": {"me": ME}}, "motivator.arms"),
    ({"arms": {"Me-2": ME, "random": RANDOM}}, "motivator.arms"),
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
    """The episode the subprocesses run: ALBL over its five default arms, rewarded at t = 1 s."""

    def report(row: CurveRow) -> None:
        print(f"row {row.query}", flush=True)

    return run_episode(TinyNetwork(dropout=0.3, seed=1), albl(query_time=1.0, learning_rate=20.0), TRAIN, TEST,
                       EPISODE, 11, directory, on_row=report)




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
    assert a["motivator"] == b["motivator"] and a["labelled"] == b["labelled"]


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


def test_the_override_form_composes() -> None:
    cfg = compose_run(["+experiment=takahashi2018_quick", "motivator=albl", "motivator.query_time=30",
                       "~motivator.arms.medo", "motivator.arms.hybrid.lookahead=full"])
    motivator = schema.build(cfg.motivator, "motivator")
    assert motivator.names == ["me", "mein", "hybrid", "random"] and motivator.config.query_time == 30.0
    assert motivator.arms[2].config.lookahead == "full"
    assert compose_run(["motivator=albl"]).motivator.query_time == math.inf


if __name__ == "__main__":
    episode(Path(sys.argv[1]))
