"""RosRobot: graspal.control.robot.Robot over ROS topics, for closed-loop control at the robot's rate.

σ: the hands' positions and Jacobians from the URDF's kinematics at the joint state just received
(:mod:`graspal_ros.kinematics`), each hand's contact force from its wrench, the depth camera.
τ: joint position references, sent once per control period as one ``sensor_msgs/JointState``
naming its joints and stamped with the state it was computed from. ``step()`` sends them and
waits for the next state: a joint-state message and (``exact_sync``) every hand's wrench of the
same stamp. Silence longer than ``state_timeout_s`` raises :class:`RosBridgeError`, never hangs.

Why JointState for commands: its names carry the joint mapping (no index convention to agree on),
one message moves both arms and the head at once, and its header carries the stamp of the state
it answers, which a lockstep simulator waits for and from which the bridge's latency is measured.
(``std_msgs/Float64MultiArray``, what ros_control's JointGroupPositionController takes, has no
header; a relay can convert for such a robot.)
"""

from __future__ import annotations

import itertools
import os
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from graspal.core.trial import Camera
from graspal.robot.model import CAMERA_FRAME, HEAD_FRAME, hand_frame
from graspal_ros import codec, ros
from graspal_ros.config import CAMERA_INFO, IMAGE, JOINT_STATE, STRING, WRENCH, RobotConfig
from graspal_ros.errors import RosBridgeError
from graspal_ros.kinematics import BODY_R_OPTICAL, Kinematics
from graspal_ros.scene import Fault, Reply, Request

HISTORY = 8  # messages kept per topic, to match stamps across topics
KEY = "backend.robot."  # where RobotConfig sits in graspal's config, for the messages


@dataclass
class Tick:
    """One state of the robot: the joint positions and hand wrenches measured at ``stamp`` (ns)."""

    stamp: int
    q: dict[str, float]
    wrench: dict[str, tuple[str, np.ndarray]]  # hand → (frame_id, force)
    cache: dict[tuple[str, str], np.ndarray] = field(default_factory=dict)  # kinematics of this state


class Inbox:
    """What the subscribers received, kept per topic by stamp; one condition wakes the waiting bridge."""

    def __init__(self, hands: tuple[str, ...]) -> None:
        self.cond = threading.Condition()
        self.joints: deque[tuple[int, dict[str, float]]] = deque(maxlen=HISTORY)
        self.joint_names: list[str] = []
        self.wrench: dict[str, deque[tuple[int, tuple[str, np.ndarray]]]] = {h: deque(maxlen=HISTORY) for h in hands}
        self.depth: deque[tuple[int, Any]] = deque(maxlen=4)
        self.info: tuple[int, int, np.ndarray] | None = None
        self.replies: dict[str, Reply] = {}
        self.fault: Fault | None = None
        self.error = ""  # a malformed message's complaint, raised in the bridge's thread

    def put(self, update: Callable[[], None]) -> None:
        with self.cond:
            try:
                update()
            except (RosBridgeError, ValueError, KeyError) as err:
                self.error = str(err)
            self.cond.notify_all()

    def wait(self, ready: Callable[[], Any], timeout: float, missing: Callable[[], str]) -> Any:
        """Wait until ``ready()`` gives something; raise ``missing()`` after ``timeout`` seconds."""
        deadline = time.monotonic() + timeout
        with self.cond:
            while True:
                if self.error:
                    raise RosBridgeError(self.error)
                found = ready()
                if found is not None:
                    return found
                left = deadline - time.monotonic()
                if left <= 0:
                    raise RosBridgeError(missing())
                self.cond.wait(left)

    def tick_after(self, after: int, exact: bool) -> Tick | None:
        """The newest complete state stamped after ``after`` (ns), or None (call holding ``cond``)."""
        for stamp, q in reversed(self.joints):
            if stamp <= after:
                return None
            if exact:
                found = {h: next((w for s, w in d if s == stamp), None) for h, d in self.wrench.items()}
                if all(w is not None for w in found.values()):
                    return Tick(stamp, q, found)  # type: ignore[arg-type]
            elif all(self.wrench.values()):
                return Tick(stamp, q, {h: d[-1][1] for h, d in self.wrench.items()})
        return None


