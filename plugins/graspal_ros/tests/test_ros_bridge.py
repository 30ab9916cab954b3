"""The bridge in this process against a real roscore and the real driver process: the Robot resources
over ROS, free-running control, and the faults a user meets at start."""

from __future__ import annotations

import io
import os
import subprocess
import time
from collections.abc import Iterator

import numpy as np
import pytest
from graspal_ros.backend import RosBackend
from graspal_ros.errors import RosBridgeError
from graspal_ros.launch import DriverProcess, Roscore, ros_missing

from graspal.app.schema import build
from graspal.backends.pybullet.backend import PybulletBackend
from graspal.control.programs import Grasp
from graspal.core.trial import ControllerState
from graspal.robot.model import URDF

MISSING = ros_missing()
pytestmark = [pytest.mark.ros, pytest.mark.skipif(bool(MISSING), reason=f"needs ROS 1: {MISSING}"),
              pytest.mark.filterwarnings("ignore:notifyAll:DeprecationWarning")]  # rospy's own threads


def bridge_for(**options: object) -> RosBackend:
    return build({"_target_": "graspal_ros.backend.RosBackend", **options}, "backend")


@pytest.fixture
def bridge(driver: DriverProcess) -> Iterator[RosBackend]:
    backend = bridge_for()
    backend.start(0)
    yield backend
    backend.stop()


def test_scene_observation_is_pybullets_and_the_head_follows_commands(bridge: RosBackend) -> None:
    sim = PybulletBackend(PybulletBackend.Config())
    sim.start(0)
    want = sim.new_scene(11, "train")
    seen = bridge.new_scene(11, "train")
    np.testing.assert_array_equal(seen.depth, want.depth)  # bit for bit, NaN where the sensor missed
    assert seen.head_angle == want.head_angle
    robot = bridge.robot
    assert robot is not None and robot.joint_names == sim.robot.joint_names
    camera, sim_camera = robot.camera(), sim.robot.camera()
    poses, sim_poses = robot.link_poses(), sim.robot.link_poses()
    sim.stop()
    np.testing.assert_array_equal(camera.K, sim_camera.K)
    np.testing.assert_allclose(camera.robot_T_camera, sim_camera.robot_T_camera, atol=1e-6)
    assert list(poses) == list(sim_poses) == ["head", "left_hand", "right_hand", "camera"]
    for name, pose in poses.items():  # the URDF's kinematics over ROS place the frames where pybullet does
        np.testing.assert_allclose(pose, sim_poses[name], atol=1e-6)
    np.testing.assert_array_equal(poses["camera"], camera.robot_T_camera)
    target = seen.head_angle - 0.25
    robot.command_head(target)
    for _ in range(24):
        robot.step()
    assert robot.time() == pytest.approx(24 * robot.dt, abs=1e-9)  # lockstep: one period per step
    assert robot.head_angle() == pytest.approx(target, abs=0.01)
    optical_z = robot.camera().robot_T_camera[:3, 2]
    tilt = np.arctan2(-optical_z[2], optical_z[0])  # the optical axis' depression below the horizon
    assert tilt == pytest.approx(target, abs=0.01)


def test_depth_codec_through_real_messages() -> None:
    from graspal_ros import codec, ros

    depth = np.random.default_rng(0).uniform(0.4, 3.0, (6, 8)).astype(np.float32)
    depth[1, 2] = np.nan
    buffer = io.BytesIO()
    ros.Image(**codec.depth_fields(depth)).serialize(buffer)
    back = codec.depth_image(ros.Image().deserialize(buffer.getvalue()), "/d")
    np.testing.assert_array_equal(back, depth)
    mm = np.array([[0, 1500], [65535, 800]], dtype="<u2")
    image = ros.Image(height=2, width=2, encoding="16UC1", is_bigendian=0, step=6, data=np.pad(mm, ((0, 0), (0, 1))).tobytes())
    np.testing.assert_allclose(codec.depth_image(image, "/d"), [[np.nan, 1.5], [65.535, 0.8]], rtol=1e-6)
    with pytest.raises(RosBridgeError, match="topics.depth='/d': image encoding 'rgb8'"):
        codec.depth_image(ros.Image(height=1, width=1, encoding="rgb8", step=3, data=b"abc"), "/d")


@pytest.mark.alone
def test_free_running_robot_closes_the_loop_at_its_rate(roscore: Roscore) -> None:
    # Depth at the 10 Hz the trial records (every 4th 40 Hz period): a 160×120 TinyRenderer frame takes
    # about 19 ms on a 2-core CI machine, too long to render in every 25 ms period besides the physics.
    with DriverProcess(roscore.env, ["camera_every=4"]):
        backend = bridge_for()
        backend.start(0)
        try:
            backend.new_scene(12, "train")
            start = time.perf_counter()
            trial = backend.execute(backend.sample_goal(np.random.default_rng(12)), Grasp(Grasp.Config()), 0)
            wall = time.perf_counter() - start
        finally:
            backend.stop()
    assert trial.outcome in (ControllerState.CONVERGED, ControllerState.QUIESCENT), trial.reason
    t = np.concatenate([trace.t for trace in trial.traces.values()])
    steps = np.diff(t)
    assert np.all(steps >= 0) and np.median(steps[steps > 0]) == pytest.approx(0.025, rel=0.2)  # wall-clock stamps
    assert t[-1] == pytest.approx(wall, abs=0.5)
    assert len(trial.frames) >= 10 * t[-1]  # 10 Hz of robot time, plus state changes


def test_wrong_message_type_is_named(roscore: Roscore) -> None:
    from graspal_ros import ros

    ros.connect(roscore.uri, "graspal", 5.0)
    pub = subprocess.Popen(["rostopic", "pub", "-r", "10", "/wrong/joint_states", "std_msgs/String", "data: hi"],
                           env={**os.environ, **roscore.env}, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
    try:
        ros.wait_for(lambda: "" if "/wrong/joint_states" in ros.topic_types() else "rostopic pub never advertised", 20)
        backend = bridge_for(robot={"urdf": str(URDF), "topics": {"joint_states": "/wrong/joint_states"}})
        with pytest.raises(RosBridgeError, match="topics.joint_states='/wrong/joint_states': the ROS graph carries "
                                                 "std_msgs/String there; expected sensor_msgs/JointState"):
            backend.start(0)
    finally:
        pub.terminate()
        pub.wait()


def test_no_robot_is_an_error_at_start_not_a_hang(roscore: Roscore) -> None:
    backend = bridge_for(connect_timeout_s=1.0, robot={"urdf": str(URDF), "topics": {"joint_states": "/nobody/joint_states"}})
    with pytest.raises(RosBridgeError, match="topics.joint_states='/nobody/joint_states': nothing publishes it"):
        backend.start(0)
