"""What every primitive controller φ|σ_τ does per step: measure φ, estimate φ̇, classify, act or stop.

A primitive defines its reference from the goal (or finds none: UNDEFINED), its potential φ(σ),
its motor step Δu_τ = −k J# φ, and its safety conditions; this base runs them in the order
001 §II-A implies and applies the shared :class:`~graspal.control.basis.Termination` rule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from graspal.control.base import ControlStep
from graspal.control.basis import PotentialRate, Termination
from graspal.control.robot import Robot
from graspal.core.errors import require
from graspal.core.options import option
from graspal.core.trial import ControllerState, Goal

SETTLE_S = 0.1  # default TRANSIENT time after a controller starts, s (also relabel's default)


@dataclass
class PrimitiveConfig:
    """Options every primitive controller has; each controller restates them with its own defaults."""

    gain: float = option(0.5, "k of Δu_τ = −k J# φ(σ): fraction of the error removed per control step")
    eps1: float = option(0.02, "ε1 of Takahashi et al. 2018 eq. (1): terminal once |φ̇| ≤ ε1 (φ's unit per s)")
    eps2: float = option(0.02, "ε2 of Takahashi et al. 2018 eq. (1): CONVERGED if |φ| ≤ ε2, else QUIESCENT (φ's unit)")
    settle_s: float = option(SETTLE_S, "TRANSIENT for this long after starting, s")
    max_duration_s: float = option(2.0, "still TRANSIENT after this long: stop, QUIESCENT, s")
    rate_tau_s: float = option(0.05, "time constant of the φ̇ low-pass filter, s")

    def __post_init__(self) -> None:
        require(0 < self.gain <= 1, "gain", self.gain, "a number in (0, 1]")
        require(self.eps1 > 0, "eps1", self.eps1, "a positive number")
        require(self.eps2 > 0, "eps2", self.eps2, "a positive number")
        require(self.settle_s >= 0, "settle_s", self.settle_s, "a non-negative number of seconds")
        require(self.max_duration_s > self.settle_s, "max_duration_s", self.max_duration_s,
                f"more seconds than settle_s={self.settle_s}")
        require(self.rate_tau_s >= 0, "rate_tau_s", self.rate_tau_s, "a non-negative number of seconds")


class Primitive:
    """A Control Basis controller; subclasses set ``name`` and implement the four hooks below."""

    name: str

    def __init__(self, config: PrimitiveConfig) -> None:
        self.config = config
        self.names = (self.name,)
        self.eps1 = config.eps1
        self.eps2 = config.eps2
        self.settle_s = config.settle_s
        self.termination = Termination(config.eps1, config.eps2, config.settle_s)
        self._t0 = 0.0
        self._rate = PotentialRate(config.rate_tau_s, 1.0)
        self._undefined = ""

    # -- hooks -------------------------------------------------------------------------------
    def reference(self, robot: Robot, goal: Goal) -> str:
        """Take the goal's reference for this controller; return why it is undefined, or ""."""
        raise NotImplementedError

    def potential(self, robot: Robot) -> float:
        """φ(σ) from the robot's sensors now."""
        raise NotImplementedError

    def act(self, robot: Robot) -> None:
        """Command Δu_τ = −k J# φ(σ)."""
        raise NotImplementedError

    def safety(self, robot: Robot) -> str:
        """Why the robot must stop now (a safety condition is violated), or ""."""
        return ""

    # -- the Controller protocol -------------------------------------------------------------
    def start(self, robot: Robot, goal: Goal) -> None:
        self._t0 = robot.time()
        self._rate = PotentialRate(self.config.rate_tau_s, robot.dt)
        self._undefined = self.reference(robot, goal)

    def step(self, robot: Robot) -> ControlStep:
        if self._undefined:
            return ControlStep(self.name, math.nan, 0.0, ControllerState.UNDEFINED, self._undefined, done=True)
        elapsed = robot.time() - self._t0
        phi = self.potential(robot)
        phidot = self._rate.update(phi)
        if not math.isfinite(phi):
            return ControlStep(self.name, phi, phidot, ControllerState.UNDEFINED,
                               f"{self.name}: potential is not finite", done=True)
        state = self.termination.state(elapsed, phi, phidot)
        reason = ""
        if state is ControllerState.TRANSIENT:
            reason = self.safety(robot)
            if not reason and elapsed >= self.config.max_duration_s:
                reason = f"{self.name}: still transient after max_duration_s={self.config.max_duration_s}"
            if reason:
                state = ControllerState.QUIESCENT
            else:
                self.act(robot)
                return ControlStep(self.name, phi, phidot, state)
        else:
            reason = f"{self.name}: {state.value} (|φ̇|={abs(phidot):.3g} ≤ ε1, |φ|={abs(phi):.3g})"
        return ControlStep(self.name, phi, phidot, state, reason, done=True)
