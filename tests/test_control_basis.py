"""The Control Basis core and the controllers on a kinematic bimanual arm model (no physics)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from graspal.control.basis import PotentialRate, Termination, descend, pseudoinverse
from graspal.control.compress import Compress
from graspal.control.goals import GoalSampler, mirrored_goal
from graspal.control.programs import Grasp
from graspal.control.reach import Reach
from graspal.core.errors import ConfigError
from graspal.core.trial import Camera, ControllerState

L1 = L2 = 0.36  # link lengths of the model arm, m
SHOULDER = {"left": np.array([0.0, 0.36, 0.55]), "right": np.array([0.0, -0.36, 0.55])}


def hand_position(shoulder: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Forward kinematics of a roll-pitch-pitch arm: R_x(q0) applied to the planar pitch-pitch chain."""
    planar = np.array([L1 * math.cos(q[1]) + L2 * math.cos(q[1] + q[2]), 0.0,
                       -(L1 * math.sin(q[1]) + L2 * math.sin(q[1] + q[2]))])
    c, s = math.cos(q[0]), math.sin(q[0])
    return shoulder + np.array([planar[0], -s * planar[2], c * planar[2]])


class KinematicRobot:
    """Two ideal position-servoed 3-joint arms: each step, the joints reach their commanded angles."""

    hands = ("left", "right")
    dt = 0.025

    def __init__(self, q: dict[str, np.ndarray] | None = None) -> None:
        self.q = q or {h: np.array([0.0, 0.2, 1.6]) for h in self.hands}
        self.command = {h: v.copy() for h, v in self.q.items()}
        self.joint_names = [f"{h}_{j}" for h in self.hands for j in ("roll", "pitch", "elbow")]
        self.steps = 0

    def time(self) -> float:
        return self.steps * self.dt

    def endpoint(self, hand: str) -> np.ndarray:
        return hand_position(SHOULDER[hand], self.q[hand])

    def jacobian(self, hand: str) -> np.ndarray:
        eps = 1e-6
        cols = [(hand_position(SHOULDER[hand], self.q[hand] + eps * e) -
                 hand_position(SHOULDER[hand], self.q[hand] - eps * e)) / (2 * eps) for e in np.eye(3)]
        return np.stack(cols, axis=1)

    def arm_positions(self, hand: str) -> np.ndarray:
        return self.q[hand].copy()

    def arm_limits(self, hand: str) -> tuple[np.ndarray, np.ndarray]:
        return np.array([-1.75, -1.6, 0.0]), np.array([1.75, 2.0, 2.7])

    def command_arm(self, hand: str, q: np.ndarray) -> None:
        self.command[hand] = np.asarray(q, dtype=float).copy()

    def hand_force(self, hand: str) -> np.ndarray:
        return np.zeros(3)  # nothing to touch in this model

    def joint_positions(self) -> np.ndarray:
        return np.concatenate([self.q[h] for h in self.hands])

    def step(self) -> None:
        self.q = {h: v.copy() for h, v in self.command.items()}
        self.steps += 1

    def depth(self) -> np.ndarray:
        return np.full((120, 160), np.nan, dtype=np.float32)

    def camera(self) -> Camera:
        return Camera(160, 120, np.eye(3), np.eye(4))

    def head_angle(self) -> float:
        return 0.0

    def link_poses(self) -> dict[str, np.ndarray]:
        poses = {"head": np.eye(4), "camera": self.camera().robot_T_camera}
        for h in self.hands:
            poses[f"{h}_hand"] = np.eye(4)
            poses[f"{h}_hand"][:3, 3] = self.endpoint(h)
        return poses


def run(program, robot: KinematicRobot, goal, limit: int = 400):
    program.start(robot, goal)
    steps = []
    for _ in range(limit):
        steps.append(program.step(robot))
        if steps[-1].done:
            return steps
        robot.step()
    raise AssertionError("the program never terminated")


