"""What one grasp trial is: its goal g, the scene, the recorded frames, the controller traces and states.

x = (z, g, s) of 000 §III-A: z a depth image, g the controller goals, s the head angle.
A trial keeps the raw (φ, φ̇) traces of every controller so its label γ can be re-derived
with other ε's (000 eq. 1) without re-running the robot.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np


class ControllerState(str, enum.Enum):
    """γ^t of a Control Basis controller (001 §II-A)."""

    UNDEFINED = "undefined"  # φ has no valid reference or resources
    TRANSIENT = "transient"  # |φ̇| > ε1
    CONVERGED = "converged"  # |φ̇| ≤ ε1 and |φ| ≤ ε2
    QUIESCENT = "quiescent"  # |φ̇| ≤ ε1 and |φ| > ε2

    @property
    def terminal(self) -> bool:
        return self is not ControllerState.TRANSIENT


def classify(phi: float, phidot: float, eps1: float, eps2: float) -> ControllerState:
    """000 eq. (1): TRANSIENT while |φ̇| > ε1, else CONVERGED if |φ| ≤ ε2, else QUIESCENT."""
    if abs(phidot) > eps1:
        return ControllerState.TRANSIENT
    return ControllerState.CONVERGED if abs(phi) <= eps2 else ControllerState.QUIESCENT


def label(state: ControllerState) -> int | None:
    """γ = 1 for CONVERGED, 0 for QUIESCENT, None (no label) otherwise (000 eq. 1)."""
    return {ControllerState.CONVERGED: 1, ControllerState.QUIESCENT: 0}.get(state)


# The splits of a collection, by the objects their scenes hold: training objects; novel validation objects,
# for every choice of recipe, size, threshold or option; novel test objects, sealed, for the figures a
# report states; and near twins of training objects, reported beside the test objects (DESIGN §14).
SPLIT_NAMES = {"train": "training objects", "val": "validation objects", "test": "sealed test objects",
               "near": "near twins of training objects"}
SPLITS = tuple(SPLIT_NAMES)
NOVEL_SPLITS = SPLITS[1:]
PREGRASP = ""  # Frame.controller of a pre-grasp frame: taken at the start pose, before any controller acts

GOAL_SIZE = 7  # g = (x_L, y_L, z_L, x_R, y_R, z_R, F_ref), 000 §IV-B


def trial_seed(seed: int, trial_id: int) -> int:
    """A trial's own seed from the run's seed and its id, whichever worker runs it and when."""
    return int(np.random.SeedSequence([seed, trial_id]).generate_state(1)[0])


@dataclass(frozen=True)
class Goal:
    """g = (σ_ref_L, σ_ref_R, F_ref): pre-grasp hand positions in the robot frame (m) and the force (N)."""

    left: tuple[float, float, float]
    right: tuple[float, float, float]
    force: float

    def vector(self) -> np.ndarray:
        """g as the network's 7-vector (000 §IV-B)."""
        return np.array([*self.left, *self.right, self.force], dtype=np.float32)

    @classmethod
    def from_vector(cls, g: np.ndarray) -> "Goal":
        g = [float(v) for v in np.asarray(g).reshape(-1)]
        return cls(left=(g[0], g[1], g[2]), right=(g[3], g[4], g[5]), force=g[6])


@dataclass(frozen=True)
class Camera:
    """A pinhole depth camera: intrinsics K (3×3) and the camera pose in the robot frame (4×4)."""

    width: int
    height: int
    K: np.ndarray
    robot_T_camera: np.ndarray


@dataclass
class Frame:
    """One recorded depth image z with the robot state s at that time."""

    t: float  # s since the trial started (simulated or wall-clock)
    depth: np.ndarray  # (H, W) float32, metres, NaN where the sensor returned nothing
    head_angle: float  # s of 000 §IV-B, rad
    joints: np.ndarray  # joint positions at t, in Trial.joint_names order
    controller: str  # controller running at t; PREGRASP before the program's first command
    state: ControllerState  # its state at t (UNDEFINED for a pre-grasp frame)
    poses: dict[str, np.ndarray] = field(default_factory=dict)  # Robot.link_poses() at t: frame → 4×4 in the robot frame

    @property
    def pregrasp(self) -> bool:
        """Taken with the robot still at its start pose, before any controller moved it (001 §III)."""
        return self.controller == PREGRASP


@dataclass
class Trace:
    """Per control step of one controller: time, φ, φ̇ and the state classified online."""

    t: list[float] = field(default_factory=list)
    phi: list[float] = field(default_factory=list)
    phidot: list[float] = field(default_factory=list)
    state: list[ControllerState] = field(default_factory=list)

    def append(self, t: float, phi: float, phidot: float, state: ControllerState) -> None:
        self.t.append(t)
        self.phi.append(phi)
        self.phidot.append(phidot)
        self.state.append(state)


@dataclass
class SceneObject:
    """An object placed for a trial, with its pose at the start (xyz, quaternion xyzw) and its box."""

    name: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    role: str  # "target" or "distractor"
    size: tuple[float, float, float] | None = None  # its bounding box's extents in its own frame, m (None: unknown)


@dataclass
class Trial:
    """One executed control program and everything needed to learn from it."""

    trial_id: int  # index of the trial within its collect run
    seed: int  # seed of the trial's scene, goal and noise
    split: str  # one of SPLITS: "train" (training objects), or novel objects: "val", "test", "near"
    goal: Goal
    camera: Camera
    objects: list[SceneObject]
    joint_names: list[str]
    frames: list[Frame]
    traces: dict[str, Trace]  # controller name -> trace, in the order the program ran them
    wall_start: int  # when it started on the wall clock, ns since the Unix epoch (recorded in its start message)
    contacts: list[tuple[float, float, float]] = field(default_factory=list)  # (t, |F_L|, |F_R|) per step
    outcome: ControllerState = ControllerState.UNDEFINED  # terminal state of the program's last controller
    reason: str = ""  # why the outcome is what it is (always set for UNDEFINED)

    @property
    def label(self) -> int | None:
        """γ of 000 eq. (1) from the recorded outcome."""
        return label(self.outcome)
