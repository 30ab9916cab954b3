"""The backend plugin kind: where trials come from (a simulator, a ROS robot, or recordings)."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Protocol, runtime_checkable

import numpy as np

from graspal.control.base import Controller
from graspal.control.closed_loop import run_closed_loop
from graspal.control.robot import Robot
from graspal.core.trial import Goal, SceneObject, Trial


@dataclass
class Observation:
    """What the robot sees of a new scene before it acts: depth z and head angle s."""

    depth: np.ndarray  # (H, W) float32, metres, NaN where missing
    head_angle: float


@dataclass
class Scene:
    """The scene a live backend's ``new_scene`` set up: what each trial from it records of it."""

    seed: int
    split: str
    objects: list[SceneObject]  # the objects and their poses at the start, as the robot reports them
    broken: str = ""  # why the scene is unusable (an object thrown out while settling), or ""

    def run(self, robot: Robot, controller: Controller, goal: Goal, trial_id: int, frame_hz: float,
            fault: Callable[[], str], pregrasp: int) -> Trial:
        """Run ``controller`` toward ``goal`` on ``robot``, already back at this scene's start, after
        ``pregrasp`` frames at rest; the recorded trial (UNDEFINED, nothing run, when the scene is broken).
        ``fault`` is run_closed_loop's."""
        trial = Trial(trial_id=trial_id, seed=self.seed, split=self.split, goal=goal, camera=robot.camera(),
                      objects=list(self.objects), joint_names=list(robot.joint_names), frames=[], traces={},
                      wall_start=time.time_ns())
        if self.broken:
            trial.reason = self.broken
            return trial
        return run_closed_loop(robot, controller, goal, trial, 1.0 / frame_hz, fault, pregrasp)


@runtime_checkable
class LiveBackend(Protocol):
    """A robot that can run trials now (pybullet, ROS).

    One instance per worker process; ``start`` opens its own connection (a BulletClient,
    a ROS node) and ``stop`` closes it.
    """

    max_workers: int  # how many parallel workers this backend supports (1 for a single robot)

    def start(self, worker: int) -> None:
        """Open worker ``worker``'s own connection to the robot (0 ≤ worker < max_workers), before its first trial."""

    def stop(self) -> None:
        """Close what :meth:`start` opened: once per start, when the worker's trials end or one of them raised."""

    def new_scene(self, seed: int, split: str) -> Observation:
        """Set up a scene for one trial (objects, poses, head angle) from ``seed``; return what the robot sees."""

    def sample_goal(self, rng: np.random.Generator) -> Goal:
        """A goal from the backend's goal distribution (000 §IV-C)."""

    def execute(self, goal: Goal, controller: Controller, trial_id: int) -> Trial:
        """Run the control program closed-loop from the current scene's snapshot; return the recorded trial."""


@runtime_checkable
class RecordedBackend(Protocol):
    """Trials recorded earlier (the dataset backend): 000's pool-based protocol answers from them."""

    def trial_files(self) -> list[Path]:
        """The MCAP files that hold the trials, in a stable order."""
