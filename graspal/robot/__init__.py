"""The robot of both papers' experiments as graspal models it (``model``: its URDF in ``assets/`` and its joint and
link names); the Control Basis, the backends, the networks and the recordings build on it (the robot floor)."""
