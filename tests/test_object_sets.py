"""The benchmark's object sets: novel objects never seen in training, and the trial's pre-grasp frames."""

from __future__ import annotations

import numpy as np
import pytest

from graspal.app.stages.collect import trial_split
from graspal.backends.pybullet.backend import PybulletBackend
from graspal.backends.pybullet.catalog import CATALOG, TARGETS
from graspal.backends.pybullet.config import SceneConfig
from graspal.backends.pybullet.families import FAMILY_TRAIN, LOW_EDGE, NARROW, TEST, VALIDATION
from graspal.backends.pybullet.objects import DISTRACTORS, NEAR
from graspal.backends.pybullet.scene import SceneSampler
from graspal.control.goals import mirrored_goal
from graspal.control.programs import Grasp
from graspal.core.errors import ConfigError
from graspal.core.trial import NOVEL_SPLITS, SPLITS


def meshes(specs) -> set[str]:
    return {s.mesh for s in specs}


def test_no_novel_mesh_is_among_the_training_objects_or_distractors() -> None:
    seen = meshes(TARGETS["train"]) | meshes(DISTRACTORS)
    assert not meshes(TARGETS["val"]) & seen and not meshes(TARGETS["test"]) & seen
    assert not meshes(TARGETS["val"]) & meshes(TARGETS["test"])  # the sealed set shares nothing with validation
    assert meshes(NEAR) & meshes(TARGETS["train"])  # the near twins do: they are reported as such, apart
    names = [s.name for split in SPLITS for s in TARGETS[split]]
    assert len(names) == len(set(names)) == len(CATALOG)


def test_each_novel_family_has_both_outcomes_expected() -> None:
    for split in ("val", "test"):
        causes = [s.cause for s in TARGETS[split]]
        assert causes.count("") >= len(causes) / 2 and len(causes) - causes.count("") >= 3, split


CAUSES = {(True, True): "too small", (True, False): "too low", (False, True): "too narrow", (False, False): ""}


def test_each_family_objects_expected_cause_follows_from_its_upright_box() -> None:
    """families.py's rule: lower than LOW_EDGE is too low, narrower across (its narrower horizontal extent) than
    NARROW too narrow, both too small; the hundred causes typed in it agree with their sizes."""
    blobs = (*FAMILY_TRAIN, *VALIDATION, *TEST)
    for spec in blobs:
        x, y, z = spec.upright_extents()
        assert spec.cause == CAUSES[(z < LOW_EDGE, min(x, y) < NARROW)], spec.name
    assert len(blobs) == 100 and len({s.cause for s in blobs}) == 4  # every cause occurs


def test_the_default_scenes_draw_each_split_from_its_own_set() -> None:
    sampler = SceneSampler(SceneConfig())
    for split in SPLITS:
        names = {sampler.sample(np.random.default_rng(seed), split)[0].spec.name for seed in range(40)}
        assert names <= {s.name for s in TARGETS[split]} and len(names) >= 5, split


def test_a_novel_object_among_the_training_objects_is_refused() -> None:
    with pytest.raises(ConfigError, match="test_objects"):
        SceneConfig(test_objects=[TARGETS["train"][0].name])
    with pytest.raises(ConfigError, match="test_objects"):
        SceneConfig(test_objects=[TARGETS["val"][0].name])  # validation and test share no object


def test_the_novel_trials_take_the_novel_splits_in_turn() -> None:
    splits = [trial_split(i, 0.375) for i in range(360)]
    assert splits.count("train") == 225 and all(splits.count(s) == 45 for s in NOVEL_SPLITS)
    assert [trial_split(i, 0.5, ["test"]) for i in range(4)] == ["train", "test", "train", "test"]


class Recording:
    """The robot of a trial, recording the order in which depth images are taken and commands given."""

    def __init__(self, robot) -> None:
        self.robot, self.events = robot, []
        self._depth, self._command = robot.depth, robot.command_arm
        robot.depth = self.depth
        robot.command_arm = self.command_arm

    def depth(self):
        self.events.append("depth")
        return self._depth()

    def command_arm(self, hand, q):
        self.events.append("command")
        return self._command(hand, q)


def test_the_pregrasp_frames_precede_the_first_controller_command() -> None:
    scenes = SceneConfig(train_distractors=[0, 0], target_x=[0.34, 0.34], target_y=[0.0, 0.0])
    backend = PybulletBackend(PybulletBackend.Config(scenes=scenes, pregrasp_frames=4))
    backend.start(0)
    try:
        backend.new_scene(3, "test")
        robot = backend.rewind()
        recording = Recording(robot)
        backend.rewind = lambda: robot  # execute() rewinds; keep the instrumented robot
        trial = backend.execute(mirrored_goal(0.34, 0.30, 0.15, 10.0), Grasp(Grasp.Config()), 0)
    finally:
        backend.stop()
    assert recording.events[:4] == ["depth"] * 4 and "command" in recording.events
    first_command = recording.events.index("command")
    pre = [f for f in trial.frames if f.pregrasp]
    assert len(pre) == 4 and trial.frames[:4] == pre and first_command >= 4
    assert all(f.t == 0.0 and np.array_equal(f.joints, pre[0].joints) for f in pre)  # the robot still
    assert len({f.depth.tobytes() for f in pre}) == 4  # each its own draw of the sensor's noise
    assert not np.array_equal(trial.frames[-1].joints, pre[0].joints)  # then the program moved the robot
