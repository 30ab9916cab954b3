"""The bridge's one error: the ROS graph is not what the backend's config describes."""

from graspal.core.errors import InputError


class RosBridgeError(InputError):
    """No ROS master at ``master_uri``, rospy missing, a topic unpublished or of another type, the URDF
    missing, or the robot driver silent past a timeout. The message names the topic, key or timeout;
    the ``graspal`` command reports it in one line, like any bad input."""
