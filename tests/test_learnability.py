"""`graspal learnability`: the privileged ceiling and label repeatability of a collected run, real physics."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from graspal.diagnostics.ceiling import ceiling
from graspal.diagnostics.features import GEOMETRY, Features, yaw_of
from conftest import run_graspal


def test_the_command_prints_the_ceiling_and_the_repeatability_of_a_run(collected: Path, tmp_path: Path) -> None:
    out = tmp_path / "learn"
    done = run_graspal("learnability", str(collected), "--replays", "2", "--replay-trials", "3", "--out", str(out),
                       cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "Privileged ceiling" in done.stdout and "Repeatability (3 trials × 2 replays" in done.stdout
    report = json.loads((out / "learnability.json").read_text())
    (row,) = report["ceiling"]
    assert row["train_trials"] == 30 and 0.0 <= row["held_out"] <= 1.0 and 0.0 <= row["novel"] <= 1.0
    replays = report["repeatability"]["replays"]
    assert len(replays) == 3 and all(len(r["replayed"]) == 2 for r in replays)
    assert 0.0 <= report["repeatability"]["agreement"] <= 1.0
    assert (out / "learnability.md").read_text().startswith("# Learnability of the labels")


def test_bad_input_gets_one_line_naming_it(collected: Path, tmp_path: Path) -> None:
    done = run_graspal("learnability", str(tmp_path), cwd=tmp_path)
    assert done.returncode == 2 and "no collect/ directory" in done.stderr and "Traceback" not in done.stderr
    done = run_graspal("learnability", str(collected), "--replays", "-1", cwd=tmp_path)
    assert done.returncode == 2 and "--replays=-1" in done.stderr and "Traceback" not in done.stderr


def test_the_ceiling_learns_a_rule_of_the_geometry() -> None:
    """γ = 1 exactly when the goal lies below the object's top: the classifier finds it, the base rate does not."""
    rng = np.random.default_rng(0)
    n = 300
    geometry = rng.uniform(-1, 1, size=(n, len(GEOMETRY)))
    y = (geometry[:, GEOMETRY.index("goal_dz")] < 0).astype(np.int64)
    split = np.where(np.arange(n) < 240, "train", "test")
    c = ceiling(Features(geometry, np.full(n, "box"), y, split, np.arange(n)))
    assert c.held_out > 0.9 and c.novel > 0.9 and c.held_out_base < 0.7


def test_yaw_of_a_quaternion() -> None:
    assert abs(yaw_of((0.0, 0.0, np.sin(0.3), np.cos(0.3))) - 0.6) < 1e-12
