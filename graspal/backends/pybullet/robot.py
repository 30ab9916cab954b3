"""The uBot-6-like robot in pybullet: graspal.control.robot.Robot over one BulletClient.

The robot is :mod:`graspal.robot.model`'s URDF; its wrist joints cancel the arm's rotations. Robot
frame = world frame: origin on the ground plane under the torso, x forward, y left, z up.

The arm joints are torque-driven by a PD servo (gravity compensated) computed every physics
step, so a hand blocked short of its set-point presses with a force proportional to the
set-point error, the pseudo-force of 001 §II-B. Wrists and head use pybullet's stiff position
motors. Hand forces are the normal contact forces on the paddle, averaged over the physics
steps of one control period.
"""

from __future__ import annotations

import time

import numpy as np

from graspal.backends.pybullet.bullet import BulletClient, p
from graspal.backends.pybullet.camera import DepthCamera
from graspal.backends.pybullet.config import RobotConfig
from graspal.control.basis import descend
from graspal.robot.model import (ARM_JOINTS, CAMERA_FRAME, CAMERA_LINK, FRAME_LINK, HAND_LINK, HANDS, HEAD_JOINT,
                                 URDF, WRIST_JOINTS)
from graspal.core.trial import Camera

COLLIDE = 1  # collision filter group and mask of everything in the world that collides


