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

from omegaconf import OmegaConf

from graspal.app.schema import to_schema
from graspal.core.errors import InputError
from graspal_ros.driver_config import DriverConfig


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