def test_pseudoinverse_is_moore_penrose_and_damping_bounds_the_step() -> None:
    rng = np.random.default_rng(0)
    J = rng.standard_normal((3, 5))
    Jp = pseudoinverse(J)
    assert np.allclose(J @ Jp @ J, J) and np.allclose(Jp @ J @ Jp, Jp)
    assert np.allclose(pseudoinverse(J, 1e-6), Jp, atol=1e-6)
    singular = np.array([[1.0, 0.0], [0.0, 1e-9]])
    phi = np.array([0.0, 1.0])
    assert np.linalg.norm(descend(phi, singular, 1.0)) > 1e8  # the plain pseudoinverse explodes
    assert np.linalg.norm(descend(phi, singular, 1.0, damping=0.05)) <= 1.0 / (2 * 0.05) + 1e-9


def test_pseudoinverse_step_reduces_the_potential_on_the_arm_model() -> None:
    robot = KinematicRobot()
    goal = np.array([0.38, 0.30, 0.20])
    errors = []
    for _ in range(30):
        error = robot.endpoint("left") - goal  # φ
        errors.append(np.linalg.norm(error))
        robot.command_arm("left", robot.arm_positions("left") + descend(error, robot.jacobian("left"), 0.5))
        robot.step()
    assert all(b < a for a, b in zip(errors, errors[1:]))
    assert errors[-1] < 1e-6 * errors[0]  # Δq = −k J# φ removes a fraction k per step


def test_potential_rate_is_a_filtered_finite_difference() -> None:
    rate = PotentialRate(tau=0.0, dt=0.1)
    assert rate.update(1.0) == 0.0 and rate.update(0.8) == pytest.approx(-2.0)
    smooth = PotentialRate(tau=0.1, dt=0.1)  # a = 1/2
    smooth.update(1.0)
    assert smooth.update(0.8) == pytest.approx(-1.0)
    assert smooth.update(0.8) == pytest.approx(-0.5)


def test_termination_waits_out_the_settling_time_then_applies_eq_1() -> None:
    rule = Termination(eps1=0.1, eps2=0.05, settle_s=0.2)
    assert rule.state(0.1, 0.0, 0.0) is ControllerState.TRANSIENT
    assert rule.state(0.2, 0.01, 0.05) is ControllerState.CONVERGED
    assert rule.state(0.2, 0.5, -0.05) is ControllerState.QUIESCENT
    assert rule.state(0.3, 0.01, 0.5) is ControllerState.TRANSIENT


def test_reach_converges_on_the_arm_model() -> None:
    robot = KinematicRobot()
    goal = mirrored_goal(0.34, 0.30, 0.25, 10.0)
    steps = run(Reach(Reach.Config()), robot, goal)
    assert steps[-1].state is ControllerState.CONVERGED and steps[-1].done
    assert all(s.state is ControllerState.TRANSIENT for s in steps[:-1])
    assert np.allclose(robot.endpoint("left"), goal.left, atol=0.02)
    assert np.allclose(robot.endpoint("right"), goal.right, atol=0.02)
    speeds = [abs(s.phidot) for s in steps]
    cap = Reach.Config().max_speed * math.sqrt(2)  # both hands at the speed cap
    assert 0.9 * cap < max(speeds) <= 1.001 * cap


def test_reach_is_undefined_outside_the_workspace() -> None:
    steps = run(Reach(Reach.Config()), KinematicRobot(), mirrored_goal(1.5, 0.3, 0.2, 10.0))
    assert len(steps) == 1 and steps[0].state is ControllerState.UNDEFINED and steps[0].done
    assert "outside the workspace" in steps[0].reason and math.isnan(steps[0].phi)
    crossed = run(Reach(Reach.Config()), KinematicRobot(), mirrored_goal(0.3, 0.02, 0.2, 10.0))
    assert crossed[0].state is ControllerState.UNDEFINED and "min_separation" in crossed[0].reason


