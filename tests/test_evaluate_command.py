"""`graspal evaluate TRAINED NOVEL`: a run's trained network scored on another run's novel-object trials."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from conftest import SMALL_TRAIN, STAGES, compose_run, run_graspal

from graspal.app.orchestrator import run_pipeline
from graspal.core import artifacts
from graspal.evaluation.significance import wilson
from graspal.training.checkpoint import network_from_checkpoint
from graspal.training.predict import predict_trials


@pytest.fixture(scope="module")
def trained(tmp_path_factory: pytest.TempPathFactory, collected: Path) -> Path:
    root = tmp_path_factory.mktemp("trained")
    run_pipeline(compose_run(["stages=[train]", f"from_run={collected}", *SMALL_TRAIN]), root, STAGES)
    return root


def test_wilsons_interval() -> None:
    low, high = wilson(8, 10)
    assert (low, high) == (pytest.approx(0.4902, abs=1e-4), pytest.approx(0.9433, abs=1e-4))
    assert wilson(0, 5)[0] == 0.0 and wilson(5, 5)[1] == 1.0


def test_the_command_scores_the_network_on_the_novel_trials_with_an_interval(trained: Path, collected: Path,
                                                                           tmp_path: Path) -> None:
    out = tmp_path / "scored"
    result = run_graspal("evaluate", str(trained), str(collected), "--out", str(out), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "per trial (K = 5)" in result.stdout and "95% [" in result.stdout
    summary = json.loads((out / "evaluate.json").read_text())
    trials = predict_trials(network_from_checkpoint(trained / "train" / "best.ckpt"),
                            artifacts.read_samples(collected / "label", "test"))
    per_trial = summary["novel_objects_per_trial"]
    assert per_trial["n"] == len(trials.y) == 5 and summary["split"] == "test"
    assert per_trial["accuracy"] == pytest.approx(float((trials.predicted == trials.y).mean()))
    low, high = summary["per_trial_accuracy_95"]
    assert low <= per_trial["accuracy"] <= high and high - low > 0.2  # five trials say little
    assert (out / "novel_objects.md").read_text().count("|") > 10
    validation = run_graspal("evaluate", str(trained), str(collected), "--split", "val", "--out", str(out), cwd=tmp_path)
    assert validation.returncode == 0 and "on the validation objects of" in validation.stdout
    assert json.loads((out / "evaluate.json").read_text())["split"] == "val" and (out / "val_objects.md").is_file()


@pytest.mark.parametrize(("args", "message"), [
    (["{empty}", "{collected}"], "no best.ckpt"),
    (["{trained}", "{empty}"], "no test.npz"),
    (["{trained}", "{collected}", "-k", "0"], "-k=0: expected a positive number"),
])
def test_bad_input_gets_one_line_naming_it(trained: Path, collected: Path, tmp_path: Path, args: list[str],
                                           message: str) -> None:
    paths = {"trained": trained, "collected": collected, "empty": tmp_path}
    result = run_graspal("evaluate", *(a.format(**paths) for a in args), cwd=tmp_path)
    assert result.returncode == 2 and message in result.stderr and len(result.stderr.strip().splitlines()) == 1
