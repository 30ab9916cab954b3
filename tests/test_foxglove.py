"""A real pybullet trial recorded to a real MCAP shard, as Foxglove reads it: the robot's frames, the scene,
the run's timeline, the layout shipped with graspal and the one a collect run writes."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as p
import pytest
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from google.protobuf import text_format
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from mcap_protobuf.schema import build_file_descriptor_set
from pybullet_utils.bullet_client import BulletClient
from conftest import run_graspal
from test_pybullet_backend import TARGET_X, single_object

from graspal.backends.pybullet.backend import PybulletBackend
from graspal.backends.pybullet.catalog import CATALOG
from graspal.control.goals import mirrored_goal
from graspal.control.programs import Grasp
from graspal.core.trial import Trial
from graspal.recording import FOXGLOVE_LAYOUT, LAYOUT_NAME, SLOT_NS, ShardWriter, layout, read_trials
from graspal.recording.scene3d import pose_of, rotation
from graspal.robot.model import HAND_LINK, URDF



@dataclass
class Recorded:
    trial: Trial  # as executed
    path: Path  # its shard
    clock: tuple[int, int]  # wall clock before the scene was built and after the shard was closed, ns
    aabb: np.ndarray  # pybullet's AABB (2, 3) of the target after the scene settled


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> Recorded:
    backend = PybulletBackend(single_object())
    backend.start(0)
    try:
        before = time.time_ns()
        backend.new_scene(3, "train")
        assert backend.objects is not None and backend.client is not None
        aabb = np.array(backend.client.getAABB(backend.objects.bodies[0]))
        trial = backend.execute(mirrored_goal(TARGET_X, 0.30, 0.2, 10.0), Grasp(Grasp.Config()), 3)
    finally:
        backend.stop()
    path = tmp_path_factory.mktemp("foxglove") / "shard-0.mcap"
    with ShardWriter(path, "seed: 3\n") as writer:
        writer.write(trial)
    return Recorded(trial, path, (before, time.time_ns()), aabb)


def messages(path: Path, topic: str) -> list[tuple[int, int, Any]]:
    """(log time, sequence, message) of one topic, decoded with the schema embedded in the file."""
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [(m.log_time, m.sequence, decoded) for _, _, m, decoded in reader.iter_decoded_messages(topics=[topic])]


def raw(path: Path, topic: str) -> list[bytes]:
    with path.open("rb") as f:
        return [m.data for _, _, m in make_reader(f).iter_messages(topics=[topic])]


def test_transforms_and_scene_use_foxglove_published_schemas(recorded: Recorded) -> None:
    with recorded.path.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    by_topic = {ch.topic: (ch, summary.schemas[ch.schema_id]) for ch in summary.channels.values()}
    for topic, cls in (("/tf", FrameTransform), ("/scene", SceneUpdate)):
        channel, schema = by_topic[topic]
        assert (schema.name, schema.encoding, channel.message_encoding) == (cls.DESCRIPTOR.full_name, "protobuf",
                                                                            "protobuf")
        assert schema.data == build_file_descriptor_set(cls).SerializeToString()  # Foxglove's own .proto files
        decoded = [m for _, _, m in messages(recorded.path, topic)]
        assert decoded  # the embedded schema's classes and the package's read the same messages
        assert [text_format.MessageToString(m) for m in decoded] == [
            text_format.MessageToString(cls.FromString(data)) for data in raw(recorded.path, topic)]


def test_log_times_are_the_trials_simulated_time_in_its_minute(recorded: Recorded) -> None:
    start, end = recorded.clock
    trial = recorded.trial
    assert start <= trial.wall_start <= end  # when it ran, on the wall clock: its start message says
    with recorded.path.open("rb") as f:
        times = [m.log_time for _, _, m in make_reader(f).iter_messages()]
    assert min(times) == 3 * SLOT_NS  # trial 3: minute 3 of its run's timeline
    assert max(times) == 3 * SLOT_NS + round(trial.traces["compress"].t[-1] * 1e9) < 4 * SLOT_NS
    assert next(read_trials(recorded.path)).wall_start == trial.wall_start


def fk_hands(joint_names: list[str], q: np.ndarray) -> dict[str, np.ndarray]:
    """The hands' poses at joints ``q``, from the URDF in a fresh pybullet client (no recording involved)."""
    client = BulletClient(connection_mode=p.DIRECT)
    try:
        body = client.loadURDF(str(URDF), useFixedBase=True)
        joints = {client.getJointInfo(body, j)[1].decode(): j for j in range(client.getNumJoints(body))}
        links = {client.getJointInfo(body, j)[12].decode(): j for j in range(client.getNumJoints(body))}
        for name, value in zip(joint_names, q):
            client.resetJointState(body, joints[name], float(value))
        poses = {}
        for hand, link in HAND_LINK.items():
            state = client.getLinkState(body, links[link], computeForwardKinematics=True)
            poses[f"{hand}_hand"] = np.eye(4)
            poses[f"{hand}_hand"][:3, :3] = np.reshape(client.getMatrixFromQuaternion(state[5]), (3, 3))
            poses[f"{hand}_hand"][:3, 3] = state[4]
        return poses
    finally:
        client.disconnect()


