"""RosDriver: the simulated robot of ``+backend=pybullet`` behind the bridge's topics (graspal-ros-driver).

One node owns one PybulletBackend (p.DIRECT); :mod:`graspal_ros.driver` describes what it publishes,
its two clocks and its options (:class:`graspal_ros.driver_config.DriverConfig`).
"""

from __future__ import annotations

import collections
import math
import threading
import time
from typing import Any

import numpy as np
import pybullet as p

from graspal.backends.pybullet.backend import PybulletBackend
from graspal.core.errors import InputError
from graspal.robot.model import ARM_JOINTS, HANDS, HEAD_JOINT, URDF
from graspal_ros import codec, ros
from graspal_ros.config import CAMERA_INFO, IMAGE, JOINT_STATE, STRING, WRENCH
from graspal_ros.driver_config import DriverConfig
from graspal_ros.scene import REWIND, SCENE, Fault, Reply, Request


class RosDriver:
    """The pybullet robot behind the bridge's topics; ``spin()`` runs it until ``stop()``."""

    def __init__(self, config: DriverConfig) -> None:
        self.config = config
        self.period_ns = 10**9 // config.sim.control_hz
        self.backend = PybulletBackend(config.sim)
        self.cond = threading.Condition()
        self.requests: collections.deque[Request] = collections.deque()
        self.command: tuple[int, dict[str, float]] | None = None  # (stamp it answers, references by joint)
        self.stamp = 0  # ns: the last published state
        self.ticks = 0  # control periods since start (lockstep's clock)
        self.epoch = time.time_ns()
        self.live = False  # a scene is set up and not broken: states flow
        self.stopping = False
        self._endpoints: list[Any] = []

    # -- ROS -------------------------------------------------------------------------------
    def connect(self) -> None:
        c, t = self.config, self.config.topics
        uri = ros.connect(ros.master_uri(c.master_uri), c.node_name, c.connect_timeout_s)
        ros.rospy.set_param(c.robot_description, URDF.read_text())
        self.joints_pub = ros.publisher(t.joint_states, JOINT_STATE)
        self.depth_pub = ros.publisher(t.depth, IMAGE)
        self.info_pub = ros.publisher(t.camera_info, CAMERA_INFO)
        self.wrench_pub = {h: ros.publisher(t.wrench[h], WRENCH) for h in HANDS}
        self.reply_pub = ros.publisher(t.scene_reply, STRING)
        self.fault_pub = ros.publisher(t.fault, STRING)
        self._endpoints = [self.joints_pub, self.depth_pub, self.info_pub, *self.wrench_pub.values(), self.reply_pub,
                           self.fault_pub, ros.subscriber(t.joint_command, JOINT_STATE, self._on_command),
                           ros.subscriber(t.scene_request, STRING, self._on_request)]
        self.backend.start(0)
        mode = "lockstep" if c.lockstep else "free-running"
        print(f"graspal-ros-driver: ready on {uri} ({mode}, {c.sim.control_hz} Hz)", flush=True)

    def _on_command(self, msg: Any) -> None:
        refs = codec.joint_positions(msg, self.config.topics.joint_command)
        with self.cond:
            self.command = (msg.header.stamp.to_nsec(), refs)
            self.cond.notify_all()

    def _on_request(self, msg: Any) -> None:
        try:
            request = Request.decode(msg.data)
        except (ValueError, KeyError) as err:
            ros.rospy.logerr(f"graspal-ros-driver: bad scene request {msg.data!r}: {err}")
            return
        with self.cond:
            self.requests.append(request)
            self.cond.notify_all()

    def stop(self) -> None:
        with self.cond:
            self.stopping = True
            self.cond.notify_all()

    # -- the loop --------------------------------------------------------------------------
    def spin(self) -> None:
        """Serve requests and step the robot at the control rate until :meth:`stop`."""
        period = 1.0 / self.config.sim.control_hz
        next_tick = time.monotonic()
        try:
            while not self.stopping and not ros.rospy.is_shutdown():
                with self.cond:
                    self.cond.wait_for(lambda: self.requests or self.stopping or self._answered(),
                                       timeout=max(0.0, next_tick - time.monotonic()) if not self.config.lockstep else 0.1)
                    request = self.requests.popleft() if self.requests else None
                    command = self.command
                if request is not None:
                    self._serve(request)
                    next_tick = time.monotonic() + period
                    continue
                if not self.live or (self.config.lockstep and not self._answered()):
                    continue
                if (wait := next_tick - time.monotonic()) > 0:
                    if not self.config.lockstep:
                        continue
                    time.sleep(wait)
                self._step(command)
                next_tick += period
                if (late := time.monotonic() - next_tick) > 0:  # overran: skip the missed periods, no burst
                    next_tick += period * math.ceil(late / period)
        finally:
            for endpoint in self._endpoints:
                endpoint.unregister()
            self.backend.stop()

    def _answered(self) -> bool:
        """Lockstep: the command answering the last published state has come."""
        return self.config.lockstep and self.live and self.command is not None and self.command[0] == self.stamp

    def _step(self, command: tuple[int, dict[str, float]] | None) -> None:
        robot = self.backend.robot
        assert robot is not None
        if command is not None:
            self._apply(command[1])
        robot.step()
        self.ticks += 1
        stamp = self._now()
        broken = self.backend.lost()
        if broken:
            self.live = False
            self.fault_pub.publish(ros.String(data=Fault(stamp, broken).encode()))
            return
        self._publish(stamp, robot.depth() if self.ticks % self.config.camera_every == 0 else None)

    def _apply(self, refs: dict[str, float]) -> None:
        """Joint references by name: each arm's (the others of that arm kept), the head's."""
        robot = self.backend.robot
        assert robot is not None
        for i, hand in enumerate(HANDS):
            if any(j in refs for j in ARM_JOINTS[hand]):
                current = robot.reference[3 * i:3 * i + 3]
                robot.command_arm(hand, np.array([refs.get(j, q) for j, q in zip(ARM_JOINTS[hand], current)]))
        if HEAD_JOINT in refs:
            robot.client.setJointMotorControl2(robot.body, robot.head, p.POSITION_CONTROL, targetPosition=refs[HEAD_JOINT],
                                               force=robot.config.wrist_force)
            robot.aim_camera()

    def _now(self) -> int:
        return self.epoch + self.ticks * self.period_ns if self.config.lockstep else ros.now_ns()

    def _publish(self, stamp: int, depth: np.ndarray | None) -> None:
        """One state: depth (when due) and camera info, each hand's wrench, then the joint states."""
        robot, c = self.backend.robot, self.config
        assert robot is not None
        if depth is not None:
            cam = robot.camera()
            image = ros.Image(**codec.depth_fields(depth))
            info = ros.CameraInfo(**codec.info_fields(cam.width, cam.height, cam.K))
            for msg in (image, info):
                msg.header.stamp, msg.header.frame_id = ros.stamp(stamp), c.camera_frame
            self.depth_pub.publish(image)
            self.info_pub.publish(info)
        for hand in HANDS:
            msg = ros.WrenchStamped()
            msg.header.stamp, msg.header.frame_id = ros.stamp(stamp), c.base_frame
            msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = map(float, robot.hand_force(hand))
            self.wrench_pub[hand].publish(msg)
        joints = ros.JointState(name=list(robot.joint_names), position=[float(v) for v in robot.joint_positions()])
        joints.header.stamp = ros.stamp(stamp)
        self.stamp = stamp
        self.joints_pub.publish(joints)

    # -- scenes ----------------------------------------------------------------------------
    def _serve(self, request: Request) -> None:
        """Set up or rewind a scene, publish its first state, then reply."""
        try:
            if request.op == SCENE:
                self.live = False
                depth = self.backend.new_scene(request.seed, request.split).depth
            elif request.op == REWIND:
                depth = self._rewind()
        except (InputError, RuntimeError) as err:
            self.reply_pub.publish(ros.String(data=Reply(request.id, False, error=str(err)).encode()))
            return
        self.live, self.command = True, None
        self.ticks += 1
        stamp = self._now()
        self._publish(stamp, depth)
        reply = Reply(request.id, True, stamp=stamp, control_hz=float(self.config.sim.control_hz))
        if request.op == SCENE:
            reply.broken, reply.objects = self.backend.broken, self.backend.scene_objects
        self.reply_pub.publish(ros.String(data=reply.encode()))

    def _rewind(self) -> np.ndarray:
        """Back to the scene's snapshot, as PybulletBackend.execute does before a trial; the first depth."""
        return self.backend.rewind().depth()

