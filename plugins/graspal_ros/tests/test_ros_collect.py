"""`graspal +backend=ros` as a user runs it, against a real roscore and the real driver process: the unchanged
collect stage records trials through ROS whose labels agree with +backend=pybullet's, and the faults."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from graspal_ros.launch import DriverProcess, Roscore, free_port, ros_missing

from graspal.backends.dataset import DatasetBackend
from graspal.recording import read_trials, scan

MISSING = ros_missing()
pytestmark = [pytest.mark.ros, pytest.mark.skipif(bool(MISSING), reason=f"needs ROS 1: {MISSING}")]
GRASPAL = str(Path(sys.executable).with_name("graspal"))


def graspal(*args: str, env: dict[str, str]) -> tuple[list[str], dict[str, str]]:
    """The `graspal` command line and its environment, as a user runs it."""
    return [GRASPAL, *args], {**os.environ, **env, "PYTHONUNBUFFERED": "1"}


def run(*args: str, env: dict[str, str], timeout: float = 120) -> subprocess.CompletedProcess:
    argv, full = graspal(*args, env=env)
    return subprocess.run(argv, env=full, capture_output=True, text=True, timeout=timeout, check=False)


@pytest.mark.alone  # the driver's state answers timed to the second
def test_collect_over_ros_agrees_with_pybullet(driver: DriverProcess, roscore: Roscore, plugin_path: Path,
                                               tmp_path: Path) -> None:
    common = ("stages=[collect]", "collect.trials=3")
    over_ros = run("+backend=ros", *common, f"hydra.run.dir={tmp_path / 'ros'}",
                   env={**roscore.env, "PYTHONPATH": str(plugin_path)})
    assert over_ros.returncode == 0, over_ros.stderr
    in_sim = run("+backend=pybullet", *common, f"hydra.run.dir={tmp_path / 'sim'}", env={})
    assert in_sim.returncode == 0, in_sim.stderr
    ros_trials, sim_trials = (sorted(DatasetBackend(DatasetBackend.Config(path=str(tmp_path / run))).trials(),
                                     key=lambda t: t.trial_id) for run in ("ros", "sim"))  # sim: one shard per core
    assert [t.trial_id for t in ros_trials] == [0, 1, 2]
    for ours, sims in zip(ros_trials, sim_trials):
        assert (ours.seed, ours.split, ours.goal, ours.objects) == (sims.seed, sims.split, sims.goal, sims.objects)
        assert ours.outcome == sims.outcome and ours.label == sims.label, (ours.reason, sims.reason)
        assert {k: len(v.t) for k, v in ours.traces.items()} == {k: len(v.t) for k, v in sims.traces.items()}
        for name, trace in ours.traces.items():  # same control steps; φ from the bridge's own kinematics
            np.testing.assert_allclose(trace.phi, sims.traces[name].phi, atol=1e-3)
            assert trace.state == sims.traces[name].state
        assert [f.t for f in ours.frames] == pytest.approx([f.t for f in sims.frames], abs=1e-9)
        np.testing.assert_array_equal(ours.frames[0].depth, sims.frames[0].depth)  # the same first sensor frame
        np.testing.assert_allclose(ours.camera.robot_T_camera, sims.camera.robot_T_camera, atol=1e-6)
        for mine, theirs in zip(ours.frames, sims.frames):  # the frames' transforms, recorded and read back
            assert list(mine.poses) == list(theirs.poses) and len(mine.poses) == 4
            for name, pose in mine.poses.items():
                np.testing.assert_allclose(pose, theirs.poses[name], atol=1e-3)
        assert ours.joint_names == sims.joint_names
    assert {t.label for t in ros_trials} == {0, 1}  # both outcomes occur among the three


@pytest.mark.alone  # the driver's state answers timed to the second
def test_killed_driver_discards_the_trial_and_keeps_the_finished_ones(roscore: Roscore, plugin_path: Path,
                                                                      tmp_path: Path) -> None:
    shard = tmp_path / "collect" / "shard-0.mcap"
    argv, env = graspal("+backend=ros", "stages=[collect]", "collect.trials=3", "backend.robot.scene_timeout_s=3",
                        f"hydra.run.dir={tmp_path}", env={**roscore.env, "PYTHONPATH": str(plugin_path)})
    with DriverProcess(roscore.env, ["lockstep=true"]) as robot:
        collect = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 60
        while not (shard.exists() and scan(shard).trial_ids) and collect.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.5)  # into the next trial (each takes over a second at 40 Hz)
        robot.kill()
        _, stderr = collect.communicate(timeout=60)
    assert collect.returncode == 2, stderr
    kept = scan(shard)
    assert kept.complete and len(kept.trial_ids) in (1, 2)  # closed cleanly, holding only finished trials
    lost = len(kept.trial_ids)  # the trial the driver died in
    assert re.search(rf"graspal: trial {lost} \(seed \d+\) discarded: backend.robot.topics.joint_states='/joint_states': "
                     r"no new state .* within backend.robot.state_timeout_s=1.0: the robot stopped answering", stderr), stderr
    trials = list(read_trials(shard))
    assert [t.trial_id for t in trials] == list(range(len(trials)))
    assert all(t.outcome.terminal and t.frames for t in trials)
    assert json.loads((tmp_path / "manifest.json").read_text())["stages"]["collect"]["status"] == "failed"


def test_no_roscore_is_a_clear_error(plugin_path: Path, tmp_path: Path) -> None:
    uri = f"http://localhost:{free_port()}"
    result = run("+backend=ros", f"backend.master_uri={uri}", "stages=[collect]", "collect.trials=1",
                 f"hydra.run.dir={tmp_path}", env={"PYTHONPATH": str(plugin_path)}, timeout=60)
    assert result.returncode == 2
    assert f"graspal: backend.master_uri={uri!r}: no ROS master answers there" in result.stderr, result.stderr