def test_unreachable_goal_inside_the_box_quiesces_at_the_joint_limits() -> None:
    config = Reach.Config(workspace_hi=[2.0, 0.5, 0.65])
    steps = run(Reach(config), KinematicRobot(), mirrored_goal(1.5, 0.3, 0.2, 10.0))
    assert steps[-1].state is ControllerState.QUIESCENT and steps[-1].phi > 0.5


def test_compress_closes_empty_hands_until_the_safety_stop() -> None:
    robot = KinematicRobot()
    run(Reach(Reach.Config()), robot, mirrored_goal(0.34, 0.30, 0.25, 10.0))
    robot.step()
    steps = run(Compress(Compress.Config()), robot, mirrored_goal(0.34, 0.30, 0.25, 10.0))
    phis = [s.phi for s in steps]
    assert all(b < a for a, b in zip(phis[1:], phis[2:]))  # the open grip's pseudo-force falls
    assert steps[-1].state is ControllerState.QUIESCENT and "safety stop" in steps[-1].reason
    assert np.linalg.norm(robot.endpoint("left") - robot.endpoint("right")) < Compress.Config().min_separation + 0.03
    bad = run(Compress(Compress.Config()), KinematicRobot(), mirrored_goal(0.34, 0.30, 0.25, 0.0))
    assert bad[0].state is ControllerState.UNDEFINED and "goal.force" in bad[0].reason


def test_grasp_runs_reach_then_compress_and_ends_with_compress() -> None:
    program = Grasp(Grasp.Config())
    assert program.names == ("reach", "compress") and program.eps1 == Compress.Config().eps1
    steps = run(program, KinematicRobot(), mirrored_goal(0.34, 0.30, 0.25, 10.0))
    names = [s.controller for s in steps]
    switch = names.index("compress")
    assert set(names[:switch]) == {"reach"} and set(names[switch:]) == {"compress"}
    assert steps[switch - 1].state is ControllerState.CONVERGED and not steps[switch - 1].done
    assert steps[-1].done and steps[-1].state is ControllerState.QUIESCENT
    undefined = run(Grasp(Grasp.Config()), KinematicRobot(), mirrored_goal(2.0, 0.3, 0.2, 10.0))
    assert [s.controller for s in undefined] == ["reach"] and undefined[-1].state is ControllerState.UNDEFINED


def test_goal_sampler_follows_000_and_mirrors_the_right_hand() -> None:
    sampler = GoalSampler(GoalSampler.Config())
    goals = [sampler.sample(np.random.default_rng(7)) for _ in range(2)]
    assert goals[0] == goals[1]
    rng = np.random.default_rng(0)
    g = np.array([sampler.sample(rng).vector() for _ in range(500)])
    assert g[:, 0].min() >= 0.25 and g[:, 0].max() <= 0.43
    assert g[:, 1].min() >= 0.29 and g[:, 1].max() <= 0.31
    assert g[:, 2].min() >= 0.1 and g[:, 2].max() <= 0.5
    assert np.array_equal(g[:, 3], g[:, 0]) and np.array_equal(g[:, 4], -g[:, 1]) and np.array_equal(g[:, 5], g[:, 2])
    assert np.all(g[:, 6] == 10.0)


@pytest.mark.parametrize(
    "schema, kwargs, key",
    [
        (Reach.Config, {"gain": 0.0}, "gain"),
        (Reach.Config, {"workspace_lo": [0.6, 0.0, 0.0]}, "workspace_lo"),
        (Compress.Config, {"max_duration_s": 0.05}, "max_duration_s"),
        (Compress.Config, {"stiffness": -1.0}, "stiffness"),
        (GoalSampler.Config, {"z_left": [0.5, 0.1]}, "z_left"),
    ],
)
def test_configs_reject_bad_values_naming_the_key(schema, kwargs, key) -> None:
    with pytest.raises(ConfigError, match=key):
        schema(**kwargs)
