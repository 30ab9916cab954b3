"""Running a control program closed-loop on a robot and recording the trial (001 §II-C), on any backend.

A trial opens with its pre-grasp frames: images taken with the robot still at its start pose, before
the program's first command (001 §III predicts γ from K = 5 images, 001 Figs. 7–8 show images "taken
before the grasp action started"; each is a new read of the sensor, so its noise differs). Then each
control step records (φ, φ̇, γ^t) of the running controller and the hand forces; depth frames, with the
joints and the poses of the head, hands and camera, are kept at the frame rate and whenever the
controller or its state changes (001 §II-C: 10 Hz plus a frame on every state change).
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from graspal.control.base import Controller
from graspal.control.robot import Robot
from graspal.core.trial import PREGRASP, ControllerState, Frame, Goal, Trace, Trial


class TrialRecorder:
    """Traces per control step; depth frames at the frame rate and on every state change."""

    def __init__(self, trial: Trial, robot: Robot, frame_period: float) -> None:
        self.trial, self.robot, self.period = trial, robot, frame_period
        self.next_frame = 0.0
        self.last: tuple[str, ControllerState] | None = None

    def record(self, controller: str, phi: float, phidot: float, state: ControllerState) -> None:
        robot, t = self.robot, self.robot.time()
        self.trial.traces.setdefault(controller, Trace()).append(t, float(phi), float(phidot), state)
        forces = (float(np.linalg.norm(robot.hand_force("left"))), float(np.linalg.norm(robot.hand_force("right"))))
        self.trial.contacts.append((t, *forces))
        changed = self.last is not None and self.last != (controller, state)
        if t >= self.next_frame - 1e-9 or changed:
            if t >= self.next_frame - 1e-9:
                self.next_frame += self.period
            self.trial.frames.append(Frame(t=t, depth=robot.depth(), head_angle=robot.head_angle(),
                                           joints=robot.joint_positions(), controller=controller, state=state,
                                           poses=robot.link_poses()))
        self.last = (controller, state)

    def pregrasp(self, count: int) -> None:
        """``count`` frames of the robot at rest, at its time now, before any controller acts."""
        robot = self.robot
        for _ in range(count):
            self.trial.frames.append(Frame(t=robot.time(), depth=robot.depth(), head_angle=robot.head_angle(),
                                           joints=robot.joint_positions(), controller=PREGRASP,
                                           state=ControllerState.UNDEFINED, poses=robot.link_poses()))


def run_closed_loop(robot: Robot, controller: Controller, goal: Goal, trial: Trial, frame_period: float,
                    fault: Callable[[], str], pregrasp: int = 0) -> Trial:
    """Take ``pregrasp`` frames at rest, then run ``controller`` toward ``goal`` until it terminates,
    recording into ``trial``.

    ``fault()`` is asked after every robot step; a non-empty reason (a sim blow-up, a lost robot)
    ends the trial UNDEFINED with that reason.
    """
    recorder = TrialRecorder(trial, robot, frame_period)
    recorder.pregrasp(pregrasp)
    controller.start(robot, goal)
    while True:
        step = controller.step(robot)
        recorder.record(step.controller, step.phi, step.phidot, step.state)
        if step.done:
            trial.outcome, trial.reason = step.state, step.reason
            return trial
        robot.step()
        broken = fault()
        if broken:
            recorder.record(step.controller, math.nan, math.nan, ControllerState.UNDEFINED)
            trial.outcome, trial.reason = ControllerState.UNDEFINED, broken
            return trial
