"""`graspal learnability`: the geometry baseline and label repeatability of a collected run, real physics."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import pybullet as p
from graspal.core.trial import Goal
from graspal.diagnostics.features import GEOMETRY, Features, paddle_overlap, yaw_of
from graspal.diagnostics.geometry_baseline import geometry_baseline
from graspal.diagnostics.overlap import outcome_by_overlap, whole_paddle_by_target
from graspal.robot.model import HAND_LINK, HANDS, URDF, paddle_extents
from conftest import run_graspal


def test_the_command_prints_the_geometry_baseline_and_the_label_repeatability(collected: Path, tmp_path: Path) -> None:
    out = tmp_path / "learn"
    done = run_graspal("learnability", str(collected), "--replays", "2", "--replay-trials", "3", "--out", str(out),
                       cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "Geometry baseline" in done.stdout and "Repeatability (3 trials × 2 replays" in done.stdout
    assert "ceiling" not in done.stdout.lower()
    report = json.loads((out / "learnability.json").read_text())
    (row,) = report["geometry_baseline"]
    assert row["train_trials"] == 25 and 0.0 <= row["held_out"] <= 1.0 and 0.0 <= row["novel"] <= 1.0
    replays = report["repeatability"]["replays"]
    assert len(replays) == 3 and all(len(r["replayed"]) == 2 for r in replays)
    assert 0.0 <= report["repeatability"]["agreement"] <= 1.0
    assert (out / "learnability.md").read_text().startswith("# Learnability of the labels")
    assert "paddles' overlap" in done.stdout and "with whole paddles against it" in done.stdout
    bands = report["overlap"]
    assert sum(b["trials"] for b in bands) == 25 and bands[0]["low"] is None and bands[-1]["high"] is None
    assert sum(w["trials"] for w in report["whole_paddle"]) == bands[-1]["trials"]


def test_bad_input_gets_one_line_naming_it(collected: Path, tmp_path: Path) -> None:
    done = run_graspal("learnability", str(tmp_path), cwd=tmp_path)
    assert done.returncode == 2 and "no collect/ directory" in done.stderr and "Traceback" not in done.stderr
    done = run_graspal("learnability", str(collected), "--replays", "-1", cwd=tmp_path)
    assert done.returncode == 2 and "--replays=-1" in done.stderr and "Traceback" not in done.stderr


def test_the_geometry_baseline_learns_a_rule_of_the_geometry() -> None:
    """γ = 1 exactly when the goal lies below the object's top: the classifier finds it, the base rate does not."""
    rng = np.random.default_rng(0)
    n = 300
    geometry = rng.uniform(-1, 1, size=(n, len(GEOMETRY)))
    y = (geometry[:, GEOMETRY.index("goal_dz")] < 0).astype(np.int64)
    split = np.where(np.arange(n) < 240, "train", "val")
    c = geometry_baseline(Features(geometry, np.full(n, "box"), y, split, np.arange(n)))
    assert c.held_out > 0.9 and c.novel > 0.9 and c.held_out_base < 0.7


def test_yaw_of_a_quaternion() -> None:
    assert abs(yaw_of((0.0, 0.0, np.sin(0.3), np.cos(0.3))) - 0.6) < 1e-12


def test_the_paddle_is_the_urdf_hands_collision_box() -> None:
    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(URDF), useFixedBase=True, physicsClientId=client)
        links = {p.getJointInfo(body, j, physicsClientId=client)[12].decode(): j
                 for j in range(p.getNumJoints(body, physicsClientId=client))}
        for hand in HANDS:
            (shape,) = p.getCollisionShapeData(body, links[HAND_LINK[hand]], physicsClientId=client)
            assert shape[2] == p.GEOM_BOX and np.allclose(shape[3], paddle_extents())
    finally:
        p.disconnect(client)


def test_paddle_overlap_is_the_share_of_the_paddles_facing_the_target() -> None:
    length = paddle_extents()[0]
    goal = Goal((0.34, 0.3, 0.15), (0.34, -0.3, 0.15), 10.0)
    assert paddle_overlap(goal, 0.34, 0.30) == 1.0  # the whole paddle faces a wide target
    assert abs(paddle_overlap(goal, 0.34 + 0.15, 0.30) - 0.5) < 1e-9  # the target's edge under the paddle's centre
    assert abs(paddle_overlap(goal, 0.34 + 0.15 + length, 0.30) + 0.5) < 1e-9  # a gap of half a paddle
    uneven = Goal((0.34, 0.3, 0.15), (0.34 + length / 2, -0.3, 0.15), 10.0)  # the smaller hand's share counts
    assert abs(paddle_overlap(uneven, 0.34 - 0.15, 0.30)) < 1e-9  # left: half faces it, right: none
    assert np.isnan(paddle_overlap(goal, 0.34, float("nan")))


def test_the_outcome_is_counted_per_band_of_overlap_on_training_trials() -> None:
    overlap = np.array([-0.3, 0.1, 0.1, 0.5, 1.0, 1.0, 1.0, np.nan, 1.0])
    geometry = np.zeros((len(overlap), len(GEOMETRY)))
    geometry[:, GEOMETRY.index("paddle_overlap")] = overlap
    y = np.array([0, 0, 1, 1, 1, 1, 0, 1, 1])
    split = np.array(["train"] * 8 + ["val"])  # the validation-object trial is left out
    names = np.array(["box", "box", "box", "box", "box", "ball", "ball", "box", "box"])
    data = Features(geometry, names, y, split, np.arange(len(y)))
    bands = {b.name: (b.trials, b.converged) for b in outcome_by_overlap(data)}
    assert bands["none (a gap)"] == (1, 0.0) and bands["0 – 0.2"] == (2, 0.5) and bands["0.4 – 0.6"] == (1, 1.0)
    assert bands["whole paddle"] == (3, 2 / 3) and np.isnan(bands["0.8 – 1"][1])
    assert whole_paddle_by_target(data) == [("ball", 2, 0.5), ("box", 1, 1.0)]
