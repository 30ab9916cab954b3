"""Episodes in lockstep (graspal.query.lockstep): an episode in a batch is the episode alone.

Run as a script (``python tests/test_lockstep.py DIR``) it is the batch the SIGKILL test kills.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from episode_process import kill_after, launch

from graspal.app import schema
from graspal.core.artifacts import CurveRow, read_curve
from graspal.core.errors import ConfigError
from graspal.core.samples import Samples
from graspal.motivators.entropy import InputNoise, MaxEntropy, MCDropout
from graspal.motivators.expected_error import ExpectedError, Hybrid
from graspal.motivators.random import Random
from graspal.networks.config import ConvNetConfig
from graspal.networks.conv import ConvNet
from graspal.networks.stacked import StackedConvNet
from graspal.query.config import QueryConfig
from graspal.query.lockstep import run_lockstep
from graspal.query.loop import run_episode
from graspal.training.step import Diverged

H, W = 48, 64  # the smallest images conv3's stack takes, near enough
NET = ConvNetConfig(conv_layers=3, input_height=H, input_width=W, hidden=32, dropout=0.3)
CONFIG = QueryConfig(budget=40, subset_size=12, evaluation_size=6, batch_size=8, lr=1e-3, initial_steps=5, steps=2,
                     minibatch=16)
SEEDS = (0, 1, 2)


def scenes(n: int, seed: int) -> Samples:
    """Depth of a box whose height and place set γ with the goal's x, with some depth missing."""
    rng = np.random.default_rng(seed)
    z = np.full((n, H, W), 1.2, np.float32)
    rows, cols = rng.integers(0, H - 12, n), rng.integers(0, W - 12, n)
    tall = rng.uniform(0.5, 1.0, n).astype(np.float32)
    for i in range(n):
        z[i, rows[i]:rows[i] + 12, cols[i]:cols[i] + 12] = tall[i]
    z += rng.normal(0, 0.01, z.shape).astype(np.float32)
    z[rng.random(z.shape) < 0.02] = np.nan
    g = rng.normal(0, 0.1, (n, 7)).astype(np.float32) + np.array([0.34, 0.3, 0.3, 0.34, -0.3, 0.3, 10], np.float32)
    s = rng.normal(0, 0.1, (n, 1)).astype(np.float32)
    y = ((tall < 0.75) ^ (g[:, 0] > 0.36)).astype(np.int64)
    return Samples(z=z, g=g, s=s, y=y, trial=np.arange(n), target=np.array(["box"] * n), t=np.zeros(n, np.float32))


TRAIN, TEST = scenes(90, 1), scenes(40, 2)


def motivators() -> dict:
    return {
        "random": lambda: Random(Random.Config()),
        "me": lambda: MaxEntropy(MaxEntropy.Config()),
        "medo": lambda: MCDropout(MCDropout.Config(passes=4)),
        "mein": lambda: InputNoise(InputNoise.Config(samples=4)),
        "ee": lambda: ExpectedError(ExpectedError.Config(lookahead="head")),
        "hybrid": lambda: Hybrid(Hybrid.Config()),
        "albl": lambda: schema.build({"_target_": "graspal.motivators.albl.ActiveLearningByLearning"}, "motivator"),
    }