class PybulletRobot:
    """The Robot resources (σ: hand positions and forces, depth; τ: arm joint references)."""

    Config = RobotConfig

    hands = HANDS

    def __init__(self, config: Config, client: BulletClient, camera: DepthCamera,
                 physics_hz: int, control_hz: int, home: np.ndarray | None = None) -> None:
        self.config = config
        self.client = client
        self.camera_model = camera
        self.substeps = physics_hz // control_hz
        self.dt = self.substeps / physics_hz
        self.body = client.loadURDF(str(URDF), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE)
        joints = {}
        links = {}
        self.movable: list[int] = []
        limits = {}
        for j in range(client.getNumJoints(self.body)):
            info = client.getJointInfo(self.body, j)
            joints[info[1].decode()] = j
            links[info[12].decode()] = j
            if info[2] != p.JOINT_FIXED:
                self.movable.append(j)
                limits[j] = (info[8], info[9])
        self.joint_names = [client.getJointInfo(self.body, j)[1].decode() for j in self.movable]
        self._dof = {j: i for i, j in enumerate(self.movable)}  # joint index → column in q / Jacobian
        self.arm = {h: [joints[n] for n in ARM_JOINTS[h]] for h in HANDS}
        self.wrist = {h: [joints[n] for n in WRIST_JOINTS[h]] for h in HANDS}
        self.hand_link = {h: links[HAND_LINK[h]] for h in HANDS}
        self.frame_link = {frame: links[link] for frame, link in FRAME_LINK.items()}
        self.head = joints[HEAD_JOINT]
        self.camera_link = links[CAMERA_LINK]
        self.servoed = self.arm["left"] + self.arm["right"]
        self.limits = {h: (np.array([limits[j][0] for j in self.arm[h]]), np.array([limits[j][1] for j in self.arm[h]]))
                       for h in HANDS}
        client.setJointMotorControlArray(self.body, self.servoed, p.VELOCITY_CONTROL, forces=[0.0] * len(self.servoed))
        for link in self.hand_link.values():
            client.changeDynamics(self.body, link, lateralFriction=config.pad_friction,
                                  spinningFriction=config.pad_spinning_friction,
                                  rollingFriction=config.pad_rolling_friction)
        self.refresh_colliders()
        self.home = self._solve_home() if home is None else np.array(home)  # arm joints at config.home
        self.reference = np.zeros(len(self.servoed))
        self._steps = 0
        self.physics_seconds = 0.0  # wall time spent inside stepSimulation (benchmarks)
        self._q = np.zeros(len(self.movable))
        self._force = {h: np.zeros(3) for h in HANDS}
        self._endpoint: dict[str, np.ndarray] = {}
        self.rng = np.random.default_rng(0)  # the depth noise's generator; the backend sets one per trial

    # -- setting up ------------------------------------------------------------------------
    def _solve_home(self) -> np.ndarray:
        """Arm joint angles that put the hands at ``config.home`` (damped least squares, once)."""
        c = self.client
        start = {"left": [0.0, 0.6, 1.2], "right": [0.0, 0.6, 1.2]}
        for h in HANDS:
            for j, q in zip(self.arm[h], start[h]):
                c.resetJointState(self.body, j, q)
        for _ in range(100):
            self._read()
            for h in HANDS:
                target = np.array(self.config.home) * (1, 1 if h == "left" else -1, 1)
                dq = descend(self.endpoint(h) - target, self.jacobian(h), 1.0, damping=0.01)
                for j, q, d in zip(self.arm[h], self.arm_positions(h), dq):
                    c.resetJointState(self.body, j, float(q + d))
        self._read()
        return np.concatenate([self.arm_positions(h) for h in HANDS])

    def rest(self, head_angle: float) -> None:
        """Put the robot at rest in its home posture with the head at ``head_angle``; start the clock."""
        c = self.client
        for j, q in zip(self.servoed, self.home):
            c.resetJointState(self.body, j, float(q))
        c.resetJointState(self.body, self.head, head_angle)
        self.reference = self.home.copy()
        self._steps = 0
        self._force = {h: np.zeros(3) for h in HANDS}
        self._read()
        for h in HANDS:
            self._command_wrist(h, self.arm_positions(h))
            for j, q in zip(self.wrist[h], self._wrist_angles(self.arm_positions(h))):
                c.resetJointState(self.body, j, float(q))
        c.setJointMotorControl2(self.body, self.head, p.POSITION_CONTROL, targetPosition=head_angle,
                                force=self.config.wrist_force)
        self._read()
        self.aim_camera()

    def restart(self) -> None:
        """After restoreState: hold the home posture again, forget the last forces, restart the clock."""
        self._steps = 0
        self._read()
        self.reference = self.home.copy()
        self._force = {h: np.zeros(3) for h in HANDS}
        for h in HANDS:
            self._command_wrist(h, self.reference[HANDS.index(h) * 3:HANDS.index(h) * 3 + 3])
        self.client.setJointMotorControl2(self.body, self.head, p.POSITION_CONTROL,
                                          targetPosition=self.head_angle(), force=self.config.wrist_force)
        self.aim_camera()

    def refresh_colliders(self) -> None:
        """Re-add every link to the broadphase (drops its contact pairs; see PybulletBackend)."""
        for link in range(-1, self.client.getNumJoints(self.body)):
            self.client.setCollisionFilterGroupMask(self.body, link, COLLIDE, COLLIDE)

    def aim_camera(self) -> None:
        state = self.client.getLinkState(self.body, self.camera_link, computeForwardKinematics=True)
        self.camera_model.aim(np.asarray(state[4]), state[5])

    @staticmethod
    def _wrist_angles(q_arm: np.ndarray) -> tuple[float, float]:
        """Wrist pitch, roll that cancel R_x(roll) R_y(pitch + elbow): the paddle stays level."""
        return -(q_arm[1] + q_arm[2]), -q_arm[0]

    def _command_wrist(self, hand: str, q_arm: np.ndarray) -> None:
        self.client.setJointMotorControlArray(self.body, self.wrist[hand], p.POSITION_CONTROL,
                                              targetPositions=list(self._wrist_angles(q_arm)),
                                              forces=[self.config.wrist_force] * 2)

    # -- sensing ---------------------------------------------------------------------------
    def _read(self) -> None:
        states = self.client.getJointStates(self.body, self.movable)
        self._q = np.array([s[0] for s in states])
        self._endpoint = {}

    def time(self) -> float:
        return self._steps * self.dt

    def endpoint(self, hand: str) -> np.ndarray:
        if hand not in self._endpoint:
            state = self.client.getLinkState(self.body, self.hand_link[hand], computeForwardKinematics=True)
            self._endpoint[hand] = np.asarray(state[4])
        return self._endpoint[hand].copy()

    def jacobian(self, hand: str) -> np.ndarray:
        zeros = [0.0] * len(self.movable)
        linear, _ = self.client.calculateJacobian(self.body, self.hand_link[hand], [0.0, 0.0, 0.0],
                                                  self._q.tolist(), zeros, zeros)
        return np.asarray(linear)[:, [self._dof[j] for j in self.arm[hand]]]

    def arm_positions(self, hand: str) -> np.ndarray:
        return self._q[[self._dof[j] for j in self.arm[hand]]]

    def arm_limits(self, hand: str) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.limits[hand]
        return lo.copy(), hi.copy()

    def command_arm(self, hand: str, q: np.ndarray) -> None:
        i = HANDS.index(hand) * 3
        self.reference[i:i + 3] = q
        self._command_wrist(hand, np.asarray(q))

    def hand_force(self, hand: str) -> np.ndarray:
        return self._force[hand].copy()

    def joint_positions(self) -> np.ndarray:
        return self._q.copy()

    def head_angle(self) -> float:
        return float(self._q[self._dof[self.head]])

    def depth(self) -> np.ndarray:
        """The sensor's depth frame, its noise drawn from ``self.rng``."""
        return self.camera_model.sense(self.rng)

    def camera(self) -> Camera:
        return self.camera_model.camera()

    def link_poses(self) -> dict[str, np.ndarray]:
        poses = {}
        for frame, link in self.frame_link.items():
            state = self.client.getLinkState(self.body, link, computeForwardKinematics=True)
            T = np.eye(4)
            T[:3, :3] = np.asarray(self.client.getMatrixFromQuaternion(state[5])).reshape(3, 3)
            T[:3, 3] = state[4]
            poses[frame] = T
        return {**poses, CAMERA_FRAME: self.camera_model.pose.copy()}

    # -- acting ----------------------------------------------------------------------------
    def step(self) -> None:
        """One control period: the PD servo and stepSimulation at the physics rate."""
        c, body, cfg = self.client, self.body, self.config
        zeros = [0.0] * len(self.movable)
        gravity = np.asarray(c.calculateInverseDynamics(body, self._q.tolist(), zeros, zeros))
        tau_g = gravity[[self._dof[j] for j in self.servoed]]
        force = {h: np.zeros(3) for h in HANDS}
        for _ in range(self.substeps):
            states = c.getJointStates(body, self.servoed)
            q = np.array([s[0] for s in states])
            v = np.array([s[1] for s in states])
            tau = np.clip(cfg.kp * (self.reference - q) - cfg.kd * v + tau_g, -cfg.max_torque, cfg.max_torque)
            c.setJointMotorControlArray(body, self.servoed, p.TORQUE_CONTROL, forces=tau.tolist())
            t0 = time.perf_counter()
            c.stepSimulation()
            self.physics_seconds += time.perf_counter() - t0
            for h in HANDS:
                for contact in c.getContactPoints(bodyA=body, linkIndexA=self.hand_link[h]):
                    force[h] += contact[9] * np.asarray(contact[7])  # normal force along the normal on B, toward A
        self._force = {h: f / self.substeps for h, f in force.items()}
        self._steps += 1
        self._read()
