"""REACH: the bimanual endpoint position controller (001 §II-B, 000 §IV-A)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspal.control.basis import descend
from graspal.control.primitive import Primitive, PrimitiveConfig
from graspal.control.robot import Robot
from graspal.core.errors import require
from graspal.core.options import option
from graspal.core.trial import Goal


class Reach(Primitive):
    """φ|σ_τ with σ = both hands' positions, τ = both arms' joints, reference σ_ref_L, σ_ref_R of g.

    φ(σ) = x − x_ref stacked over both hands; the reported potential is |φ| (m). Each step moves
    each arm's joint references by Δq = −k J# (x − x_ref) from the measured posture, J = ∂x/∂q the
    arm's Jacobian, the Cartesian step capped at ``max_speed``; references stay within the joint
    limits (a saturated joint makes REACH quiesce, not stop). A reference outside the workspace
    box, or hands referenced closer than ``min_separation``, leaves φ undefined: UNDEFINED.
    """

    name = "reach"

    @dataclass
    class Config(PrimitiveConfig):
        gain: float = option(0.5, "k: fraction of the position error removed per control step")
        eps1: float = option(0.02, "ε1 on |φ̇|, m/s: the hands have stopped")
        eps2: float = option(0.02, "ε2 on |φ| = |x − x_ref| (both hands stacked), m")
        max_duration_s: float = option(1.5, "stop a REACH that has not settled after this long, s")
        max_speed: float = option(0.8, "cap on each hand's commanded Cartesian speed, m/s")
        damping: float = option(0.01, "λ of the damped pseudoinverse (bounds joint steps near a stretched arm)")
        # the box a hand reference must lie in (robot frame, m; the left hand's, mirrored for the right):
        workspace_lo: list[float] = option([0.1, -0.05, 0.05], "the low corner (x, y, z) of the left hand's box, m")
        workspace_hi: list[float] = option([0.55, 0.5, 0.65], "the high corner (x, y, z) of the left hand's box, m")
        min_separation: float = option(0.08, "hand references closer than this are undefined, m")

        def __post_init__(self) -> None:
            super().__post_init__()
            require(self.max_speed > 0, "max_speed", self.max_speed, "a positive speed in m/s")
            require(self.damping >= 0, "damping", self.damping, "a non-negative number")
            require(len(self.workspace_lo) == 3 and len(self.workspace_hi) == 3, "workspace_lo/workspace_hi",
                    (self.workspace_lo, self.workspace_hi), "two lists of 3 numbers (x, y, z)")
            require(all(lo < hi for lo, hi in zip(self.workspace_lo, self.workspace_hi)), "workspace_lo",
                    self.workspace_lo, f"below workspace_hi={self.workspace_hi} on every axis")
            require(self.min_separation > 0, "min_separation", self.min_separation, "a positive distance in m")

    def __init__(self, config: Config) -> None:
        super().__init__(config)
        self.config: Reach.Config = config
        self.refs: dict[str, np.ndarray] = {}

    def reference(self, robot: Robot, goal: Goal) -> str:
        refs = {"left": np.asarray(goal.left, dtype=float), "right": np.asarray(goal.right, dtype=float)}
        missing = sorted(set(refs) - set(robot.hands))
        if missing:
            return f"reach: the robot has no {missing[0]} hand"
        lo, hi = np.asarray(self.config.workspace_lo), np.asarray(self.config.workspace_hi)
        mirror = np.array([1.0, -1.0, 1.0])
        for hand, ref in refs.items():
            box = (lo, hi) if hand == "left" else (np.minimum(lo * mirror, hi * mirror), np.maximum(lo * mirror, hi * mirror))
            if not np.all(np.isfinite(ref)):
                return f"reach: goal.{hand}={tuple(ref)} is not finite"
            if np.any(ref < box[0]) or np.any(ref > box[1]):
                return f"reach: goal.{hand}={tuple(np.round(ref, 3))} is outside the workspace {box[0].tolist()}..{box[1].tolist()}"
        if refs["left"][1] - refs["right"][1] < self.config.min_separation:
            return f"reach: the hand references are closer than min_separation={self.config.min_separation} m in y"
        self.refs = refs
        return ""

    def potential(self, robot: Robot) -> float:
        return float(np.sqrt(sum(np.sum((robot.endpoint(h) - r) ** 2) for h, r in self.refs.items())))

    def act(self, robot: Robot) -> None:
        step_max = self.config.max_speed * robot.dt
        for hand, ref in self.refs.items():
            error = robot.endpoint(hand) - ref  # φ for this hand
            size = self.config.gain * float(np.linalg.norm(error))
            if size > step_max:
                error = error * (step_max / size)
            dq = descend(error, robot.jacobian(hand), self.config.gain, self.config.damping)
            lo, hi = robot.arm_limits(hand)
            robot.command_arm(hand, np.clip(robot.arm_positions(hand) + dq, lo, hi))
