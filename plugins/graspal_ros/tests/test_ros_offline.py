"""The bridge's URDF kinematics against pybullet's on the robot's own URDF, its config, the driver's command line
(no ROS needed)."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pybullet as p
import pytest
from graspal_ros.backend import RosBackend
from graspal_ros.kinematics import BODY_R_OPTICAL, Kinematics
from pybullet_utils.bullet_client import BulletClient

from graspal.app import schema
from graspal.app.plugins import plugin_options
from graspal.app.schema import build, check, option_node
from graspal.backends.pybullet.camera import LINK_R_OPTICAL
from graspal.core.errors import ConfigError
from graspal.robot.model import ARM_JOINTS, HAND_LINK, HANDS, URDF

ARM = {HAND_LINK[h]: list(ARM_JOINTS[h]) for h in HANDS}


def test_poses_and_jacobians_match_pybullet() -> None:
    model = Kinematics(URDF.read_text())
    client = BulletClient(connection_mode=p.DIRECT)
    try:
        body = client.loadURDF(str(URDF), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE)
        info = [client.getJointInfo(body, j) for j in range(client.getNumJoints(body))]
        movable = [i[0] for i in info if i[2] != p.JOINT_FIXED]
        names = [info[j][1].decode() for j in movable]
        link = {i[12].decode(): i[0] for i in info}
        rng = np.random.default_rng(0)
        for _ in range(20):
            q = rng.uniform(-1.4, 1.4, len(movable))
            for j, v in zip(movable, q):
                client.resetJointState(body, j, float(v))
            by_name = dict(zip(names, q))
            for name in ("l_hand", "r_hand", "camera"):
                state = client.getLinkState(body, link[name], computeForwardKinematics=True)
                T = model.pose(name, by_name)
                np.testing.assert_allclose(T[:3, 3], state[4], atol=1e-6)
                np.testing.assert_allclose(T[:3, :3], np.reshape(client.getMatrixFromQuaternion(state[5]), (3, 3)), atol=1e-6)
            zeros = [0.0] * len(movable)
            for hand, arm in ARM.items():
                linear, _ = client.calculateJacobian(body, link[hand], [0.0, 0.0, 0.0], q.tolist(), zeros, zeros)
                J = np.asarray(linear)[:, [names.index(n) for n in arm]]
                np.testing.assert_allclose(model.jacobian(hand, by_name, arm), J, atol=1e-12)
        lo, hi = model.limits(ARM["l_hand"])
        assert lo.tolist() == [info[j][8] for j in (link["l_shoulder"], link["l_upper_arm"], link["l_forearm"])]
        assert hi.tolist() == [info[j][9] for j in (link["l_shoulder"], link["l_upper_arm"], link["l_forearm"])]
    finally:
        client.disconnect()


def test_optical_axes_are_the_simulated_cameras() -> None:
    np.testing.assert_array_equal(BODY_R_OPTICAL, LINK_R_OPTICAL)


def test_bad_urdf_and_unknown_names_are_named() -> None:
    with pytest.raises(ConfigError, match="robot_description: not a URDF"):
        Kinematics("<robot", "robot_description")
    model = Kinematics(URDF.read_text())
    with pytest.raises(ConfigError, match="link 'l_paw': not in the URDF"):
        model.pose("l_paw", {})
    with pytest.raises(ConfigError, match="joint 'l_knee': not in the URDF"):
        model.limits(["l_knee"])


def test_backend_config_checks() -> None:
    target = "graspal_ros.backend.RosBackend"
    with pytest.raises(ConfigError, match=r"backend.frame_hz=50.0: expected a rate in \(0, robot.control_hz=40.0\]"):
        build({"_target_": target, "frame_hz": 50.0}, "backend")
    with pytest.raises(ConfigError, match="backend.robot.topics.depth='camera': expected an absolute ROS topic name"):
        build({"_target_": target, "robot": {"topics": {"depth": "camera"}}}, "backend")
    with pytest.raises(ConfigError, match=r"backend.robot.arms=\['left', 'right'\]: expected the hands of .* topics.wrench="):
        build({"_target_": target, "robot": {"topics": {"wrench": {"middle": "/middle_hand/wrench"}}}}, "backend")
    backend = build({"_target_": target}, "backend")  # builds without ROS: rospy is imported at start()
    assert backend.max_workers == 1 and backend.robot is None


def test_the_registered_option_is_the_configs_defaults() -> None:
    (ros,) = [o for o in plugin_options() if (o.group, o.name) == ("backend", "ros")]
    node = option_node(ros)
    assert node == {"_target_": "graspal_ros.backend.RosBackend", **dataclasses.asdict(RosBackend.Config())}
    assert schema.plugin_class(node, "backend") is RosBackend
    check(node, "backend")


def test_driver_command_line_needs_no_ros(tmp_path: Path) -> None:
    """``graspal-ros-driver --help`` and a bad option answer where rospy cannot be imported; a run says why in one line."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["GRASPAL_ROS_PYTHONPATH"] = str(tmp_path / "no-ros")  # where graspal_ros.ros looks for Debian's rospy
    no_ros = subprocess.run([sys.executable, "-c", "import graspal_ros.ros"], env=env, capture_output=True, text=True)
    assert no_ros.returncode != 0 and "rospy: not importable" in no_ros.stderr  # this environment has no ROS
    driver = Path(sys.executable).with_name("graspal-ros-driver")  # the console script, as a user runs it

    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([str(driver), *args], env=env, capture_output=True, text=True, timeout=120)

    helped = run("--help")
    assert helped.returncode == 0 and "Traceback" not in helped.stderr, helped.stderr
    assert "usage: graspal-ros-driver" in helped.stdout and "lockstep" in helped.stdout and "sim" in helped.stdout
    bad = run("camera_every=0")
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    assert bad.stderr.strip().splitlines()[-1] == "graspal-ros-driver: driver.camera_every=0: expected a positive number of periods"
    started = run("lockstep=true")
    assert started.returncode == 2 and "Traceback" not in started.stderr
    assert started.stderr.strip().splitlines()[-1].startswith("graspal-ros-driver: rospy: not importable")
