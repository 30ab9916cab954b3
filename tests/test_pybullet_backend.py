"""The pybullet backend with real physics: outcomes, recording, determinism, the label balance."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from graspal.backends.base import LiveBackend
from graspal.backends.pybullet.backend import PybulletBackend
from graspal.backends.pybullet.catalog import CATALOG, TARGETS
from graspal.backends.pybullet.config import RobotConfig
from graspal.backends.pybullet.objects import CAUSES, DISTRACTORS, NEAR, TRAINING, ObjectSpec
from graspal.backends.pybullet.scene import Placement, SceneSampler
from graspal.control.compress import Compress
from graspal.control.goals import mirrored_goal
from graspal.control.programs import Grasp
from graspal.core.errors import ConfigError
from graspal.core.trial import ControllerState, Trial

C, Q, U = ControllerState.CONVERGED, ControllerState.QUIESCENT, ControllerState.UNDEFINED
TARGET_X = 0.34  # the single-object scenes put their target here, at y = 0


def single_object(train: str = "box", test: str = "marker", y: float = 0.0, **changes) -> PybulletBackend.Config:
    """Scenes of one target at (TARGET_X, y), no distractors (split "test" holds ``test``)."""
    others = [s.name for s in NEAR if s.name not in (train, test)][:1]
    scenes = SceneSampler.Config(train_objects=[train], val_objects=[TARGETS["val"][0].name], test_objects=[test],
                                 near_objects=others, train_distractors=[0, 0],
                                 test_distractors=[0, 0], target_x=[TARGET_X, TARGET_X], target_y=[y, y])
    return PybulletBackend.Config(scenes=scenes, **changes)


@pytest.fixture(scope="module")
def backend():
    b = PybulletBackend(single_object())
    b.start(0)
    yield b
    b.stop()


@pytest.fixture(scope="module")
def grasp() -> Grasp:
    return Grasp(Grasp.Config())


def trial(backend: PybulletBackend, grasp: Grasp, seed: int, split: str, z: float, x: float = TARGET_X) -> Trial:
    backend.new_scene(seed, split)
    return backend.execute(mirrored_goal(x, 0.30, z, 10.0), grasp, seed)


def fingerprint(t: Trial) -> tuple:
    """Every recorded number of a trial, as bytes where arrays are involved."""
    return (t.outcome, t.reason, t.seed, t.goal, t.camera.K.tobytes(), t.camera.robot_T_camera.tobytes(),
            [(o.name, o.position, o.orientation, o.role, o.size) for o in t.objects], t.contacts,
            [(k, v.t, v.phi, v.phidot, v.state) for k, v in t.traces.items()],
            [(f.t, f.depth.tobytes(), f.head_angle, f.joints.tobytes(), f.controller, f.state,
              [(name, pose.tobytes()) for name, pose in f.poses.items()]) for f in t.frames])


def test_is_a_live_backend(backend) -> None:
    assert isinstance(backend, LiveBackend)


def test_a_goal_straddling_a_graspable_box_converges(backend, grasp) -> None:
    t = trial(backend, grasp, 1, "train", z=0.18)
    assert t.outcome is C and t.label == 1, t.reason
    assert list(t.traces) == ["reach", "compress"]
    forces = np.array(t.contacts)[-5:, 1:]
    assert np.all(np.abs(forces - 10.0) < 2.0)  # both hands press with about F_ref at the end


def test_a_goal_in_empty_space_quiesces(backend, grasp) -> None:
    t = trial(backend, grasp, 1, "train", z=0.5)  # above the 0.36 m box: the hands close on nothing
    assert t.outcome is Q and t.label == 0
    assert "safety stop" in t.reason and "min_separation" in t.reason
    assert max(f for _, fl, fr in t.contacts for f in (fl, fr)) < 0.5


def test_a_non_graspable_novel_object_quiesces(backend, grasp) -> None:
    t = trial(backend, grasp, 2, "test", z=0.1)  # the marker, lying: lower and narrower than the paddles
    assert t.split == "test" and t.objects[0].name == "marker" and t.objects[0].role == "target"
    assert t.outcome is Q and t.label == 0, t.reason


def test_an_unreachable_goal_is_undefined_with_a_reason(backend, grasp) -> None:
    t = trial(backend, grasp, 1, "train", z=0.2, x=1.2)
    assert t.outcome is U and t.label is None
    assert "outside the workspace" in t.reason
    assert list(t.traces) == ["reach"] and t.traces["reach"].state == [U]


def test_a_trial_records_frames_traces_contacts_and_the_scene(backend, grasp) -> None:
    t = trial(backend, grasp, 3, "train", z=0.2)
    steps = sum(len(tr.t) for tr in t.traces.values())
    assert len(t.contacts) == steps
    end = t.traces["compress"].t[-1]
    times = [f.t for f in t.frames]
    assert times == sorted(times) and times[0] == 0.0
    on_the_clock = [x for x in times if abs(x * 10 - round(x * 10)) < 1e-6]
    assert len(on_the_clock) >= int(end * 10)  # 10 Hz of simulated time
    changes = [(f.controller, f.state) for f in t.frames]
    for name in ("reach", "compress"):
        assert (name, C) in changes or (name, Q) in changes  # a frame at each terminal state
    f = t.frames[0]
    assert f.depth.shape == (120, 160) and f.depth.dtype == np.float32
    assert np.isnan(f.depth).any() and 0.3 < np.nanmin(f.depth) and np.nanmax(f.depth) < 3.6
    assert f.joints.shape == (len(t.joint_names),) and f.head_angle == pytest.approx(t.frames[-1].head_angle)
    assert 0.85 <= f.head_angle <= 1.15
    assert t.camera.width == 160 and t.camera.height == 120
    assert t.camera.K[0, 0] == pytest.approx(60 / np.tan(np.radians(22.5)))
    assert t.camera.robot_T_camera[2, 3] > 0.7  # the head's camera looks down from above the arms


def test_new_scene_observes_depth_in_metres_with_missing_pixels(backend) -> None:
    obs = backend.new_scene(4, "train")
    assert obs.depth.shape == (120, 160) and obs.depth.dtype == np.float32
    assert 0.0 < np.isnan(obs.depth).mean() < 0.5
    assert 0.3 < np.nanmedian(obs.depth) < 2.0 and 0.85 <= obs.head_angle <= 1.15


def test_the_same_seed_gives_the_same_trial_bit_for_bit(backend, grasp) -> None:
    goal = mirrored_goal(TARGET_X, 0.30, 0.2, 10.0)
    backend.new_scene(5, "train")
    first = fingerprint(backend.execute(goal, grasp, 0))
    assert fingerprint(backend.execute(goal, grasp, 0)) == first  # rerun from the snapshot
    backend.new_scene(6, "test")
    backend.execute(goal, grasp, 0)
    backend.new_scene(5, "train")
    assert fingerprint(backend.execute(goal, grasp, 0)) == first  # after another scene and trial
    fresh = PybulletBackend(single_object())
    fresh.start(1)
    fresh.new_scene(5, "train")
    assert fingerprint(fresh.execute(goal, Grasp(Grasp.Config()), 0)) == first  # another process's client
    fresh.stop()


def test_a_scene_thrown_out_of_bounds_ends_undefined_not_in_a_crash(grasp) -> None:
    b = PybulletBackend(single_object(bounds=[-0.5, 0.2, -1.5, 1.5, -0.2, 2.0]))  # x beyond 0.2 m is "out"
    b.start(0)
    b.new_scene(1, "train")
    t = b.execute(mirrored_goal(TARGET_X, 0.30, 0.2, 10.0), grasp, 0)
    b.stop()
    assert t.outcome is U and "thrown out of the workspace" in t.reason


def test_000s_goal_distribution_over_training_scenes_gives_both_outcomes_often(grasp) -> None:
    """Over the training targets (the distractors among them, each failing for its cause) about 40% of the
    trials converge (the main job's 225: 41% of their samples); 60 trials lie within three standard errors."""
    b = PybulletBackend(PybulletBackend.Config())
    b.start(0)
    rng = np.random.default_rng(0)
    outcomes = Counter()
    targets = set()
    for seed in range(60):
        b.new_scene(seed, "train")
        t = b.execute(b.sample_goal(rng), grasp, seed)
        outcomes[t.outcome] += 1
        targets.add(t.objects[0].name)
    b.stop()
    assert outcomes[U] == 0
    assert 0.2 <= outcomes[C] / 60 <= 0.6, outcomes
    assert len(targets) >= 10  # the scenes vary their target over the training set
    assert targets & {s.name for s in DISTRACTORS}  # the distractors are targets too


def test_config_rejects_overlapping_object_sets() -> None:
    with pytest.raises(ConfigError, match="test_objects"):
        SceneSampler.Config(train_objects=["box"], test_objects=["box"])
    with pytest.raises(ConfigError, match="train_objects"):
        SceneSampler.Config(train_objects=["no_such_object"])
    with pytest.raises(ConfigError, match="control_hz"):
        PybulletBackend.Config(control_hz=7)


def test_the_paddles_take_their_friction_from_the_config() -> None:
    config = single_object(robot=RobotConfig(pad_friction=2.0, pad_spinning_friction=0.05, pad_rolling_friction=0.01))
    b = PybulletBackend(config)
    b.start(0)
    b.new_scene(1, "train")
    for link in b.robot.hand_link.values():
        info = b.client.getDynamicsInfo(b.robot.body, link)
        assert (info[1], info[6], info[7]) == pytest.approx((2.0, 0.01, 0.05))  # lateral, rolling, spinning
    b.stop()
    with pytest.raises(ConfigError, match="pad_spinning_friction"):
        RobotConfig(pad_spinning_friction=-0.1)


def test_a_scene_settles_until_its_objects_are_still_before_its_snapshot() -> None:
    """Distractors dropped on top of others are still falling after settle_s; the snapshot waits for them."""
    scenes = SceneSampler.Config(target_x=[0.15, 0.65], target_y=[-0.1, 0.1])
    settled = {}  # (speed at the snapshot, seconds settled) per scene
    for limit in (0.3, 2.0):
        b = PybulletBackend(PybulletBackend.Config(scenes=scenes, settle_s=0.3, settle_max_s=limit))
        b.start(0)
        settled[limit] = [(b.new_scene(seed, "train") and b.objects.speed(), b.robot.time()) for seed in range(20)]
        b.stop()
    moving = [seed for seed, (v, _) in enumerate(settled[0.3]) if v > 0.05]
    assert len(moving) >= 3  # without waiting, objects still move at the snapshot
    assert all(v < 0.01 or t == pytest.approx(2.0) for v, t in settled[2.0])  # still, or waited settle_max_s
    assert sum(settled[2.0][seed][0] < 0.01 for seed in moving) > len(moving) / 2  # most come to rest
    with pytest.raises(ConfigError, match="settle_max_s"):
        PybulletBackend.Config(settle_s=1.0, settle_max_s=0.5)


WONG2016_Z = 0.15  # the wong2016 preset's fixed grasp height (conf/app/experiment/wong2016.yaml)


@pytest.mark.parametrize("y", [0.0, 0.06, -0.075], ids=["centred", "nearer-left", "nearer-right"])
@pytest.mark.parametrize("spec", [s for s in NEAR if not s.graspable], ids=lambda s: s.name)
def test_each_non_graspable_novel_object_fails_for_its_stated_cause(spec, y, grasp) -> None:
    """Between the hands at the wong2016 grasp height, centred or nearer one paddle (where the first to
    touch it may tip it against the other: an upright marker wedged there), each fails the way its cause says."""
    b = PybulletBackend(single_object(test=spec.name, y=y))
    b.start(0)
    try:
        for seed in range(3):  # three yaws
            t = trial(b, grasp, seed, "test", z=WONG2016_Z)
            assert t.label == 0, (spec.name, t.reason)
            height, width = spec.upright_extents()[2], min(spec.size[:2])
            paddle_low = WONG2016_Z - 0.06  # the paddles are 0.12 m tall (graspal/robot/assets/ubot.urdf)
            if spec.cause in ("too low", "too small"):
                assert height < paddle_low
            if spec.cause in ("too narrow", "too small"):
                assert width < Compress.Config().min_separation
            # the hands close on nothing they can squeeze: a safety stop at min_separation or no grip force
            pressed = max(min(fl, fr) for _, fl, fr in t.contacts)
            assert "min_separation" in t.reason or pressed < 5.0, (spec.name, t.reason, pressed)
    finally:
        b.stop()


def test_every_object_states_a_depth_visible_cause_exactly_when_not_graspable() -> None:
    for spec in CATALOG.values():
        assert bool(spec.cause) != spec.graspable and (not spec.cause or spec.cause in CAUSES), spec.name
    assert sum(not s.graspable for s in NEAR) >= 0.4 * len(NEAR)
    assert not {s.name for s in NEAR} & {s.name for s in TRAINING}
    with pytest.raises(ValueError, match="cause"):
        ObjectSpec("x", "cube.obj", (0.1, 0.1, 0.1), 0.1, False)


def test_a_graspable_box_outcome_repeats_under_replay(grasp) -> None:
    """The same scene and goal, objects jittered by 3 mm and 0.03 rad: the same γ each time."""
    b = PybulletBackend(single_object())
    b.start(0)
    try:
        rng = np.random.default_rng(0)
        goal = mirrored_goal(TARGET_X, 0.30, 0.18, 10.0)
        labels = []
        for _ in range(4):
            b.replay_scene(1, "train", rng, 0.003, 0.03)
            labels.append(b.execute(goal, grasp, 1).label)
        positions = {round(o.position[0], 4) for o in b.scene_objects}
        assert labels == [1, 1, 1, 1]
        b.replay_scene(1, "train", rng, 0.003, 0.03)
        assert {round(o.position[0], 4) for o in b.scene_objects} != positions  # the jitter moved the box
    finally:
        b.stop()


def test_the_mirrored_scene_shows_the_mirrored_image_and_ends_in_the_same_state(grasp) -> None:
    """What train.mirror assumes: the robot, its camera and its mirrored goals are symmetric about y = 0, so
    the box at (x, −y, −yaw) is seen as the image of (x, y, yaw) flipped left to right, with the same γ."""
    b = PybulletBackend(single_object())
    b.start(0)
    try:
        box, head = CATALOG["box"], 1.0
        for (x, y, yaw), z in [((0.34, 0.04, 0.5), 0.18), ((0.34, 0.09, 0.3), 0.18), ((0.42, 0.02, 1.1), 0.45)]:
            images, labels = [], []
            for side in (1.0, -1.0):
                b._settle([Placement(box, np.array([x, side * y, 0.0]), side * yaw, "target")], head, 0, "train")
                images.append(b.robot.camera_model.render())
                labels.append(b.execute(mirrored_goal(TARGET_X, 0.30, z, 10.0), grasp, 0).label)
            seen, flipped = images[0], images[1][:, ::-1]
            # equal but for where the rasteriser puts a depth edge: within one pixel of the same place
            error = np.min([np.abs(seen - np.roll(flipped, shift, axis=1)) for shift in (-1, 0, 1)], axis=0)
            assert np.median(np.abs(seen - flipped)) < 1e-4 and np.mean(error < 0.01) > 0.999
            assert labels[0] == labels[1] and labels[0] is not None
        assert labels[-1] == 0  # the last goal is above the box: one outcome of each kind was compared
    finally:
        b.stop()
