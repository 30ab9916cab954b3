"""COMPRESS: drive the hands together until the compression tracks F_ref (001 §II-B, 000 §IV-C)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from graspal.control.basis import descend
from graspal.control.primitive import Primitive, PrimitiveConfig
from graspal.control.robot import Robot
from graspal.core.errors import require
from graspal.core.options import option
from graspal.core.trial import Goal


class Compress(Primitive):
    """φ|σ_τ with σ = the hands' compression, τ = each hand's set-point along the squeeze axis.

    The squeeze axis joins the hands where COMPRESS starts; d_h points from hand h to the midpoint.
    Hand h's compression c_h is its measured inward contact force F_h = −f_h·d_h once that exceeds
    ``contact_force``; before contact it is the pseudo-force of the still-open grip,
    c_h = −κ · open_h, open_h the hand's distance from where the hands would be ``min_separation``
    apart (001 §II-B: set-point errors as a pseudo-force). The potential is graspal's form of 000 §IV-C's
    quadratic error between the reference and the current force, φ = ½ Σ_h ((F_ref − c_h) / F_ref)²
    (the sum over hands and the scale 1/F_ref are graspal's): it falls while the hands close, then while the
    force rises, and is 0 when both hands press with F_ref. The motor step is
    Δs = −k J# φ_vec with φ_vec,h = (c_h − F_ref)/F_ref, J = diag(K_h / F_ref), K_h = ∂c_h/∂s_h
    (``stiffness`` in contact, κ while open), capped at ``max_speed``; the hand's set-point
    r_h = p_h + s_h d_h (p_h its start position) is servoed through one J# step of the arm.

    Safety stops (QUIESCENT): the hands closer than ``min_separation`` or an arm joint within
    ``limit_margin`` of a limit. UNDEFINED: F_ref not a positive force, or the hands already closed.
    """

    name = "compress"

    @dataclass
    class Config(PrimitiveConfig):
        gain: float = option(0.5, "k: fraction of the force error removed per control step (model K_h)")
        eps1: float = option(0.15, "ε1 on |φ̇|, 1/s (φ is dimensionless)")
        eps2: float = option(0.02, "ε2 on |φ|: both hands within ~14% of F_ref")
        max_duration_s: float = option(2.0, "stop a COMPRESS that has not settled after this long, s")
        max_speed: float = option(0.4, "cap on each hand's set-point speed along the squeeze axis, m/s")
        stiffness: float = option(600.0, "K_c: ∂F/∂s of a hand in contact assumed by J, N/m")
        grip_stiffness: float = option(40.0, "κ: pseudo-force per metre the grip is still open, N/m")
        contact_force: float = option(0.5, "a hand is in contact once its inward force exceeds this, N")
        min_separation: float = option(0.08, "safety: the hands (pad centres) may not come closer, m")
        limit_margin: float = option(0.01, "safety: an arm joint this close to a limit stops, rad")
        damping: float = option(0.01, "λ of the arm's damped pseudoinverse for the set-point servo")

        def __post_init__(self) -> None:
            super().__post_init__()
            for key in ("max_speed", "stiffness", "grip_stiffness", "min_separation"):
                require(getattr(self, key) > 0, key, getattr(self, key), "a positive number")
            require(self.contact_force >= 0, "contact_force", self.contact_force, "a non-negative force in N")
            require(self.limit_margin >= 0, "limit_margin", self.limit_margin, "a non-negative angle in rad")
            require(self.damping >= 0, "damping", self.damping, "a non-negative number")

    def __init__(self, config: Config) -> None:
        super().__init__(config)
        self.config: Compress.Config = config
        self.force_ref = 0.0
        self.start_pos: dict[str, np.ndarray] = {}
        self.axis: dict[str, np.ndarray] = {}
        self.midpoint = np.zeros(3)
        self.setpoint = {h: 0.0 for h in ("left", "right")}

    def reference(self, robot: Robot, goal: Goal) -> str:
        if not (math.isfinite(goal.force) and goal.force > 0):
            return f"compress: goal.force={goal.force!r} is not a positive force"
        if not {"left", "right"} <= set(robot.hands):
            return "compress: needs a left and a right hand"
        self.force_ref = float(goal.force)
        self.start_pos = {h: robot.endpoint(h).copy() for h in ("left", "right")}
        gap = self.start_pos["left"] - self.start_pos["right"]
        if np.linalg.norm(gap) <= self.config.min_separation:
            return f"compress: the hands start closer than min_separation={self.config.min_separation} m"
        self.midpoint = 0.5 * (self.start_pos["left"] + self.start_pos["right"])
        unit = gap / np.linalg.norm(gap)
        self.axis = {"left": -unit, "right": unit}
        self.setpoint = {h: 0.0 for h in ("left", "right")}
        return ""

    def _compression(self, robot: Robot, hand: str) -> tuple[float, bool]:
        """(c_h, in contact) of one hand."""
        force = -float(robot.hand_force(hand) @ self.axis[hand])
        if force > self.config.contact_force:
            return force, True
        open_ = max(0.0, float((self.midpoint - robot.endpoint(hand)) @ self.axis[hand]) - self.config.min_separation / 2)
        return -self.config.grip_stiffness * open_, False

    def potential(self, robot: Robot) -> float:
        f = self.force_ref
        return 0.5 * sum(((f - self._compression(robot, h)[0]) / f) ** 2 for h in ("left", "right"))

    def act(self, robot: Robot) -> None:
        f, cfg = self.force_ref, self.config
        measured = [self._compression(robot, h) for h in ("left", "right")]
        phi = np.array([(c - f) / f for c, _ in measured])
        J = np.diag([(cfg.stiffness if touching else cfg.grip_stiffness) / f for _, touching in measured])
        ds = np.clip(descend(phi, J, cfg.gain), -cfg.max_speed * robot.dt, cfg.max_speed * robot.dt)
        for hand, step in zip(("left", "right"), ds):
            self.setpoint[hand] += float(step)
            target = self.start_pos[hand] + self.setpoint[hand] * self.axis[hand]
            dq = descend(robot.endpoint(hand) - target, robot.jacobian(hand), 1.0, cfg.damping)
            lo, hi = robot.arm_limits(hand)
            robot.command_arm(hand, np.clip(robot.arm_positions(hand) + dq, lo, hi))

    def safety(self, robot: Robot) -> str:
        gap = float(np.linalg.norm(robot.endpoint("left") - robot.endpoint("right")))
        if gap < self.config.min_separation:
            return f"compress: safety stop, hands {gap:.3f} m apart < min_separation={self.config.min_separation}"
        for hand in ("left", "right"):
            q = robot.arm_positions(hand)
            lo, hi = robot.arm_limits(hand)
            near = np.flatnonzero((q < lo + self.config.limit_margin) | (q > hi - self.config.limit_margin))
            if near.size:
                return f"compress: safety stop, {hand} arm joint {int(near[0])} at its limit ({q[near[0]]:.3f} rad)"
        return ""
