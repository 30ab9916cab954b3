"""The bridge's ROS interface: topic names and the robot model (configurable), message types (fixed).

Robot → bridge, every control period, all stamped with the instant the state was measured:
joint states, one wrench per hand, and the depth camera (image and camera info). Bridge → robot:
one joint position command per control period, stamped with the state it was computed from.
Scene set-up is a request/reply pair of JSON strings (see :mod:`graspal_ros.scene`); a driver that
cannot go on (a simulated world blown up) says why on ``fault``.
"""

from __future__ import annotations

from dataclasses import dataclass

from graspal.core.errors import require
from graspal.core.options import option
from graspal.robot.model import ARM_JOINTS, CAMERA_LINK, HAND_LINK, HANDS, HEAD_JOINT

JOINT_STATE = "sensor_msgs/JointState"
IMAGE = "sensor_msgs/Image"
CAMERA_INFO = "sensor_msgs/CameraInfo"
WRENCH = "geometry_msgs/WrenchStamped"
STRING = "std_msgs/String"


@dataclass
class Topics:
    """Topic names of the bridge and the driver; each field's comment gives its message type."""

    joint_states: str = option("/joint_states", "sensor_msgs/JointState: positions of every joint, robot → bridge")
    joint_command: str = option(
        "/joint_command", "sensor_msgs/JointState: position references by joint name, bridge → robot")
    depth: str = option("/camera/depth/image", "sensor_msgs/Image, 32FC1 in m (NaN missing) or 16UC1 in mm (0 missing)")
    camera_info: str = option("/camera/depth/camera_info", "sensor_msgs/CameraInfo of the depth image (K, size)")
    wrench: dict[str, str] = option(
        {h: f"/{h}_hand/wrench" for h in HANDS}, "geometry_msgs/WrenchStamped per hand: its contact force")
    scene_request: str = option(
        "/graspal/scene/request", "std_msgs/String, JSON: set up a scene / rewind it, bridge → robot")
    scene_reply: str = option(
        "/graspal/scene/reply", "std_msgs/String, JSON: the scene is ready (or why not), robot → bridge")
    fault: str = option("/graspal/fault", "std_msgs/String, JSON: why the robot stopped mid-trial, robot → bridge")

    def __post_init__(self) -> None:
        for key, name in self.names().items():
            require(name.startswith("/") and " " not in name, key, name, "an absolute ROS topic name")

    def names(self) -> dict[str, str]:
        """Every topic by its config key (``wrench.left`` for the hands')."""
        out = {k: getattr(self, k) for k in ("joint_states", "joint_command", "depth", "camera_info",
                                             "scene_request", "scene_reply", "fault")}
        out.update({f"wrench.{hand}": name for hand, name in self.wrench.items()})
        return out

    def robot_outputs(self) -> dict[str, tuple[str, str]]:
        """The topics the robot publishes and the bridge subscribes to: key → (name, message type)."""
        out = {"joint_states": (self.joint_states, JOINT_STATE), "depth": (self.depth, IMAGE),
               "camera_info": (self.camera_info, CAMERA_INFO), "scene_reply": (self.scene_reply, STRING),
               "fault": (self.fault, STRING)}
        out.update({f"wrench.{hand}": (name, WRENCH) for hand, name in self.wrench.items()})
        return out

    def robot_inputs(self) -> dict[str, tuple[str, str]]:
        """The topics the bridge publishes and the robot subscribes to."""
        return {"joint_command": (self.joint_command, JOINT_STATE), "scene_request": (self.scene_request, STRING)}


@dataclass
class RobotConfig:
    """The robot as the bridge sees it over ROS: its rate, topics, URDF and which joints are which."""

    control_hz: float = option(40.0, "the robot's control rate (joint states per second); Robot.dt = 1/control_hz")
    topics: Topics = option(Topics, "where the robot's state, camera and commands go")
    robot_description: str = option("/robot_description", "ROS parameter holding the robot's URDF (its driver sets it)")
    urdf: str = option("", 'a URDF file to read instead of the parameter ("" = the parameter)')
    # Joints and links default to graspal.robot.model's (the robot graspal-ros-driver serves).
    arms: dict[str, list[str]] = option(
        {h: list(ARM_JOINTS[h]) for h in HANDS}, "each hand's arm joints, the controllers' τ")
    hand_links: dict[str, str] = option(dict(HAND_LINK), "URDF link whose origin is the hand's endpoint σ")
    head_joint: str = option(HEAD_JOINT, "the head's tilt joint: s of Takahashi et al. 2018 §IV-B")
    camera_link: str = option(CAMERA_LINK, "URDF link of the depth camera")
    optical_axes: bool = option(
        False, "camera_link has optical axes (z forward, x right; a *_optical_frame), not body axes (x forward, z up)")
    exact_sync: bool = option(
        True, "a state = joint states and every hand's wrench of one stamp (one tick); False: each topic's newest")
    state_timeout_s: float = option(1.0, "no new state for this long means the robot is gone (an error, not a hang), s")
    scene_timeout_s: float = option(30.0, "the robot must answer a scene request within this, s")
    max_depth_age_s: float = option(0.1, "a depth image may be this much older than the state it is recorded with, s")

    def __post_init__(self) -> None:
        require(self.control_hz > 0, "control_hz", self.control_hz, "a positive rate in Hz")
        require(set(self.arms) == set(self.hand_links) == set(self.topics.wrench) and len(self.arms) > 0, "arms",
                sorted(self.arms), f"the hands of hand_links={sorted(self.hand_links)} and topics.wrench={sorted(self.topics.wrench)}")
        for hand, joints in self.arms.items():
            require(len(joints) > 0 and len(set(joints)) == len(joints), f"arms.{hand}", joints, "distinct joint names")
        for key in ("state_timeout_s", "scene_timeout_s"):
            require(getattr(self, key) > 0, key, getattr(self, key), "a positive number of seconds")
        require(self.max_depth_age_s >= 0, "max_depth_age_s", self.max_depth_age_s, "a non-negative number of seconds")