def test_transforms_place_the_camera_and_hands_at_each_frame(recorded: Recorded) -> None:
    trial = recorded.trial
    depth = {seq: t for t, seq, _ in messages(recorded.path, "/camera/depth")}
    per_frame: dict[int, dict[str, np.ndarray]] = {}
    for log_time, seq, tf in messages(recorded.path, "/tf"):
        assert log_time == depth[seq]  # each frame's transforms at its depth image's time
        assert tf.child_frame_id not in per_frame.setdefault(seq, {})
        per_frame[seq][tf.child_frame_id] = (tf.parent_frame_id, pose_of(tf))
    assert sorted(per_frame) == list(range(len(trial.frames))) and len(trial.frames) > 10
    for i, frames in per_frame.items():
        assert {name: parent for name, (parent, _) in frames.items()} == {
            "torso": "world", "head": "torso", "camera": "torso", "left_hand": "torso", "right_hand": "torso"}
        np.testing.assert_array_equal(frames["torso"][1], np.eye(4))
        np.testing.assert_allclose(frames["camera"][1], trial.camera.robot_T_camera, atol=1e-12)
        hands = fk_hands(trial.joint_names, trial.frames[i].joints)
        for name, pose in hands.items():
            np.testing.assert_allclose(frames[name][1], pose, atol=1e-9)
            np.testing.assert_allclose(frames[name][1][:3, :3], np.eye(3), atol=0.05)  # the wrists keep paddles level
        head = frames["head"][1]
        assert head[2, 3] == pytest.approx(0.80) and np.arccos(head[0, 0]) == pytest.approx(trial.frames[i].head_angle,
                                                                                              abs=1e-3)
    left = [per_frame[i]["left_hand"][1][:3, 3] for i in sorted(per_frame)]
    assert np.linalg.norm(left[-1] - left[0]) > 0.05  # the hands moved to the goal and pressed


def test_scene_shows_the_objects_as_boxes_and_the_goal_as_spheres(recorded: Recorded) -> None:
    trial = recorded.trial
    ((log_time, _, update),) = messages(recorded.path, "/scene")
    assert log_time == 3 * SLOT_NS
    assert [d.type for d in update.deletions] == [update.deletions[0].ALL]  # the trial before is cleared
    box, goal = update.entities
    assert (box.frame_id, box.id, goal.frame_id, goal.id) == ("world", "object/0", "torso", "goal")
    assert {kv.key: kv.value for kv in box.metadata} == {"name": "box", "role": "target"}
    (cube,) = box.cubes
    assert (cube.size.x, cube.size.y, cube.size.z) == CATALOG["box"].size
    o = trial.objects[0]
    assert (cube.pose.position.x, cube.pose.position.y, cube.pose.position.z) == o.position
    q = cube.pose.orientation
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) / 2 * o.size
    world = corners @ rotation(q.x, q.y, q.z, q.w).T + o.position
    np.testing.assert_allclose(recorded.aabb, [world.min(0), world.max(0)], atol=0.01)  # pybullet's box agrees
    spheres = [(s.pose.position.x, s.pose.position.y, s.pose.position.z) for s in goal.spheres]
    assert spheres == [trial.goal.left, trial.goal.right]


