"""GRASP goals g = (σ_ref_L, σ_ref_R, F_ref) and 000 §IV-C's distribution over them.

Positions are in the robot frame: x forward, y left, z up from the ground plane under the robot
(the frame of graspal.backends.pybullet's uBot-6-like robot; a ROS robot publishes its goals in
the same frame), in metres. The right hand mirrors the left: x_R = x_L, y_R = −y_L, z_R = z_L.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspal.core.errors import require
from graspal.core.options import option
from graspal.core.trial import Goal


def mirrored_goal(x: float, y: float, z: float, force: float) -> Goal:
    """A user-given goal: the left hand's pre-grasp (x, y, z), the right hand mirrored, F_ref."""
    return Goal(left=(float(x), float(y), float(z)), right=(float(x), -float(y), float(z)), force=float(force))


class GoalSampler:
    """x_L ~ U(0.25, 0.43), y_L ~ U(0.29, 0.31), z_L ~ U(0.1, 0.5), right hand mirrored, fixed F_ref (000 §IV-C)."""

    @dataclass
    class Config:
        x_left: list[float] = option([0.25, 0.43], "range of x_L (forward), m")
        y_left: list[float] = option([0.29, 0.31], "range of y_L (left), m")
        z_left: list[float] = option([0.1, 0.5], "range of z_L (up from the ground), m")
        force: float = option(10.0, "F_ref, the fixed reference compression, N")

        def __post_init__(self) -> None:
            for key in ("x_left", "y_left", "z_left"):
                lo_hi = getattr(self, key)
                require(len(lo_hi) == 2 and lo_hi[0] <= lo_hi[1], key, lo_hi, "a range [low, high] with low ≤ high")
            require(self.y_left[0] > 0, "y_left", self.y_left, "a range of positive y (the left hand is left of the right)")
            require(self.force > 0, "force", self.force, "a positive force in N")

    def __init__(self, config: Config) -> None:
        self.config = config

    def sample(self, rng: np.random.Generator) -> Goal:
        c = self.config
        x, y, z = (float(rng.uniform(*r)) for r in (c.x_left, c.y_left, c.z_left))
        return mirrored_goal(x, y, z, c.force)