class RosRobot:
    """The Robot resources of a ROS robot; one per RosBackend.start(), closed by its stop()."""

    _ids = itertools.count()

    def __init__(self, config: RobotConfig, urdf: str, source: str, connect_timeout: float) -> None:
        self.config = config
        self.hands = tuple(config.arms)
        self.dt = 1.0 / config.control_hz
        self.model = Kinematics(urdf, source)
        self.limits = {h: self.model.limits(joints) for h, joints in config.arms.items()}
        for link in (*config.hand_links.values(), config.camera_link):
            self.model.chain(link)
        self.model.limits([config.head_joint])
        self.inbox = Inbox(self.hands)
        self.state: Tick | None = None
        self.now = 0  # ns: the stamp of the state the robot is in
        self.t0 = 0  # ns: when the current trial started
        self.refs: dict[str, float] = {}  # joint references commanded since the trial started
        topics = config.topics
        ros.check_types({**topics.robot_outputs(), **topics.robot_inputs()}, f"{KEY}topics.")
        self._endpoints: list[Any] = [
            ros.subscriber(topics.joint_states, JOINT_STATE, self._on_joints),
            ros.subscriber(topics.depth, IMAGE, self._on_depth, big=True),
            ros.subscriber(topics.camera_info, CAMERA_INFO, self._on_info),
            ros.subscriber(topics.scene_reply, STRING, self._on_reply),
            ros.subscriber(topics.fault, STRING, self._on_fault),
            *(ros.subscriber(name, WRENCH, self._on_wrench(h)) for h, name in topics.wrench.items()),
        ]
        self.command = ros.publisher(topics.joint_command, JOINT_STATE)
        self.request_pub = ros.publisher(topics.scene_request, STRING)
        self._endpoints += [self.command, self.request_pub]
        required = {**topics.robot_outputs(), **topics.robot_inputs()}
        required.pop("fault")  # a robot that never fails need not publish faults
        try:
            ros.wait_for(lambda: self._unconnected(required), connect_timeout)
        except RosBridgeError:
            self.close()
            raise

    # -- ROS plumbing ----------------------------------------------------------------------
    def _unconnected(self, required: dict[str, tuple[str, str]]) -> str:
        ros.check_types(required, f"{KEY}topics.")
        by_name = {e.resolved_name: e for e in self._endpoints}
        for key, (name, kind) in required.items():
            endpoint = by_name[ros.rospy.resolve_name(name)]
            if endpoint.get_num_connections() == 0:
                side = "subscribes to" if key in self.config.topics.robot_inputs() else "publishes"
                return (f"{KEY}topics.{key}={name!r}: nothing {side} it ({kind}) within the connect timeout; "
                        f"is the robot driver running (e.g. `graspal-ros-driver`) on {ros.rosgraph.get_master_uri()}?")
        return ""

    def close(self) -> None:
        for endpoint in self._endpoints:
            endpoint.unregister()
        self._endpoints = []

    def _on_joints(self, msg: Any) -> None:
        def update() -> None:
            q = codec.joint_positions(msg, self.config.topics.joint_states)
            if not self.inbox.joint_names:
                self.inbox.joint_names = list(msg.name)
            self.inbox.joints.append((msg.header.stamp.to_nsec(), q))
        self.inbox.put(update)

    def _on_wrench(self, hand: str) -> Callable[[Any], None]:
        def callback(msg: Any) -> None:
            item = (msg.header.stamp.to_nsec(), (msg.header.frame_id, codec.force(msg)))
            self.inbox.put(lambda: self.inbox.wrench[hand].append(item))
        return callback

    def _on_depth(self, msg: Any) -> None:
        self.inbox.put(lambda: self.inbox.depth.append((msg.header.stamp.to_nsec(), msg)))

    def _on_info(self, msg: Any) -> None:
        self.inbox.put(lambda: setattr(self.inbox, "info", codec.intrinsics(msg)))

    def _on_reply(self, msg: Any) -> None:
        def update() -> None:
            reply = Reply.decode(msg.data)
            self.inbox.replies[reply.id] = reply
        self.inbox.put(update)

    def _on_fault(self, msg: Any) -> None:
        def update() -> None:
            self.inbox.fault = Fault.decode(msg.data)
        self.inbox.put(update)

    # -- scenes and trials ---------------------------------------------------------------------
    def request(self, op: str, seed: int = 0, split: str = "train") -> Reply:
        """Ask the robot to set up (``scene``) or rewind a scene; its reply, once its first state is here."""
        rid = f"{os.getpid()}-{next(self._ids)}"
        self._forget()
        self.request_pub.publish(ros.String(data=Request(rid, op, seed, split).encode()))
        name, timeout = self.config.topics.scene_reply, self.config.scene_timeout_s
        reply: Reply = self.inbox.wait(lambda: self.inbox.replies.pop(rid, None), timeout,
                                       lambda: f"{KEY}topics.scene_reply={name!r}: no reply to the {op} request within "
                                               f"{KEY}scene_timeout_s={timeout}: is the robot driver running?")
        if not reply.ok:
            raise RosBridgeError(f"the robot refused the {op} request (seed={seed}, split={split!r}): {reply.error}")
        if reply.control_hz is not None and abs(reply.control_hz - self.config.control_hz) > 1e-9:
            raise RosBridgeError(f"{KEY}control_hz={self.config.control_hz}: the robot runs at {reply.control_hz} Hz")
        self.state = self._wait_tick(reply.stamp - 1)
        self.now = self.t0 = self.state.stamp
        return reply

    def _forget(self) -> None:
        """Forget the last trial's references and fault: a new scene or trial starts from rest."""
        self.refs = {}
        with self.inbox.cond:
            self.inbox.fault = None

    @property
    def fault(self) -> str:
        """Why the robot stopped during this trial, or ""."""
        f = self.inbox.fault
        return f.reason if f is not None and f.stamp >= self.t0 else ""

    def _wait_tick(self, after: int) -> Tick:
        return self.inbox.wait(lambda: self.inbox.tick_after(after, self.config.exact_sync),
                               self.config.state_timeout_s, self._silent)

    def _silent(self) -> str:
        c = self.config
        return (f"{KEY}topics.joint_states={c.topics.joint_states!r}: no new state (joint states and every hand's "
                f"wrench) within {KEY}state_timeout_s={c.state_timeout_s}: the robot stopped answering")

    # -- the Robot protocol ------------------------------------------------------------------
    @property
    def joint_names(self) -> list[str]:
        return list(self.inbox.joint_names)

    def time(self) -> float:
        return (self.now - self.t0) * 1e-9

    def _tick(self) -> Tick:
        if self.state is None:
            raise RosBridgeError("RosRobot: no state yet; set up a scene first")
        return self.state

    def _pose(self, link: str) -> np.ndarray:
        tick = self._tick()
        key = ("pose", link)
        if key not in tick.cache:
            try:
                tick.cache[key] = self.model.pose(link, tick.q)
            except KeyError as err:
                raise RosBridgeError(f"{KEY}topics.joint_states={self.config.topics.joint_states!r}: no position of "
                                     f"joint {err.args[0]!r}, which moves link {link!r}, in the robot's joint state") from None
        return tick.cache[key]

    def endpoint(self, hand: str) -> np.ndarray:
        return self._pose(self.config.hand_links[hand])[:3, 3].copy()

    def jacobian(self, hand: str) -> np.ndarray:
        tick = self._tick()
        key = ("jacobian", hand)
        if key not in tick.cache:
            tick.cache[key] = self.model.jacobian(self.config.hand_links[hand], tick.q, self.config.arms[hand])
        return tick.cache[key].copy()

    def arm_positions(self, hand: str) -> np.ndarray:
        q = self._tick().q
        return np.array([q[j] for j in self.config.arms[hand]])

    def arm_limits(self, hand: str) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.limits[hand]
        return lo.copy(), hi.copy()

    def command_arm(self, hand: str, q: np.ndarray) -> None:
        self.refs.update(zip(self.config.arms[hand], map(float, q)))

    def command_head(self, angle: float) -> None:
        """Set the head tilt reference, rad (sent with the arms' at the next step)."""
        self.refs[self.config.head_joint] = float(angle)

    def hand_force(self, hand: str) -> np.ndarray:
        frame, f = self._tick().wrench[hand]
        if frame in ("", self.model.root):
            return f.copy()
        if frame not in self.model.links:
            raise RosBridgeError(f"{KEY}topics.wrench.{hand}={self.config.topics.wrench[hand]!r}: frame_id {frame!r} is no "
                                 f"link of the URDF (expected {self.model.root!r} or a link)")
        return self._pose(frame)[:3, :3] @ f

    def joint_positions(self) -> np.ndarray:
        q = self._tick().q
        return np.array([q[n] for n in self.inbox.joint_names])

    def head_angle(self) -> float:
        return float(self._tick().q[self.config.head_joint])

    def step(self) -> None:
        """Send the references (stamped with the state they answer) and wait for the next state or a fault.

        The next state is the newest one at least half a period after the current one, so a robot
        publishing its state faster than ``control_hz`` is controlled at about ``control_hz``.
        """
        now = self._tick().stamp
        msg = ros.JointState(name=list(self.refs), position=list(self.refs.values()))
        msg.header.stamp = ros.stamp(now)
        self.command.publish(msg)
        after = now + int(0.5e9 / self.config.control_hz) - 1
        found = self.inbox.wait(lambda: self.inbox.tick_after(after, self.config.exact_sync) or (self.fault or None),
                                self.config.state_timeout_s, self._silent)
        if isinstance(found, Tick):
            self.state, self.now = found, found.stamp
        else:
            self.now = max(self.now, self.inbox.fault.stamp)  # type: ignore[union-attr]

    def depth(self) -> np.ndarray:
        """The depth image nearest in time to the current state, no older than ``max_depth_age_s`` nor
        than the scene or trial (the robot's first state after a request)."""
        now, oldest = self.now, max(self.t0, self.now - int(self.config.max_depth_age_s * 1e9))
        name = self.config.topics.depth

        def nearest() -> Any:
            fresh = [(abs(s - now), msg) for s, msg in self.inbox.depth if s >= oldest]
            return min(fresh, key=lambda pair: pair[0])[1] if fresh else None

        msg = self.inbox.wait(nearest, self.config.state_timeout_s,
                              lambda: f"{KEY}topics.depth={name!r}: no depth image within max_depth_age_s="
                                      f"{self.config.max_depth_age_s} of the state after {KEY}state_timeout_s="
                                      f"{self.config.state_timeout_s}")
        return codec.depth_image(msg, name)

    def camera(self) -> Camera:
        name = self.config.topics.camera_info
        w, h, K = self.inbox.wait(lambda: self.inbox.info, self.config.state_timeout_s,
                                  lambda: f"{KEY}topics.camera_info={name!r}: no CameraInfo within {KEY}state_timeout_s")
        return Camera(w, h, K.copy(), self._camera_pose())

    def _camera_pose(self) -> np.ndarray:
        """The depth camera's optical frame in the robot frame."""
        pose = self._pose(self.config.camera_link).copy()
        if not self.config.optical_axes:
            pose[:3, :3] = pose[:3, :3] @ BODY_R_OPTICAL
        return pose

    def link_poses(self) -> dict[str, np.ndarray]:
        """From the URDF's kinematics at the current state: the head joint's child link, the hand links and
        the camera (links the constructor checked are in the URDF)."""
        c = self.config
        links = {HEAD_FRAME: self.model.joints[c.head_joint].child,
                 **{hand_frame(h): link for h, link in c.hand_links.items()}}
        return {**{frame: self._pose(link).copy() for frame, link in links.items()}, CAMERA_FRAME: self._camera_pose()}


def read_urdf(config: RobotConfig) -> tuple[str, str]:
    """The robot's URDF and where it came from: ``config.urdf`` if set, else the ROS parameter."""
    if config.urdf:
        path = Path(config.urdf).expanduser()
        if not path.is_file():
            raise RosBridgeError(f"{KEY}urdf={config.urdf!r}: no such file")
        return path.read_text(), f"{KEY}urdf={config.urdf!r}"
    if not ros.rospy.has_param(config.robot_description):
        raise RosBridgeError(f"{KEY}robot_description={config.robot_description!r}: the ROS parameter is not set; the "
                             "robot's driver publishes its URDF there (or set urdf to a file)")
    return str(ros.rospy.get_param(config.robot_description)), f"{KEY}robot_description={config.robot_description!r}"
