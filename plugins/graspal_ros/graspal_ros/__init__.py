"""graspal-ros: a ROS 1 robot as graspal's ``ros`` backend, and a simulated robot driver node.

- :class:`graspal_ros.backend.RosBackend` (``+backend=ros``): graspal's controllers closed-loop over
  a robot's topics (:mod:`graspal_ros.config` lists them).
- :mod:`graspal_ros.driver` (``graspal-ros-driver``): the pybullet robot of :mod:`graspal.robot.model` as such
  a ROS robot (:mod:`graspal_ros.driver_node`); it needs the ``driver`` extra (pybullet).

Importing this package imports no rospy; :mod:`graspal_ros.ros` does, when a node starts.
"""
