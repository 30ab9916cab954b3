"""The options of graspal-ros-driver (graspal_ros.driver): its ROS node and topics, its clock, the simulated robot."""

from __future__ import annotations

from dataclasses import dataclass, field

from graspal.backends.pybullet.backend import PybulletBackend
from graspal.core.errors import require
from graspal.robot.model import HANDS
from graspal_ros.config import Topics


@dataclass
class DriverConfig:
    """The options of graspal-ros-driver: its ROS node and topics, its clock, and the simulated robot."""

    lockstep: bool = False  # step only once the command answering the last state has come (stamps: sim time)
    master_uri: str = ""  # the ROS master; "" = $ROS_MASTER_URI, else http://localhost:11311
    node_name: str = "graspal_driver"  # the driver's ROS node (anonymous: pid and time are appended)
    connect_timeout_s: float = 5.0  # the master must answer within this at start, s
    topics: Topics = field(default_factory=Topics)  # the bridge's topics (names as in backend.robot.topics)
    robot_description: str = "/robot_description"  # ROS parameter the URDF is published on
    base_frame: str = "base_link"  # frame_id of the wrenches: the robot frame, the URDF's root link
    camera_frame: str = "camera_optical"  # frame_id of the depth image and camera info
    camera_every: int = 1  # publish a depth image every this many control periods (1: with every state)
    sim: PybulletBackend.Config = field(default_factory=PybulletBackend.Config)  # the simulated robot and scenes, as +backend=pybullet

    def __post_init__(self) -> None:
        require(self.camera_every >= 1, "camera_every", self.camera_every, "a positive number of periods")
        require(set(self.topics.wrench) == set(HANDS), "topics.wrench", sorted(self.topics.wrench),
                f"one topic per hand of the simulated robot {list(HANDS)}")
        require(not self.lockstep or 10**9 % self.sim.control_hz == 0, "sim.control_hz",
                self.sim.control_hz, "a rate whose period is a whole number of ns (lockstep's clock)")