def test_the_shipped_layout_shows_topics_a_shard_has(recorded: Recorded) -> None:
    layout = json.loads(FOXGLOVE_LAYOUT.read_text())
    panels = layout["configById"]
    three_d = next(c for k, c in panels.items() if k.startswith("3D!"))
    assert three_d["followTf"] == "camera" and {"/tf", "/scene", "/camera/depth"} <= set(three_d["topics"])
    image = next(c for k, c in panels.items() if k.startswith("Image!"))
    assert image["imageMode"]["imageTopic"] == "/camera/depth"
    plot = next(c for k, c in panels.items() if k.startswith("Plot!"))
    plotted = {path["value"] for path in plot["paths"]}
    assert plotted == {f"/graspal/control/{name}.phi" for name in recorded.trial.traces}
    with recorded.path.open("rb") as f:
        topics = {ch.topic for ch in make_reader(f).get_summary().channels.values()}
    named = {*three_d["topics"], image["imageMode"]["imageTopic"], image["imageMode"]["calibrationTopic"],
             *(v.rsplit(".", 1)[0] for v in plotted)}
    assert named <= topics

    def leaves(node: object) -> set[str]:
        return {node} if isinstance(node, str) else {x for child in ("first", "second") for x in leaves(node[child])}
    assert leaves(layout["layout"]) == set(panels)


def test_a_layout_plots_the_controllers_named() -> None:
    shipped = json.loads(FOXGLOVE_LAYOUT.read_text())
    assert layout(["reach", "compress"]) == shipped  # the shipped layout: graspal's whole Control Basis
    only = layout(["compress", "compress"])
    assert [p["value"] for p in only["configById"]["Plot!phi"]["paths"]] == ["/graspal/control/compress.phi"]
    assert {k: v for k, v in only["configById"].items() if k != "Plot!phi"} == {
        k: v for k, v in shipped["configById"].items() if k != "Plot!phi"}
    with pytest.raises(ValueError, match="at least one controller"):
        layout([])


def test_two_workers_of_a_collect_run_share_no_time_and_its_layout_follows_its_controller(tmp_path: Path) -> None:
    """A real collect run (2 workers, REACH alone): its shards' trials each in their own minute, none in the
    future, and beside them a layout plotting REACH's φ, the controller that ran."""
    run = tmp_path / "run"
    out = run_graspal("+backend=pybullet", "stages=[collect]", "controller=reach", "collect.trials=4",
                      "collect.workers=2", f"hydra.run.dir={run}", cwd=tmp_path)
    returned = time.time_ns()
    assert out.returncode == 0, out.stderr[-3000:]
    spans: dict[int, list[int]] = {}
    for shard in sorted((run / "collect").glob("shard-*.mcap")):
        with shard.open("rb") as f:
            for _, _, m in make_reader(f).iter_messages():
                tid = m.log_time // SLOT_NS
                spans.setdefault(tid, []).append(m.log_time)
    assert sorted(spans) == [0, 1, 2, 3]  # trial i in minute i, whichever shard holds it
    assert max(max(times) for times in spans.values()) <= returned
    by_trial = {t.trial_id: t for shard in (run / "collect").glob("shard-*.mcap") for t in read_trials(shard)}
    for tid, times in spans.items():
        assert min(times) == tid * SLOT_NS
        assert max(times) == tid * SLOT_NS + round(by_trial[tid].traces["reach"].t[-1] * 1e9)
    written = json.loads((run / "collect" / LAYOUT_NAME).read_text())
    assert written == layout(["reach"])
    assert {name for t in by_trial.values() for name in t.traces} == {"reach"}
