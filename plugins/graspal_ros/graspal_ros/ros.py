"""The one module that imports rospy: finding ROS 1, this process's node, and checks of the ROS graph.

Debian's ROS 1 (python3-rospy, python3-sensor-msgs, python3-geometry-msgs) installs for the system
Python; a venv of another Python reaches it by appending ``/usr/lib/python3/dist-packages`` at the
end of ``sys.path`` (DESIGN §10), which this module does when rospy is not importable otherwise.

``rospy.init_node`` may run once per process and cannot be re-initialised: :func:`connect` starts
the node the first time (anonymous, ``disable_signals=True``) and afterwards only checks that the
master asked for is the one the node already talks to.
"""

from __future__ import annotations

import logging
import os
import socket
import sys
import time
import warnings
import xmlrpc.client
from collections.abc import Callable, Mapping
from typing import Any

from graspal_ros.errors import RosBridgeError

ROS_PYTHON = os.environ.get("GRASPAL_ROS_PYTHONPATH", "/usr/lib/python3/dist-packages")  # Debian's ROS 1 packages


def _import_rospy() -> Any:
    try:
        import rospy
    except ImportError:
        if ROS_PYTHON not in sys.path:
            sys.path.append(ROS_PYTHON)
        try:
            import rospy
        except ImportError as err:
            raise RosBridgeError(
                f"rospy: not importable ({err}), not even from {ROS_PYTHON}: install ROS 1, e.g. `apt-get install "
                "ros-core python3-rospy python3-sensor-msgs python3-geometry-msgs`") from None
    return rospy


rospy = _import_rospy()
import rosgraph
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import CameraInfo, Image, JointState
from std_msgs.msg import String

from graspal_ros.config import CAMERA_INFO, IMAGE, JOINT_STATE, STRING, WRENCH

MESSAGES = {JOINT_STATE: JointState, IMAGE: Image, CAMERA_INFO: CameraInfo, WRENCH: WrenchStamped, STRING: String}


def master_uri(configured: str = "") -> str:
    """The master to use: ``configured``, else ``$ROS_MASTER_URI``, else ROS's default."""
    return configured or os.environ.get("ROS_MASTER_URI") or "http://localhost:11311"


def master_online(uri: str, timeout: float) -> bool:
    """Whether a ROS master answers at ``uri`` within ``timeout`` seconds (never hangs longer)."""
    proxy = xmlrpc.client.ServerProxy(uri)
    previous = socket.getdefaulttimeout()
    socket.setdefaulttimeout(timeout)
    try:
        code, _, _ = proxy.getPid("/graspal_probe")
        return code == 1
    except (OSError, xmlrpc.client.Error, ValueError):
        return False
    finally:
        socket.setdefaulttimeout(previous)


def connect(uri: str, name: str, timeout: float, key: str = "master_uri") -> str:
    """Start this process's node on the master at ``uri`` (once), or check it is already there.

    ``key`` names the config option that chose ``uri``, for the messages."""
    if rospy.core.is_initialized():
        current = rosgraph.get_master_uri()
        if current.rstrip("/") != uri.rstrip("/"):
            raise RosBridgeError(f"{key}={uri!r}: this process's ROS node already talks to {current}, and rospy "
                                 "cannot be re-initialised (DESIGN §10); run one master per process")
        if not master_online(uri, timeout):
            raise RosBridgeError(f"{key}={uri!r}: the ROS master stopped answering")
        return uri
    if not master_online(uri, timeout):
        raise RosBridgeError(f"{key}={uri!r}: no ROS master answers there within {timeout} s; start one "
                             f"(`roscore`, or the robot's) or point ROS_MASTER_URI or {key} at it")
    os.environ["ROS_MASTER_URI"] = uri  # rospy and rosgraph read it from the environment
    root = logging.getLogger()
    handlers, level = list(root.handlers), root.level
    logging.getLogger("rospy").setLevel(logging.WARNING)  # its INFO lines are about its own plumbing
    rospy.init_node(name, argv=[], anonymous=True, disable_signals=True)
    root.handlers[:] = handlers  # rospy's logging config replaces the root handlers with its log file
    root.setLevel(level)
    return uri


def topic_types() -> dict[str, str]:
    """Every topic the master knows (published or subscribed) with its message type."""
    return dict(rosgraph.Master(rospy.get_name()).getTopicTypes())


def check_types(expected: Mapping[str, tuple[str, str]], prefix: str) -> None:
    """Refuse a topic the graph already carries with another message type than the bridge's."""
    known = topic_types()
    for key, (name, kind) in expected.items():
        if name in known and known[name] != kind:
            raise RosBridgeError(f"{prefix}{key}={name!r}: the ROS graph carries {known[name]} there; "
                                 f"expected {kind}")


def wait_for(ready: Callable[[], str], timeout: float) -> None:
    """Poll until ``ready()`` returns "" (nothing missing) or raise what it last said was missing."""
    deadline = time.monotonic() + timeout
    while (missing := ready()) and time.monotonic() < deadline:
        time.sleep(0.02)
    if missing:
        raise RosBridgeError(missing)


def subscriber(name: str, kind: str, callback: Callable[[Any], None], big: bool = False) -> Any:
    """A low-latency subscriber (TCP_NODELAY; a large receive buffer for images)."""
    return rospy.Subscriber(name, MESSAGES[kind], callback, queue_size=2, tcp_nodelay=True,
                            buff_size=2**24 if big else 2**16)


def publisher(name: str, kind: str, latch: bool = False) -> Any:
    """A synchronous publisher: ``publish`` writes to the subscribers' sockets before it returns."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # rospy asks for an explicit queue_size; None is synchronous publishing
        return rospy.Publisher(name, MESSAGES[kind], queue_size=None, latch=latch, tcp_nodelay=True)


def now_ns() -> int:
    """ROS time now, ns (wall time unless the master's /use_sim_time is set)."""
    return rospy.Time.now().to_nsec()


def stamp(ns: int) -> Any:
    """A header stamp from ns."""
    return rospy.Time(ns // 10**9, ns % 10**9)
