"""Fault suite, damaged or foreign files given to real stages: each refused in one line naming the file and
what was expected (never torch's advice to load with ``weights_only=False``); a rerun after removing the
bad file gives the uninterrupted result."""

from __future__ import annotations

import csv
import io
import json
import logging
import os
import pickle
import shutil
from pathlib import Path
from typing import Callable

import numpy as np
import pytest
import torch
from conftest import SMALL_QUERY, SMALL_TRAIN, compose_run, run_graspal
from fault_helpers import label_copy, one_line, refused, replace_array, started_run

from graspal.app.cli import STAGES
from graspal.app.orchestrator import run_pipeline
from graspal.app.report.runs import load_sweep
from graspal.core import artifacts
from graspal.recording import read_trials
from graspal.training.checkpoint import load_weights, network_from_checkpoint
from graspal.training.trainer import AtomicCheckpointIO

QUERY = ["stages=[query]", *SMALL_QUERY]


def pickled_call(path: Path) -> None:
    """A pickle that would run a shell command when loaded without weights_only."""
    path.write_bytes(pickle.dumps({"run": os.system}))


def module_zip(path: Path) -> None:
    torch.save({"version": 3, "module": torch.nn.Linear(2, 2)}, path)


BAD_TORCH_FILES: dict[str, Callable[[Path], object]] = {
    "random bytes": lambda p: p.write_bytes(np.random.default_rng(0).bytes(4096)),
    "empty": lambda p: p.write_bytes(b""),
    "a pickle of a function": pickled_call,
    "a torch file holding a module": module_zip,
    "a torch file of a list": lambda p: torch.save([1, 2, 3], p),
    "a cut torch file": lambda p: (torch.save({"a": torch.zeros(1000)}, p), p.write_bytes(p.read_bytes()[:700])),
}


