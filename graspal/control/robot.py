"""The robot resources a Control Basis controller acts through (σ sensors, τ motors).

Controllers are written against this protocol only, so the same controller runs on the
pybullet robot and on a ROS robot (DESIGN §4).
"""

from __future__ import annotations

from typing import Protocol, Sequence

import numpy as np

from graspal.core.trial import Camera


class Robot(Protocol):
    """A bimanual robot with a tilting depth camera, as the controllers see it."""

    hands: Sequence[str]  # ("left", "right")
    dt: float  # control period in seconds
    joint_names: Sequence[str]  # every joint reported in Frame.joints, in order

    def time(self) -> float:
        """Seconds since the robot was (re)set: simulated time in sim, wall time on hardware."""

    def endpoint(self, hand: str) -> np.ndarray:
        """Position (3,) of the hand in the robot frame, m."""

    def jacobian(self, hand: str) -> np.ndarray:
        """∂endpoint/∂q (3, n) with respect to that arm's n joints."""

    def arm_positions(self, hand: str) -> np.ndarray:
        """That arm's joint positions (n,), rad."""

    def arm_limits(self, hand: str) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper joint limits (n,), rad."""

    def command_arm(self, hand: str, q: np.ndarray) -> None:
        """Set that arm's joint position reference (n,), rad."""

    def hand_force(self, hand: str) -> np.ndarray:
        """Contact force (3,) on the hand in the robot frame, N."""

    def joint_positions(self) -> np.ndarray:
        """All joint positions in joint_names order."""

    def step(self) -> None:
        """Advance one control period (sim: physics steps; hardware: wait for the rate)."""

    def depth(self) -> np.ndarray:
        """The current depth image (H, W) float32 in metres, NaN where missing."""

    def camera(self) -> Camera:
        """The depth camera's intrinsics and its pose in the robot frame now."""

    def link_poses(self) -> dict[str, np.ndarray]:
        """Poses (4×4) in the robot frame now of the frames :mod:`graspal.robot.model` names: the head,
        each hand (its translation the hand's endpoint) and the camera (``camera().robot_T_camera``)."""

    def head_angle(self) -> float:
        """Head tilt, rad (s of 000 §IV-B)."""