@pytest.fixture
def one_thread():
    """One torch thread: with more, oneDNN may split a grouped convolution's sums in another order than a
    single network's, and the batch is the episode alone only up to rounding (bench_query.py's lockstep line)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def strip(rows: list[CurveRow]) -> list[tuple]:
    return [(r.query, r.labelled, r.index, r.label, r.notes) for r in rows]


@pytest.mark.parametrize("name", list(motivators()))
def test_an_episode_in_a_batch_of_three_is_the_episode_alone(name: str, tmp_path: Path, one_thread: None) -> None:
    make = motivators()[name]
    batch = run_lockstep([ConvNet(NET, seed=s) for s in SEEDS], [make() for _ in SEEDS], TRAIN, TEST, CONFIG, SEEDS,
                         [tmp_path / "batch" / str(s) for s in SEEDS], tmp_path / "batch" / "lockstep.pt")
    for seed, together in zip(SEEDS, batch):
        alone = run_episode(ConvNet(NET, seed=seed), make(), TRAIN, TEST, CONFIG, seed, tmp_path / "alone" / str(seed))
        assert len(together) == len(alone) == 31
        assert strip(together) == strip(alone)  # the same x* (and label, and ALBL's arm) at every query
        assert [r.accuracy for r in together] == [r.accuracy for r in alone]
        assert read_curve(tmp_path / "batch" / str(seed)) == together
        a, b = (torch.load(tmp_path / where / str(seed) / "state.pt", weights_only=True) for where in ("batch", "alone"))
        assert all(torch.equal(a["network"][k], b["network"][k]) for k in b["network"])  # to the last bit
        assert all(torch.equal(a["update"]["state"][j][k], b["update"]["state"][j][k])
                   for j in b["update"]["state"] for k in b["update"]["state"][j])
    accuracies = {tuple(r.accuracy for r in curve) for curve in batch}
    assert len({tuple(r.index for r in curve) for curve in batch}) == 3 and len(accuracies) > 1  # three episodes


def test_the_stack_computes_each_network(tmp_path: Path) -> None:
    networks = [ConvNet(NET, seed=s) for s in SEEDS]
    stack = StackedConvNet(networks).eval()
    z, g, s = (torch.as_tensor(a) for a in (TEST.z[:8], TEST.g[:8], TEST.s[:8]))
    alone = torch.stack([n.eval()(z, g, s) for n in networks])
    assert torch.allclose(stack(z, g, s), alone, atol=1e-5)  # shared images: the test pass
    per = torch.as_tensor(TRAIN.z[:24]).view(3, 8, H, W), torch.as_tensor(TRAIN.g[:24]).view(3, 8, 7)
    own = torch.stack([n(per[0][e], per[1][e], torch.as_tensor(TRAIN.s[8 * e:8 * e + 8])) for e, n in enumerate(networks)])
    assert torch.allclose(stack(*per, torch.as_tensor(TRAIN.s[:24]).view(3, 8, 1)), own, atol=1e-5)


def test_lockstep_refuses_probes_and_mismatched_networks() -> None:
    with pytest.raises(ConfigError, match="network.probes.enabled"):
        StackedConvNet([ConvNet(dataclasses.replace(NET, probes=dataclasses.replace(NET.probes, enabled=True)))])
    with pytest.raises(ConfigError, match="ConvNets of one architecture"):
        StackedConvNet([ConvNet(NET), ConvNet(dataclasses.replace(NET, conv_layers=1))])


def test_a_diverging_lockstep_update_stops_naming_query_lr(tmp_path: Path) -> None:
    config = dataclasses.replace(CONFIG, lr=1e30)
    with pytest.raises(Diverged, match=r"query.lr=1e\+30"):
        run_lockstep([ConvNet(NET, seed=s) for s in SEEDS[:2]], [Random(Random.Config()) for _ in SEEDS[:2]], TRAIN,
                     TEST, config, SEEDS[:2], [tmp_path / str(s) for s in SEEDS[:2]], tmp_path / "lockstep.pt")
    assert not (tmp_path / "lockstep.pt").exists()  # no batch state with non-finite weights


@pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device here: the lockstep engine's GPU path is "
                    "checked where torch sees one")
def test_lockstep_runs_on_cuda(tmp_path: Path) -> None:
    cuda = torch.device("cuda")
    make = motivators()["medo"]
    batch = run_lockstep([ConvNet(NET, seed=s).to(cuda) for s in SEEDS], [make() for _ in SEEDS], TRAIN, TEST, CONFIG,
                         SEEDS, [tmp_path / "batch" / str(s) for s in SEEDS], tmp_path / "lockstep.pt", device=cuda)
    cpu = run_lockstep([ConvNet(NET, seed=s) for s in SEEDS], [make() for _ in SEEDS], TRAIN, TEST, CONFIG, SEEDS,
                       [tmp_path / "cpu" / str(s) for s in SEEDS], tmp_path / "cpu.pt")
    for on_gpu, on_cpu in zip(batch, cpu):  # the same episodes, up to the devices' rounding
        assert len(on_gpu) == 31 and on_gpu[0].accuracy == pytest.approx(on_cpu[0].accuracy, abs=0.05)
    state = torch.load(tmp_path / "batch" / "0" / "state.pt", weights_only=True)
    assert all(t.device.type == "cuda" for t in state["network"].values())


# --- SIGKILL and resume -----------------------------------------------------------------------

def batch(directory: Path) -> list[list[CurveRow]]:
    """The batch the subprocesses run: MEDO on dropout networks (every random stream in play)."""

    def report(e: int, row: CurveRow) -> None:
        if e == len(SEEDS) - 1:
            print(f"row {row.query}", flush=True)

    return run_lockstep([ConvNet(NET, seed=s) for s in SEEDS], [MCDropout(MCDropout.Config(passes=4)) for _ in SEEDS],
                        TRAIN, TEST, CONFIG, SEEDS, [directory / str(s) for s in SEEDS], directory / "lockstep.pt",
                        on_row=report)


def test_sigkill_mid_batch_then_resume_gives_the_uninterrupted_batch(tmp_path: Path) -> None:
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    kill_after(__file__, killed, 4)
    first = read_curve(killed / "2")
    assert 5 <= len(first) < 25
    finish, uninterrupted = launch(__file__, killed), launch(__file__, whole)
    assert finish.wait(timeout=300) == 0 and uninterrupted.wait(timeout=300) == 0
    for seed in SEEDS:
        resumed, reference = read_curve(killed / str(seed)), read_curve(whole / str(seed))
        assert len(reference) == 31
        assert [(r.index, r.accuracy) for r in resumed] == [(r.index, r.accuracy) for r in reference]
        a, b = (torch.load(d / str(seed) / "state.pt", weights_only=True) for d in (killed, whole))
        assert all(torch.equal(a["network"][k], b["network"][k]) for k in b["network"])
        assert a["update"]["state"][0]["step"] == b["update"]["state"][0]["step"] == 5 + 2 * 30


if __name__ == "__main__":
    batch(Path(sys.argv[1]))