@pytest.fixture(scope="module")
def queried(collected: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A pool-based episode run from the shared collected run (the uninterrupted result)."""
    root = tmp_path_factory.mktemp("queried")
    run_pipeline(compose_run([*QUERY, f"from_run={collected}"]), root, STAGES)
    return root


def curve_of(run: Path) -> list[tuple]:
    """The curve less its measured times: what a resumed episode must repeat exactly."""
    return [(r.query, r.labelled, r.accuracy, r.index, r.label) for r in artifacts.read_curve(run / "query")]


@pytest.mark.parametrize("case", list(BAD_TORCH_FILES))
def test_a_bad_state_pt_is_refused_and_the_rerun_without_it_resumes_to_the_same_curve(
        tmp_path: Path, collected: Path, queried: Path, case: str) -> None:
    run = started_run(tmp_path / "run")
    (run / "query").mkdir(parents=True)
    BAD_TORCH_FILES[case](run / "query" / "state.pt")
    cfg = compose_run([*QUERY, f"from_run={collected}"])
    refused(lambda: run_pipeline(cfg, run, STAGES), str(run / "query" / "state.pt"), "expected an episode's resume")
    if case == "random bytes":  # once: the failed stage is recorded, and the rerun gives the uninterrupted curve
        assert json.loads((run / "manifest.json").read_text())["stages"]["query"]["status"] == "failed"
        (run / "query" / "state.pt").unlink()
        run_pipeline(cfg, run, STAGES)
        assert curve_of(run) == curve_of(queried)


@pytest.mark.parametrize("case", list(BAD_TORCH_FILES))
def test_a_bad_last_ckpt_is_refused_naming_it(tmp_path: Path, collected: Path, case: str) -> None:
    run = started_run(tmp_path / "run")
    (run / "train").mkdir(parents=True)
    BAD_TORCH_FILES[case](run / "train" / "last.ckpt")
    cfg = compose_run(["stages=[train]", *SMALL_TRAIN, f"from_run={collected}"])
    refused(lambda: run_pipeline(cfg, run, STAGES), str(run / "train" / "last.ckpt"), "expected a checkpoint")


@pytest.mark.parametrize("case", list(BAD_TORCH_FILES))
def test_a_bad_best_ckpt_is_refused_naming_it(tmp_path: Path, case: str) -> None:
    from graspal.networks.conv import ConvNet

    path = tmp_path / "best.ckpt"
    BAD_TORCH_FILES[case](path)
    network = ConvNet(ConvNet.Config(input_height=24, input_width=32, conv_layers=1))
    refused(lambda: load_weights(network, path), str(path), "expected a checkpoint")
    refused(lambda: network_from_checkpoint(path), str(path), "expected a checkpoint")


@pytest.mark.parametrize("case", list(BAD_TORCH_FILES))
def test_lightning_reads_a_checkpoint_through_graspal_s_checked_reader(tmp_path: Path, case: str) -> None:
    """Lightning's own read of last.ckpt (a resumed fit) takes tensors and plain data only, like graspal's check
    before it: a file replaced between the two runs no code."""
    path = tmp_path / "last.ckpt"
    BAD_TORCH_FILES[case](path)
    refused(lambda: AtomicCheckpointIO().load_checkpoint(path, weights_only=False), str(path), "expected a checkpoint")


def without(name: str) -> Callable[[Path], None]:
    def damage(path: Path) -> None:
        with np.load(path) as data:
            arrays = {k: data[k] for k in data if k != name}
        with path.open("wb") as f:
            np.savez(f, **arrays)
    return damage


def replaced(name: str, change: Callable[[np.ndarray], np.ndarray]) -> Callable[[Path], None]:
    return lambda path: replace_array(path, name, change)


BAD_SAMPLES: dict[str, Callable[[Path], object]] = {
    "random bytes": lambda p: p.write_bytes(np.random.default_rng(1).bytes(2048)),
    "empty": lambda p: p.write_bytes(b""),
    "text": lambda p: p.write_text("z,g,s,y\n"),
    "pickled objects": lambda p: np.save(p.open("wb"), np.array([{"a": 1}], dtype=object), allow_pickle=True),
    "no y": without("y"),
    "no z": without("z"),
    "y of 2": replaced("y", lambda y: y + 2),
    "g of 6 columns": replaced("g", lambda g: g[:, :6]),
    "z of one row less": replaced("z", lambda z: z[1:]),
    "missing": lambda p: p.unlink(),
}


@pytest.mark.parametrize("case", list(BAD_SAMPLES))
def test_a_bad_npz_is_refused_naming_it(tmp_path: Path, collected: Path, case: str) -> None:
    earlier = label_copy(collected, tmp_path)
    BAD_SAMPLES[case](earlier / "label" / "train.npz")
    cfg = compose_run([*QUERY, f"from_run={earlier}"])
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), str(earlier / "label" / "train.npz"),
            "expected the label stage's samples of the training objects")


def test_a_training_set_of_one_trial_is_refused_naming_it_before_training(tmp_path: Path, collected: Path) -> None:
    """train.val_fraction holds trials out: a label stage that kept one training trial leaves none to train on."""
    earlier = label_copy(collected, tmp_path)
    pool = artifacts.read_samples(earlier / "label", "train")
    artifacts.write_samples(earlier / "label", "train", pool.subset(np.flatnonzero(pool.trial == pool.trial[0])))
    cfg = compose_run(["stages=[train]", f"from_run={earlier}", *SMALL_TRAIN])
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), str(earlier / "label" / "train.npz"),
            "1 training-object trial(s); expected at least 2: train.val_fraction holds some out")
    assert not list((tmp_path / "run" / "train").iterdir())  # refused before any epoch


BAD_MANIFESTS: dict[str, Callable[[dict], object]] = {
    "random bytes": lambda m: np.random.default_rng(2).bytes(300),
    "a JSON list": lambda m: [m],
    "version 99": lambda m: {**m, "version": 99},
    "stages a list": lambda m: {**m, "stages": []},
    "a record without fingerprint": lambda m: {**m, "stages": {"label": {"status": "done", "config": {}}}},
    "a record with a foreign key": lambda m: {**m, "stages": {"label": {**m["stages"]["label"], "owner": "x"}}},
}


@pytest.mark.parametrize("case", list(BAD_MANIFESTS))
def test_a_bad_manifest_is_refused_naming_it(tmp_path: Path, collected: Path, case: str) -> None:
    earlier = label_copy(collected, tmp_path)
    bad = BAD_MANIFESTS[case](json.loads((earlier / "manifest.json").read_text()))
    (earlier / "manifest.json").write_bytes(bad if isinstance(bad, bytes) else json.dumps(bad).encode())
    cfg = compose_run([*QUERY, f"from_run={earlier}"])
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), str(earlier / "manifest.json"))
    assert not (tmp_path / "run").exists()


def collect_copy(collected: Path, tmp_path: Path, shards: list[Path] | None = None) -> Path:
    """A run holding the collected run's manifest and collect stage, listing ``shards`` (default: its own)."""
    earlier = tmp_path / "earlier"
    (earlier / "collect").mkdir(parents=True)
    shutil.copy(collected / "manifest.json", earlier / "manifest.json")
    listed = shards if shards is not None else artifacts.read_sources(collected / "collect")
    artifacts.write_sources(earlier / "collect", listed)
    return earlier


LABEL = ["stages=[label]", "label.train_frames=6"]
BAD_SHARDS: dict[str, Callable[[Path, Path], object]] = {  # (shard to write, a real shard) -> damage
    "random bytes": lambda p, real: p.write_bytes(b"\x89MCAP0\r\n" + np.random.default_rng(3).bytes(5000)),
    "empty": lambda p, real: p.write_bytes(b""),
    "JSON": lambda p, real: p.write_text("{}"),
    "a flipped byte in a chunk": lambda p, real: p.write_bytes(
        (lambda b: b[:len(b) // 3] + bytes([b[len(b) // 3] ^ 0xFF]) + b[len(b) // 3 + 1:])(real.read_bytes())),
    "missing": lambda p, real: shutil.copy(real, p),  # listed, then deleted (below)
}


@pytest.mark.parametrize("case", list(BAD_SHARDS))
def test_a_bad_shard_is_refused_naming_it(tmp_path: Path, collected: Path, case: str) -> None:
    shard = tmp_path / "shard-0.mcap"
    BAD_SHARDS[case](shard, artifacts.read_sources(collected / "collect")[0])
    earlier = collect_copy(collected, tmp_path, [shard])
    if case == "missing":
        shard.unlink()
    cfg = compose_run(["+backend=pybullet", *LABEL, f"from_run={earlier}"])
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), str(shard))


BAD_SOURCES = {
    "not JSON": "[shard-0",
    "a JSON object": '{"shard": "shard-0.mcap"}',
    "a list of numbers": "[0, 1]",
}


@pytest.mark.parametrize("case", list(BAD_SOURCES))
def test_a_bad_sources_json_is_refused_naming_it(tmp_path: Path, collected: Path, case: str) -> None:
    earlier = collect_copy(collected, tmp_path)
    (earlier / "collect" / "sources.json").write_text(BAD_SOURCES[case])
    cfg = compose_run(["+backend=pybullet", *LABEL, f"from_run={earlier}"])
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), str(earlier / "collect" / "sources.json"))


