"""RosBackend: a ROS 1 robot as a LiveBackend; graspal's controllers run closed-loop over its topics.

``new_scene`` asks the robot to set up the scene of a seed and split (the scene protocol of
:mod:`graspal_ros.scene`), waits for it and returns what the robot sees. ``execute`` rewinds the
robot to that scene's start and runs the control program at the robot's rate (each step waits
for the next state), recording the same trial as the simulated backend: depth frames at
``frame_hz`` of robot time plus one at every controller state change, φ/φ̇ per controller, hand
contact forces per step, joint states, the camera and the scene's objects as the robot reports
them. A robot that falls silent mid-trial raises :class:`RosBridgeError` naming the topic and the
timeout; nothing of that trial is returned, so the collect stage keeps only finished trials.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from graspal.backends.base import Observation, Scene
from graspal.control.base import Controller
from graspal.control.goals import GoalSampler
from graspal.core.errors import require
from graspal.core.options import option
from graspal.core.trial import Goal, Trial
from graspal_ros.config import RobotConfig
from graspal_ros.errors import RosBridgeError
from graspal_ros.scene import REWIND, SCENE

if TYPE_CHECKING:
    from graspal_ros.robot import RosRobot


class RosBackend:
    """A ROS 1 robot: graspal's controllers closed-loop over its topics (start it first, e.g. graspal-ros-driver)."""

    @dataclass
    class Config:
        master_uri: str = option("", 'the ROS master; "" = $ROS_MASTER_URI, else http://localhost:11311')
        node_name: str = option("graspal", "this process's ROS node (anonymous: pid and time are appended)")
        connect_timeout_s: float = option(5.0, "the master and the robot's topics must answer within this at start, s")
        frame_hz: float = option(
            10.0, "depth frames per second of robot time (Wong et al. 2016 §II-C: 10 Hz), plus one per state change")
        pregrasp_frames: int = option(
            5, "frames each trial takes at rest before its program acts (Wong et al. 2016 §III: K = 5); each is "
            "the depth image nearest the robot's state then")
        robot: RobotConfig = option(RobotConfig, "the robot's rate, topics, URDF, joints, timeouts")
        goals: GoalSampler.Config = option(
            GoalSampler.Config, "Takahashi et al. 2018 §IV-C's goal distribution (as pybullet's)")

        def __post_init__(self) -> None:
            require(self.connect_timeout_s > 0, "connect_timeout_s", self.connect_timeout_s, "a positive number of seconds")
            require(self.pregrasp_frames > 0, "pregrasp_frames", self.pregrasp_frames, "a positive number of frames")
            require(0 < self.frame_hz <= self.robot.control_hz, "frame_hz", self.frame_hz,
                    f"a rate in (0, robot.control_hz={self.robot.control_hz}]")
            require(bool(self.node_name) and "/" not in self.node_name, "node_name", self.node_name,
                    "a ROS base name (no '/')")

    max_workers = 1

    def __init__(self, config: Config) -> None:
        self.config = config
        self.goals = GoalSampler(config.goals)
        self.robot: RosRobot | None = None
        self._scene: Scene | None = None

    # -- lifecycle -------------------------------------------------------------------------
    def start(self, worker: int) -> None:
        """Join the ROS graph (the process's node, once) and connect to the robot's topics."""
        from graspal_ros import ros
        from graspal_ros.robot import RosRobot, read_urdf

        self.stop()
        c = self.config
        ros.connect(ros.master_uri(c.master_uri), c.node_name, c.connect_timeout_s, "backend.master_uri")
        urdf, source = read_urdf(c.robot)
        self.robot = RosRobot(c.robot, urdf, source, c.connect_timeout_s)

    def stop(self) -> None:
        """Leave the robot's topics (the node stays: rospy cannot be re-initialised)."""
        if self.robot is not None:
            self.robot.close()
        self.robot = None
        self._scene = None

    def _robot(self) -> RosRobot:
        if self.robot is None:
            raise RuntimeError("RosBackend: call start(worker) before using it")
        return self.robot

    # -- scenes ----------------------------------------------------------------------------
    def new_scene(self, seed: int, split: str) -> Observation:
        """Ask the robot to set up the scene of ``seed`` and ``split``; what it sees once it is there."""
        robot = self._robot()
        reply = robot.request(SCENE, seed, split)
        self._scene = Scene(seed, split, reply.objects, broken=reply.broken)
        return Observation(depth=robot.depth(), head_angle=robot.head_angle())

    def sample_goal(self, rng: np.random.Generator) -> Goal:
        return self.goals.sample(rng)

    # -- trials ----------------------------------------------------------------------------
    def execute(self, goal: Goal, controller: Controller, trial_id: int) -> Trial:
        """Rewind the robot to the scene's start and run ``controller`` toward ``goal`` over ROS."""
        scene, robot = self._scene, self._robot()
        if scene is None:
            raise RuntimeError("RosBackend.execute: call start(worker) and new_scene(seed, split) first")
        try:
            robot.request(REWIND)
            return scene.run(robot, controller, goal, trial_id, self.config.frame_hz, lambda: robot.fault,
                             self.config.pregrasp_frames)
        except RosBridgeError as err:
            raise RosBridgeError(f"trial {trial_id} (seed {scene.seed}) discarded: {err}") from None
