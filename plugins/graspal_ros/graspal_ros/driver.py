"""graspal-ros-driver: the simulated robot of ``+backend=pybullet`` as a ROS 1 robot for ``+backend=ros``.

One node owns one PybulletBackend (p.DIRECT). It publishes the robot's URDF on
``robot_description`` and, every control period, the state the bridge controls from (depth image
and camera info, each hand's wrench in the robot frame, joint states, all with one stamp), and
applies the joint position commands it receives. A scene request builds exactly the scene
``PybulletBackend.new_scene(seed, split)`` builds; a rewind restores its snapshot as
``PybulletBackend.execute`` does before a trial. A world that blows up mid-trial is reported on
``fault``, and the driver then publishes no state until the next request.

Two clocks (``lockstep``):
- free-running (default): a wall-clock timer at ``sim.control_hz`` applies the newest command and
  steps the physics, whether or not the bridge kept up, as a real robot does; stamps are wall time.
- lockstep: the same pacing, but a period starts only once the command answering the last state
  (stamped with it) has come, so a trial over ROS is the pybullet backend's trial step for step
  (PX4's simulator lockstep); stamps are simulated time.

    graspal-ros-driver [lockstep=true] [sim.control_hz=40] [topics.joint_states=/joint_states] ...
"""

from __future__ import annotations

import argparse
import dataclasses
import signal
import sys
from dataclasses import dataclass, field

from omegaconf import OmegaConf

from graspal.backends.pybullet.backend import PybulletBackend
from graspal.errors import InputError, require
from graspal.robot_model import HANDS
from graspal.schema import to_schema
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


def main(argv: list[str] | None = None) -> None:
    """``graspal-ros-driver [key=value ...]``: run the driver until SIGINT/SIGTERM."""
    parser = argparse.ArgumentParser(prog="graspal-ros-driver", description=__doc__.splitlines()[0],
                                     epilog="Options (key=value): " + ", ".join(f.name for f in dataclasses.fields(DriverConfig)))
    parser.add_argument("overrides", nargs="*", help="options as key=value, e.g. lockstep=true sim.control_hz=40")
    args = parser.parse_args(argv)
    try:
        config = to_schema(DriverConfig, OmegaConf.from_dotlist(args.overrides), "driver")
        from graspal_ros.driver_node import RosDriver  # rospy only now: --help and bad options need no ROS

        driver = RosDriver(config)
        driver.connect()
    except InputError as err:
        print(f"graspal-ros-driver: {err}", file=sys.stderr)
        sys.exit(2)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: driver.stop())
    driver.spin()


if __name__ == "__main__":
    main()