def test_a_cut_shard_says_how_many_trials_it_kept_and_dropped(tmp_path: Path, collected: Path,
                                                              caplog: pytest.LogCaptureFixture) -> None:
    (real,) = artifacts.read_sources(collected / "collect")
    cut = tmp_path / "shard-0.mcap"
    cut.write_bytes(real.read_bytes()[: real.stat().st_size // 2])
    with caplog.at_level(logging.WARNING, logger="graspal.recording.reader"):
        kept = list(read_trials(cut))
    (line,) = [r.getMessage() for r in caplog.records if "cut short" in r.getMessage()]
    assert line == (f"{cut}: cut short (its writer never closed it): kept {len(kept)} finished trial(s),"
                    f" dropped {40 - len(kept)} of the 40 planned for it")
    assert 0 < len(kept) < 40 and [t.trial_id for t in kept] == list(range(len(kept)))  # no trial mixed in


def accuracy_of_two(curve: str) -> str:
    """The curve with the first query's accuracy set to 2 (an accuracy outside [0, 1])."""
    rows = list(csv.reader(io.StringIO(curve)))
    rows[1][rows[0].index("accuracy")] = "2.0"
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerows(rows)
    return out.getvalue()


def test_a_damaged_curve_is_a_failed_run_in_the_report(tmp_path: Path, queried: Path) -> None:
    cases = {"random bytes": np.random.default_rng(4).bytes(3000), "header only": b"query,labelled\n",
             "accuracy 2": None, "NUL bytes": b"\x00" * 100}
    runs = []
    for i, (case, data) in enumerate(cases.items()):
        run = tmp_path / f"job{i}"
        shutil.copytree(queried, run, ignore=shutil.ignore_patterns("state.pt", ".graspal.lock"))
        curve = run / "query" / "curve.csv"
        curve.write_bytes(data if data is not None else accuracy_of_two(curve.read_text()).encode())
        runs.append(run)
    sweep = load_sweep(runs)
    assert [p.status for p in sweep.problems] == ["failed"] * len(cases) and not sweep.query
    for problem, run in zip(sweep.problems, runs):
        assert str(run / "query" / "curve.csv") in problem.reason and "\n" not in problem.reason


def test_graspal_report_on_a_random_curve_says_so_in_one_line(tmp_path: Path, queried: Path) -> None:
    run = tmp_path / "run"
    shutil.copytree(queried, run, ignore=shutil.ignore_patterns("state.pt", ".graspal.lock"))
    (run / "query" / "curve.csv").write_bytes(np.random.default_rng(5).bytes(3000))
    out = run_graspal("report", str(run), cwd=tmp_path)
    if out.returncode == 0:  # the report is written, listing the run as failed with its reason
        text = (run / "report" / "report.md").read_text()
        (row,) = [line for line in text.splitlines() if "| failed |" in line]
        assert "query/curve.csv" in row and "expected the query stage's learning curve" in row
    else:
        one_line(out, 2, str(run / "query" / "curve.csv"))


def test_a_failed_sweep_job_shows_in_the_report_with_its_reason(tmp_path: Path, collected: Path) -> None:
    """A job refused at planning (its launcher made its directory) and a job whose stage failed."""
    refused_job, failed_job = tmp_path / "0", tmp_path / "1"
    refused_job.mkdir()
    bad = compose_run([*QUERY, f"from_run={collected}", "query.budget=5"])
    reason = refused(lambda: run_pipeline(bad, refused_job, STAGES, record_failure=True), "query.budget")
    (started_run(failed_job) / "query").mkdir(parents=True)
    (failed_job / "query" / "state.pt").write_bytes(b"garbage")
    refused(lambda: run_pipeline(compose_run([*QUERY, f"from_run={collected}"]), failed_job, STAGES), "state.pt")
    problems = load_sweep([refused_job, failed_job]).problems
    assert [(p.path, p.status) for p in problems] == [(refused_job, "failed"), (failed_job, "failed")]
    assert problems[0].reason == reason
    assert problems[1].reason.startswith("stage query failed: ") and "state.pt" in problems[1].reason
