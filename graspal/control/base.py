"""The controller plugin kind: a Control Basis control program φ|σ_τ (001 §II-A, 000 §III-A)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from graspal.control.robot import Robot
from graspal.core.trial import ControllerState, Goal


@dataclass(frozen=True)
class ControlStep:
    """What one control step observed: which controller ran, φ, φ̇ and its state γ^t."""

    controller: str
    phi: float
    phidot: float
    state: ControllerState
    reason: str = ""  # set when the step ends the program (safety stop, unreachable goal, …)
    done: bool = False  # the program has terminated; `state` is its outcome


class Controller(Protocol):
    """A control program: REACH, COMPRESS, or GRASP = REACH then COMPRESS.

    Each step computes Δu_τ = −k J# φ(σ) for the running controller and commands the robot.
    ``eps1`` and ``eps2`` are the thresholds of 000 eq. (1) on the program's last controller, kept
    (with ``settle_s``) so labels can be re-derived from the traces.
    """

    names: tuple[str, ...]  # the controllers this program runs, in order
    eps1: float
    eps2: float
    settle_s: float  # the last controller is TRANSIENT for this long after it starts (relabel needs it)

    def start(self, robot: Robot, goal: Goal) -> None:
        """Begin the program toward goal g from the robot's current posture."""

    def step(self, robot: Robot) -> ControlStep:
        """One control update; robot.step() is called by the caller afterwards."""
