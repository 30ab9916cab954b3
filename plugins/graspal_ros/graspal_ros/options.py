"""The bridge's plugin option, registered with graspal through the entry point ``graspal.configs``.

graspal imports this module when its command starts; graspal_ros.backend imports no ROS until it starts.
"""

from __future__ import annotations

from graspal.core.options import PluginOption
from graspal_ros.backend import RosBackend

OPTIONS = [
    PluginOption("backend", "ros", "graspal_ros.backend.RosBackend", RosBackend.Config,
                 "a ROS 1 robot: graspal's controllers closed-loop over its topics (start it first, e.g. "
                 "graspal-ros-driver)"),
]
