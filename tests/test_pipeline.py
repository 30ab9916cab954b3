"""The whole pipeline on real physics: collect → label → train → query → report, as users run it."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
from conftest import SMALL_QUERY, SMALL_TRAIN, STAGES, compose_run, run_graspal

from graspal.app import schema

from graspal.app.orchestrator import run_pipeline
from graspal.app.trainer_groups import GRASPAL_CHOSEN
from graspal.core import artifacts
from graspal.core.errors import InputError
from graspal.query.sources import LIVE_TRIALS
from graspal.recording import read_trials, scan
from graspal.training.predict import predict_trials


def trial_ids(run: Path) -> list[int]:
    return sorted(t.trial_id for f in artifacts.read_sources(run / "collect") for t in read_trials(f))


def test_collect_and_label_on_real_physics(collected: Path) -> None:
    assert trial_ids(collected) == list(range(40))
    balance = artifacts.read_balance(collected / "label")
    train = balance["splits"]["train"]["trials"]
    assert 0.1 <= train["1"] / (train["1"] + train["0"]) <= 0.6  # 000's goals and the many shapes: about 28% converge
    novel = {split: sum(balance["splits"][split]["trials"].values()) for split in ("val", "test", "near")}
    assert novel == {"val": 5, "test": 5, "near": 5}  # the novel trials take the novel splits in turn


def test_two_workers_record_the_same_trials_as_one(tmp_path: Path, collected: Path) -> None:
    cfg = compose_run(["+backend=pybullet", "stages=[collect]", "collect.trials=6", "collect.workers=2"])
    run_pipeline(cfg, tmp_path, STAGES)
    two = {t.trial_id: t for f in artifacts.read_sources(tmp_path / "collect") for t in read_trials(f)}
    one = {t.trial_id: t for t in read_trials(collected / "collect" / "shard-0.mcap") if t.trial_id < 6}
    assert sorted(two) == list(range(6)) and len(scan(tmp_path / "collect" / "shard-1.mcap").trial_ids) == 3
    for i in range(6):
        assert two[i].outcome == one[i].outcome and two[i].goal == one[i].goal
        assert all((a.depth.tobytes() == b.depth.tobytes()) for a, b in zip(two[i].frames, one[i].frames))


def test_a_killed_collect_resumes_to_exactly_n_trials(tmp_path: Path) -> None:
    """…and, resumed on another torch thread count, says so in one line and records the new count."""
    args = ["+backend=pybullet", "stages=[collect]", "collect.trials=14", "collect.workers=1", f"hydra.run.dir={tmp_path}"]
    exe = Path(sys.executable).with_name("graspal")
    proc = subprocess.Popen([str(exe), *args], cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env={**os.environ, "OMP_NUM_THREADS": "1"})
    shard = tmp_path / "collect" / "shard-0.mcap"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if shard.exists() and len(scan(shard).trial_ids) >= 4:
            break
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    kept = scan(shard).trial_ids
    assert 4 <= len(kept) < 14, "the kill came too late to test resuming"
    out = run_graspal(*args, cwd=tmp_path, env={"OMP_NUM_THREADS": "2"})
    assert out.returncode == 0, out.stderr
    assert trial_ids(tmp_path) == list(range(14))
    warned = [line for line in (out.stdout + out.stderr).splitlines() if "torch threads" in line]
    assert len(warned) == 1 and "stage collect: resumed on 2 torch threads, its earlier attempt ran on 1" in warned[0]
    record = json.loads((tmp_path / "manifest.json").read_text())["stages"]["collect"]
    assert record["torch_threads"] == 2 and record["thread_env"]["OMP_NUM_THREADS"] == "2"


MOTIVATORS = ["random", "me", "medo", "mein", "ee", "hybrid"]


@pytest.mark.parametrize("motivator", MOTIVATORS)
def test_every_motivator_runs_the_pool_protocol_on_recorded_sim_data(tmp_path: Path, collected: Path,
                                                                     motivator: str) -> None:
    cfg = compose_run([f"motivator={motivator}", "stages=[query]", f"from_run={collected}", "network=conv1",
                       "network.dropout=0.5", "query.mode=pool", *SMALL_QUERY])
    out = run_pipeline(cfg, tmp_path, STAGES)["query"]
    assert out["queries"] == 3
    assert len(artifacts.read_curve(tmp_path / "query")) == 1 + 3
    assert (tmp_path / "query" / "curve.png").stat().st_size > 0
    summary = json.loads(artifacts.QUERY_SUMMARY.of_run(tmp_path).read_text())
    assert summary["mode"] == "pool" and summary["motivator_target"].endswith(
        {"random": "Random", "me": "MaxEntropy", "medo": "MCDropout", "mein": "InputNoise",
         "ee": "ExpectedError", "hybrid": "Hybrid"}[motivator])


def test_a_pool_query_depends_on_neither_backend_nor_controller(tmp_path: Path, collected: Path) -> None:
    common = ["stages=[query]", f"from_run={collected}", "network=conv1", "query.mode=pool", *SMALL_QUERY]
    first = run_pipeline(compose_run(["+backend=pybullet", *common]), tmp_path, STAGES)["query"]
    again = run_pipeline(compose_run(["controller=reach", *common]), tmp_path, STAGES)["query"]
    assert again == first  # the finished episode is found and skipped, not refused as another config


def test_live_queries_execute_and_record_each_chosen_grasp(tmp_path: Path, collected: Path) -> None:
    cfg = compose_run(["+backend=pybullet", "motivator=me", "stages=[query]", f"from_run={collected}",
                       "network=conv1", *SMALL_QUERY])
    run_pipeline(cfg, tmp_path, STAGES)
    summary = json.loads(artifacts.QUERY_SUMMARY.of_run(tmp_path).read_text())
    assert summary["mode"] == "live" and summary["motivator"] == "MaxEntropy"  # no option named: the class
    executed = list(read_trials(artifacts.QUERY_TRIALS.of_run(tmp_path)))
    assert [t.trial_id for t in executed] == [LIVE_TRIALS + 1, LIVE_TRIALS + 2, LIVE_TRIALS + 3]
    assert [r.label for r in artifacts.read_curve(tmp_path / "query")[1:]] == [t.label for t in executed]


def test_the_episode_s_last_network_is_scored_per_trial_on_every_novel_split(tmp_path: Path, collected: Path) -> None:
    cfg = compose_run(["motivator=me", "stages=[query]", f"from_run={collected}", "network=conv1", *SMALL_QUERY])
    metrics = run_pipeline(cfg, tmp_path, STAGES)["query"]
    final = json.loads(artifacts.QUERY_SUMMARY.of_run(tmp_path).read_text())["final_network_per_trial"]
    assert set(final) == {"predictions_per_trial", "val", "test", "near"} and final["predictions_per_trial"] == 5
    network = schema.build(cfg.network, "network", seed=0)  # the state's weights replace its own
    network.load_state_dict(torch.load(tmp_path / "query" / "state.pt", weights_only=True)["network"])
    for split in ("val", "test", "near"):
        trials = predict_trials(network, artifacts.read_samples(collected / "label", split), 5)
        assert final[split]["n"] == len(trials.y) == 5  # the collected fixture's 5 trials of each novel set
        assert final[split]["accuracy"] == float((trials.y == trials.predicted).mean())
    assert metrics["final_normalised_error_per_trial"] == final["test"]["normalised_error"]


def test_a_trainer_argument_at_lightning_s_default_is_the_run_without_it(tmp_path: Path, collected: Path) -> None:
    """trainer/default.yaml lists Trainer arguments at Lightning's defaults (to override without +): a run made
    before they were listed, or with one set to its default, is the same run; another value is another run."""
    train = ["stages=[train]", f"from_run={collected}", "network=conv1", *SMALL_TRAIN]
    run_pipeline(compose_run(train), tmp_path, STAGES)
    record = json.loads((tmp_path / "manifest.json").read_text())["stages"]["train"]
    assert set(record["config"]["trainer"]) == set(GRASPAL_CHOSEN)  # as before the arguments were listed
    again = run_pipeline(compose_run([*train, "trainer.gradient_clip_val=null", "trainer.deterministic=null"]),
                         tmp_path, STAGES)
    assert again["train"] == record["metrics"]  # found done: the same run
    with pytest.raises(InputError, match="trainer.gradient_clip_val"):
        run_pipeline(compose_run([*train, "trainer.gradient_clip_val=1.0"]), tmp_path, STAGES)


def test_main_job_end_to_end_prints_where_and_what(tmp_path: Path) -> None:
    out = run_graspal("+backend=pybullet", "motivator=hybrid", f"hydra.run.dir={tmp_path / 'run'}",
                      "collect.trials=24", "network=conv1", *SMALL_TRAIN, *SMALL_QUERY, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    assert f"graspal: results in {tmp_path / 'run'}" in out.stdout
    assert "query: queries=3" in out.stdout and "final_accuracy=" in out.stdout
    report = (tmp_path / "run" / "report" / "report.md").read_text()
    assert "Table II" in report and (tmp_path / "run" / "report" / "report.html").exists()
    assert (tmp_path / "run" / "train" / "novel_objects.md").exists()
