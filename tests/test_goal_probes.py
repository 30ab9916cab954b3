"""Goal probes (graspal.networks.probes): the pybullet robot's own camera, and what they see of a rendered scene."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pytest
import torch
from conftest import STAGES, compose_run

from graspal.app.orchestrator import run_pipeline
from graspal.app.schema import build
from graspal.backends.pybullet.backend import PybulletBackend
from graspal.backends.pybullet.config import CameraConfig
from graspal.backends.pybullet.scene import SceneSampler
from graspal.control.goals import mirrored_goal
from graspal.core import artifacts
from graspal.core.errors import ConfigError, InputError
from graspal.networks.config import ProbeConfig
from graspal.networks.conv import ConvNet
from graspal.networks.probes import GoalProbes, camera_mismatch
from graspal.robot.model import URDF, paddle_extents
from graspal.training.checkpoint import recorded_config

BOX_X = 0.34  # the lone box's centre (x, 0); the box is 0.24 × 0.20 × 0.36 m


def probe_net(**changes) -> ConvNet:
    return ConvNet(ConvNet.Config(probes=ProbeConfig(enabled=True, **changes)), seed=0).eval()


def goal_rows(x: float, z: float) -> torch.Tensor:
    goal = mirrored_goal(x, 0.30, z, 10.0)
    return torch.tensor([[*goal.left, *goal.right, goal.force]])


@pytest.fixture(scope="module")
def lone_box():
    """(depth, head angle, camera) of a settled scene holding one box at (BOX_X, 0): real physics and rendering."""
    scenes = SceneSampler.Config(train_objects=["box"], train_distractors=[0, 0],
                                 test_distractors=[0, 0], target_x=[BOX_X, BOX_X], target_y=[0.0, 0.0])
    backend = PybulletBackend(PybulletBackend.Config(scenes=scenes))
    backend.start(0)
    try:
        seen = backend.new_scene(3, "train")
        camera = backend.robot.camera()
    finally:
        backend.stop()
    return torch.from_numpy(seen.depth)[None], torch.tensor([[seen.head_angle]], dtype=torch.float64), camera


def test_the_probes_camera_is_the_robots(lone_box) -> None:
    _, s, camera = lone_box
    probes = GoalProbes(ProbeConfig(enabled=True), (camera.height, camera.width)).double()
    rotation, eye = probes.camera_pose(s)
    np.testing.assert_allclose(rotation[0].numpy(), camera.robot_T_camera[:3, :3], atol=1e-6)
    np.testing.assert_allclose(eye[0].numpy(), camera.robot_T_camera[:3, 3], atol=1e-6)
    points = torch.tensor([[[0.3, 0.0, 0.1], [0.5, 0.2, 0.3], [0.9, -0.3, 0.0]]], dtype=torch.float64)
    u, v, depth = probes.project(points, s)
    inverse = np.linalg.inv(camera.robot_T_camera)
    optical = points[0].numpy() @ inverse[:3, :3].T + inverse[:3, 3]
    pixels = optical @ camera.K.T
    np.testing.assert_allclose(u[0].numpy(), pixels[:, 0] / pixels[:, 2], atol=1e-3)  # px
    np.testing.assert_allclose(v[0].numpy(), pixels[:, 1] / pixels[:, 2], atol=1e-3)
    np.testing.assert_allclose(depth[0].numpy(), optical[:, 2], atol=1e-6)


def test_the_defaults_are_the_robots_head_camera_and_paddles() -> None:
    joints = {j.get("name"): [float(v) for v in j.find("origin").get("xyz").split()]
              for j in ElementTree.parse(URDF).getroot().iter("joint")}
    config = ProbeConfig()
    assert config.pivot == joints["head_tilt"] and config.mount == joints["camera_mount"]
    length, _, height = paddle_extents()
    assert config.span == [length, height] and config.vfov_deg == CameraConfig().vfov_deg


def test_probes_see_the_box_between_the_paddles_and_past_a_goal_above_it(lone_box) -> None:
    z, s, _ = lone_box
    s = s.float()
    net = probe_net()
    depth = net.trunk(z)[:, net.features:]
    inside = net.probes(depth, goal_rows(BOX_X, 0.20), s)  # every probe lies inside the box
    above = net.probes(depth, goal_rows(BOX_X, 0.55), s)  # the paddles pass 13 cm over its top
    assert (inside < 0).all(), inside
    assert (above > 0).all(), above
    # One grid column (x) after another, z rising within each: the box's top shows in the top rows' values.
    grid = net.probes(depth, goal_rows(BOX_X, 0.36), s).view(3, 5)
    assert (grid[:, 0] < 0).all() and (grid[:, -1] > grid[:, 0]).all()


def test_a_probe_is_the_depth_seen_less_its_own_depth_clipped() -> None:
    probes = GoalProbes(ProbeConfig(enabled=True, grid=[1, 3], span=[0.0, 0.2], scale=0.05), (120, 160))
    s, g = torch.tensor([[1.0]]), goal_rows(0.4, 0.2)
    _, _, own = probes.project(probes.points(g), s)
    for wall in (0.6, 0.75, 0.9):
        values = probes(torch.full((1, 60 * 80), wall), g, s)
        torch.testing.assert_close(values, ((wall - own) / 0.05).clamp(-3, 3))
    assert probes.points(g)[0, :, 2].tolist() == pytest.approx([0.1, 0.2, 0.3])


def test_the_head_sees_the_probes_and_its_split_is_the_head(lone_box) -> None:
    z, s, _ = lone_box
    s = s.float()
    net = probe_net(grid=[2, 3])
    shapes = dict(net.layer_shapes())
    assert shapes["probes"] == (6,) and shapes["depth_map"] == (60, 80)
    assert shapes["joined"] == (net.features + 6 + 8,) and net.signature()["architecture"] == "conv3+probes"
    f = net.trunk(z.repeat(2, 1, 1))
    assert f.shape == (2, net.features + 60 * 80)
    g = torch.cat([goal_rows(BOX_X, 0.20), goal_rows(BOX_X, 0.55)])
    torch.testing.assert_close(net.readout(net.join(net.lift(f), g, s.repeat(2, 1))), net.head(f, g, s.repeat(2, 1)))
    plain = ConvNet(ConvNet.Config(), seed=0)
    assert plain.trunk(z).shape == (1, net.features) and "probes" not in dict(plain.layer_shapes())


@pytest.mark.parametrize(("changes", "key"), [({"grid": [0, 5]}, "grid"), ({"span": [0.1]}, "span"),
                                             ({"pivot": [0.0, 0.8]}, "pivot"), ({"vfov_deg": 0.0}, "vfov_deg"),
                                             ({"scale": -1.0}, "scale")])
def test_bad_probe_options_name_their_key(changes: dict, key: str) -> None:
    with pytest.raises(ConfigError, match=f"network.probes.{key}="):
        build({"_target_": "graspal.networks.conv.ConvNet", "probes": {"enabled": True, **changes}}, "network")


def test_labels_record_the_head_camera_and_probes_of_another_camera_are_refused(tmp_path: Path,
                                                                              collected: Path) -> None:
    cameras = artifacts.read_cameras(collected / "label")
    assert len(cameras) == 8 and len({round(s, 6) for s, _ in cameras}) == 8  # eight trials, eight head angles
    probes = GoalProbes(ProbeConfig(enabled=True), (120, 160))
    assert all(camera_mismatch(probes, s, camera) is None for s, camera in cameras)
    for stage, wrong, what in (("train", "network.probes.pivot=[0.0,0.0,0.7]", "origin by 100.0 mm"),
                               ("query", "network.probes.vfov_deg=50", "focal length by")):
        cfg = compose_run([f"stages=[{stage}]", f"from_run={collected}", "network.probes.enabled=true", wrong])
        with pytest.raises(InputError, match=rf"network.probes: .*cameras.json .*{what}"):
            run_pipeline(cfg, tmp_path / stage, STAGES)
        assert not list((tmp_path / stage).glob(f"{stage}/*.ckpt")) and not list((tmp_path / stage).glob("query/*.csv"))


def test_a_checkpoints_record_rebuilds_the_probes_options() -> None:
    config = ConvNet.Config(conv_layers=1, probes=ProbeConfig(enabled=True, grid=[2, 4], vfov_deg=50.0))
    assert recorded_config(ConvNet.Config, dataclasses.asdict(config)) == config
