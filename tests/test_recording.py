"""Shards written by ShardWriter and read back by the real MCAP readers (graspal's and the plain one)."""

from __future__ import annotations

import json
import logging
import math
import signal
import subprocess
import sys
import time
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Chunk
from mcap.stream_reader import StreamReader
from mcap.writer import Writer
from mcap_protobuf.decoder import DecoderFactory

from graspal.core.trial import Camera, ControllerState, Frame, Goal, SceneObject, Trace, Trial
from graspal.recording import FORMAT_VERSION, SLOT_NS, ShardError, ShardWriter, read_header, read_trials, scan
from graspal.recording.format import TRIAL_START
from graspal.recording.scene3d import quaternion, rotation
from graspal.recording.writer import WRITER

H, W = 120, 160
CONFIG = "backend:\n  _target_: graspal.backends.pybullet.PybulletBackend\nseed: 7\n"
WALL = 1_700_000_000 * 10**9  # a wall-clock time, ns since the epoch (November 2023)
FRAMES = ("head", "camera", "left_hand", "right_hand")
FOXGLOVE_ABSOLUTE = 20 * 365 * 86_400 * 10**9  # ns: Foxglove shows earlier times as durations (isAbsoluteTime)


def random_pose(rng: np.random.Generator) -> np.ndarray:
    """A rigid transform: a random rotation (QR of a Gaussian matrix, det +1) and translation."""
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    T = np.eye(4)
    T[:3, :3] = Q * np.linalg.det(Q)
    T[:3, 3] = rng.normal(size=3)
    return T


def synthetic_trial(
    trial_id: int,
    split: str = "train",
    outcome: ControllerState = ControllerState.CONVERGED,
    n_frames: int = 4,
    target: str = "mug",
) -> Trial:
    """A small hand-made trial: NaN holes in depth, non-finite φ values, two controllers, contacts."""
    rng = np.random.default_rng(trial_id)
    depth = [rng.uniform(0.3, 2.0, (H, W)).astype(np.float32) for _ in range(n_frames)]
    for z in depth:
        z[rng.random((H, W)) < 0.05] = np.nan
    reach, compress = Trace(), Trace()
    for k in range(6):
        reach.append(0.1 * k, float(rng.normal()), float(rng.normal()), ControllerState.TRANSIENT)
    reach.append(0.6, 0.01, 0.0, ControllerState.CONVERGED)
    compress.append(0.7, math.nan, math.inf, ControllerState.UNDEFINED)
    compress.append(0.8, 1.5, -math.inf, ControllerState.TRANSIENT)
    compress.append(0.9, 0.2, 0.0, outcome)
    K = np.array([[140.0, 0, 80], [0, 140.0, 60], [0, 0, 1]])
    pose = random_pose(rng)
    return Trial(
        trial_id=trial_id,
        seed=10_000 + trial_id,
        split=split,
        goal=Goal.from_vector(rng.uniform(0.1, 0.5, 7)),
        camera=Camera(width=W, height=H, K=K, robot_T_camera=pose),
        objects=[
            SceneObject(target, (0.3, 0.0, 0.05), (0.0, 0.0, 0.38268343236, 0.92387953251), "target", (0.1, 0.2, 0.3)),
            SceneObject("block", tuple(rng.normal(size=3)), (0.0, 0.0, 0.0, 1.0), "distractor"),
        ],
        joint_names=["head", "left_shoulder", "right_shoulder"],
        frames=[
            Frame(
                t=0.1 * i + (0.05 if i == n_frames - 1 else 0.0),
                depth=depth[i],
                head_angle=float(rng.uniform(-0.5, 0.2)),
                joints=rng.normal(size=3),
                controller="reach" if i < n_frames // 2 else "compress",
                state=ControllerState.TRANSIENT,
                poses={name: pose if name == "camera" else random_pose(rng) for name in FRAMES},
            )
            for i in range(n_frames)
        ],
        traces={"reach": reach, "compress": compress},
        wall_start=WALL + trial_id * 10**10,  # trials 10 s apart
        contacts=[(0.8, 0.5, 0.4), (0.9, float(rng.uniform(1, 3)), 2.0)],
        outcome=outcome,
        reason="" if outcome is not ControllerState.UNDEFINED else "hands too close: safety stop",
    )


def assert_same_trial(a: Trial, b: Trial) -> None:
    """Every field equal; NaN equals NaN (depth, φ, φ̇); poses to rounding (stored as quaternions)."""
    for f in fields(Trial):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if f.name == "camera":
            assert (x.width, x.height) == (y.width, y.height)
            np.testing.assert_array_equal(x.K, y.K)
            np.testing.assert_array_equal(x.robot_T_camera, y.robot_T_camera)
        elif f.name == "frames":
            assert len(x) == len(y)
            for p, q in zip(x, y):
                assert (p.t, p.head_angle, p.controller, p.state) == (q.t, q.head_angle, q.controller, q.state)
                np.testing.assert_array_equal(p.joints, q.joints)
                assert q.depth.dtype == np.float32 and q.depth.shape == p.depth.shape
                assert p.depth.tobytes() == q.depth.tobytes()  # NaN bits included
                assert list(p.poses) == list(q.poses)
                for name in p.poses:
                    np.testing.assert_allclose(q.poses[name], p.poses[name], rtol=0, atol=1e-12)
        elif f.name == "traces":
            assert list(x) == list(y)
            for name in x:
                for column in ("t", "phi", "phidot"):
                    np.testing.assert_array_equal(getattr(x[name], column), getattr(y[name], column))
                assert x[name].state == y[name].state
        else:
            assert x == y, f.name


def write_shard(path: Path, trials: list[Trial], **kw) -> list[int]:
    """Write ``trials`` to a shard; return the file's size after its header and after each trial."""
    with ShardWriter(path, CONFIG, {"worker": "0"}, **kw) as writer:
        sizes = [path.stat().st_size]
        for trial in trials:
            writer.write(trial)
            sizes.append(path.stat().st_size)
    return sizes


def test_round_trip_every_field(tmp_path: Path) -> None:
    trials = [
        synthetic_trial(0),
        synthetic_trial(1, "test", ControllerState.QUIESCENT, n_frames=3),
        synthetic_trial(2, outcome=ControllerState.UNDEFINED),
    ]
    path = tmp_path / "shard-0.mcap"
    write_shard(path, trials)
    back = list(read_trials(path))
    assert len(back) == 3
    for a, b in zip(trials, back):
        assert_same_trial(a, b)
    assert np.isnan(back[0].frames[0].depth).sum() == np.isnan(trials[0].frames[0].depth).sum() > 0
    assert math.isnan(back[0].traces["compress"].phi[0]) and back[0].traces["compress"].phidot[1] == -math.inf
    info = scan(path)
    assert info.trial_ids == (0, 1, 2) and info.complete
    assert info.header == read_header(path)
    assert info.header.config == CONFIG
    assert info.header.format_version == FORMAT_VERSION
    assert info.header.metadata == {"format_version": str(FORMAT_VERSION), "writer": WRITER, "worker": "0"}
    assert not list(tmp_path.glob(".shard-0.mcap.*"))  # its temporary file was renamed onto it


def test_plain_mcap_reader_decodes_depth_and_json(tmp_path: Path) -> None:
    trials = [synthetic_trial(0), synthetic_trial(1, n_frames=2)]
    path = tmp_path / "shard-0.mcap"
    write_shard(path, trials)
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        schemas = {ch.topic: summary.schemas[ch.schema_id] for ch in summary.channels.values()}
        assert schemas["/camera/depth"].name == "foxglove.RawImage"
        assert schemas["/camera/calibration"].name == "foxglove.CameraCalibration"
        assert schemas["/tf"].name == "foxglove.FrameTransform"
        assert schemas["/scene"].name == "foxglove.SceneUpdate"
        assert {s.encoding for t, s in schemas.items() if t.startswith("/graspal/")} == {"jsonschema"}
        assert "/graspal/control/reach" in schemas and "/graspal/control/compress" in schemas
        images = [
            np.frombuffer(m.data, dtype="<f4").reshape(m.height, m.width)
            for _, _, _, m in reader.iter_decoded_messages(topics=["/camera/depth"])
        ]
        strict = {"parse_constant": lambda token: pytest.fail(f"{token} is not JSON (Foxglove rejects it)")}
        messages = [
            (ch.topic, json.loads(msg.data, **strict))
            for _, ch, msg in reader.iter_messages()
            if ch.message_encoding == "json"
        ]
        ends = [m for topic, m in messages if topic == "/graspal/trial/end"]
        calibrations = [m for _, _, _, m in reader.iter_decoded_messages(topics=["/camera/calibration"])]
        transforms = [m for _, _, _, m in reader.iter_decoded_messages(topics=["/tf"])]
        scenes = [m for _, _, _, m in reader.iter_decoded_messages(topics=["/scene"])]
    originals = [f.depth for t in trials for f in t.frames]
    assert len(images) == len(originals) == 6
    for got, want in zip(images, originals):
        assert got.shape == (120, 160) and got.dtype == np.float32
        np.testing.assert_array_equal(got, want)  # NaN where the original has NaN
    assert [e["trial_id"] for e in ends] == [0, 1] and ends[0]["label"] == 1
    written = {m.get(key) for _, m in messages for key in ("phi", "phidot")}
    assert {"NaN", "Infinity", "-Infinity"} <= written
    assert list(calibrations[0].K) == trials[0].camera.K.reshape(-1).tolist()
    assert len(transforms) == 6 * (1 + len(FRAMES))  # per frame: world → torso, torso → each named frame
    assert {(t.parent_frame_id, t.child_frame_id) for t in transforms} == {
        ("world", "torso"), *(("torso", name) for name in FRAMES)}
    assert len(scenes) == 2 and [e.id for e in scenes[0].entities] == ["object/0", "object/1", "goal"]
    box = scenes[0].entities[0].cubes[0]
    assert (box.size.x, box.size.y, box.size.z) == (0.1, 0.2, 0.3) and box.pose.orientation.z == 0.38268343236
    assert not scenes[0].entities[1].cubes  # the block's size is unknown: only its label is drawn
    left = scenes[0].entities[2].spheres[0].pose.position
    assert (left.x, left.y, left.z) == trials[0].goal.left


def test_same_trials_give_the_same_bytes(tmp_path: Path) -> None:
    trials = [synthetic_trial(i) for i in range(2)]
    write_shard(tmp_path / "a.mcap", trials)
    write_shard(tmp_path / "b.mcap", trials)
    assert (tmp_path / "a.mcap").read_bytes() == (tmp_path / "b.mcap").read_bytes()


@pytest.mark.parametrize(("cut", "kept"), [("mid-fourth", 3), ("mid-third", 2), ("in-summary", 4)])
def test_truncated_shard_keeps_its_finished_trials(tmp_path: Path, cut: str, kept: int) -> None:
    trials = [synthetic_trial(i, n_frames=12) for i in range(4)]
    path = tmp_path / "shard-0.mcap"
    sizes = write_shard(path, trials, chunk_size=256 * 1024)  # several chunks per trial
    data = path.read_bytes()
    size = {
        "mid-fourth": (sizes[3] + sizes[4]) // 2,
        "mid-third": (sizes[2] + sizes[3]) // 2,
        "in-summary": (sizes[4] + len(data)) // 2,
    }[cut]
    cut_path = tmp_path / "cut.mcap"
    cut_path.write_bytes(data[:size])
    with cut_path.open("rb") as f, pytest.raises(McapError):  # DESIGN §5: no summary to seek to
        make_reader(f).get_summary()
    back = list(read_trials(cut_path))
    assert [t.trial_id for t in back] == list(range(kept))
    for a, b in zip(trials, back):
        assert_same_trial(a, b)
    info = scan(cut_path)
    assert info.trial_ids == tuple(range(kept)) and not info.complete


def _chunk_ends(path: Path) -> list[int]:
    """File offsets just after each chunk record, read with the plain MCAP stream reader."""
    ends = []
    with path.open("rb") as f:
        for record in StreamReader(f, emit_chunks=True).records:
            if isinstance(record, Chunk):
                ends.append(f.tell())
    return ends


def test_any_cut_keeps_exactly_the_trials_whose_chunks_are_whole(tmp_path: Path) -> None:
    trials = [synthetic_trial(i, n_frames=8) for i in range(3)]
    path = tmp_path / "shard-0.mcap"
    sizes = write_shard(path, trials, chunk_size=128 * 1024)
    data = path.read_bytes()
    chunk_ends = _chunk_ends(path)
    # trial k is finished once the last chunk written before sizes[k + 1] is whole
    finished_at = [max(e for e in chunk_ends if e <= sizes[k + 1]) for k in range(len(trials))]
    assert len(chunk_ends) > 2 * len(trials)
    cuts = sorted({c + d for c in chunk_ends for d in (-1, 0, 1)} | {sizes[0] - 1, sizes[0], len(data) - 1})
    cut_path = tmp_path / "cut.mcap"
    for size in cuts:
        cut_path.write_bytes(data[:size])
        want = sum(size >= end for end in finished_at)
        assert scan(cut_path).trial_ids == tuple(range(want)), size
    assert [t.trial_id for t in read_trials(cut_path)] == [0, 1, 2]


KILLED_WRITER = """
import os, signal, sys
sys.path.insert(0, sys.argv[2])
from test_recording import CONFIG, synthetic_trial
from graspal.recording import ShardWriter
writer = ShardWriter(sys.argv[1], CONFIG)
for i in range(3):
    writer.write(synthetic_trial(i))
os.kill(os.getpid(), signal.SIGKILL)
"""


def test_killed_writer_leaves_its_finished_trials(tmp_path: Path) -> None:
    path = tmp_path / "shard-0.mcap"
    run = subprocess.run([sys.executable, "-c", KILLED_WRITER, str(path), str(Path(__file__).parent)])
    assert run.returncode == -signal.SIGKILL
    info = scan(path)
    assert info.trial_ids == (0, 1, 2) and not info.complete
    for i, trial in enumerate(read_trials(path)):
        assert_same_trial(synthetic_trial(i), trial)


@pytest.mark.parametrize("cut", ["mid-third", "in-summary"])
def test_resumed_shard_equals_an_uninterrupted_one(tmp_path: Path, cut: str) -> None:
    trials = [synthetic_trial(i) for i in range(4)]
    whole = tmp_path / "whole.mcap"
    sizes = write_shard(whole, trials)
    data = whole.read_bytes()
    path = tmp_path / "shard-0.mcap"
    path.write_bytes(data[: (sizes[2] + sizes[3]) // 2 if cut == "mid-third" else len(data) - 30])
    with ShardWriter(path, CONFIG, {"worker": "0"}, resume=True) as writer:
        assert writer.trial_ids == ((0, 1) if cut == "mid-third" else (0, 1, 2, 3))
        for trial in trials:
            if trial.trial_id not in writer.trial_ids:
                writer.write(trial)
    assert path.read_bytes() == data


def test_writer_refuses_to_overwrite_or_repeat_a_trial(tmp_path: Path) -> None:
    path = tmp_path / "shard-0.mcap"
    write_shard(path, [synthetic_trial(0)])
    with pytest.raises(FileExistsError, match="shard-0.mcap"):
        ShardWriter(path, CONFIG)
    with ShardWriter(path, CONFIG, resume=True) as writer:
        with pytest.raises(ValueError, match="trial 0 is already in this shard"):
            writer.write(synthetic_trial(0))
        bad = synthetic_trial(1)
        bad.frames[0].depth = bad.frames[0].depth.astype(np.float64)
        with pytest.raises(ValueError, match="trial 1 frame 0: depth float64"):
            writer.write(bad)
    assert scan(path).trial_ids == (0,)


def foreign_shard(path: Path, metadata: dict[str, str] | None) -> None:
    """An MCAP file without trials, with ``metadata`` as its "graspal" record (none if None)."""
    with path.open("wb") as f:
        writer = Writer(f)
        writer.start()
        if metadata is not None:
            writer.add_metadata("graspal", metadata)
        writer.finish()


def test_unknown_format_version_is_refused_with_file_and_versions(tmp_path: Path) -> None:
    path = tmp_path / "shard-0.mcap"
    foreign_shard(path, {"format_version": "999", "writer": "graspal 9.0"})
    for read in (read_header, read_trials, scan, lambda p: ShardWriter(p, CONFIG, resume=True)):
        with pytest.raises(ShardError, match=r"shard-0\.mcap: recording format version '999' .*reads version 1"):
            read(path)
    other = tmp_path / "other.mcap"
    foreign_shard(other, None)
    with pytest.raises(ShardError, match=r"other\.mcap: not a graspal shard"):
        read_header(other)
    with pytest.raises(ShardError, match=r"missing\.mcap: no such shard"):
        read_header(tmp_path / "missing.mcap")


def with_trial_start(source: Path, path: Path, data: bytes | None) -> None:
    """A copy of the shard ``source`` whose TrialStart messages carry ``data`` (None: their own): metadata first,
    then its messages."""
    with source.open("rb") as f:
        reader = make_reader(f)
        metadata = [(m.name, dict(m.metadata)) for m in reader.iter_metadata()]
    with source.open("rb") as f, path.open("wb") as out:
        writer = Writer(out)
        writer.start()
        for name, values in metadata:
            writer.add_metadata(name, values)
        channels: dict[str, int] = {}
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
            if channel.topic not in channels:
                schema_id = writer.register_schema(schema.name, schema.encoding, schema.data) if schema else 0
                channels[channel.topic] = writer.register_channel(channel.topic, channel.message_encoding, schema_id)
            writer.add_message(channels[channel.topic], message.log_time,
                               data if data is not None and channel.topic == TRIAL_START else message.data,
                               message.publish_time,
                               message.sequence)
        writer.finish()


@pytest.mark.parametrize(("data", "named"), [
    (b"{}", r"a /graspal/trial/start record b'\{\}': expected a JSON object with an integer trial_id"),
    (b"not json", r"a /graspal/trial/start record b'not json': expected a JSON object"),
    (b'{"trial_id": "0"}', r"a /graspal/trial/start record with trial_id='0': expected an integer")])
def test_a_trial_start_without_its_trial_id_is_refused_naming_the_shard(tmp_path: Path, data: bytes,
                                                                        named: str) -> None:
    good, copy, bad = tmp_path / "good.mcap", tmp_path / "copy.mcap", tmp_path / "shard-0.mcap"
    write_shard(good, [synthetic_trial(0)])
    with_trial_start(good, copy, None)
    assert_same_trial(next(read_trials(copy)), synthetic_trial(0))  # a copy as such reads back
    with_trial_start(good, bad, data)
    for read in (lambda p: list(read_trials(p)), scan):
        with pytest.raises(ShardError, match=rf"shard-0\.mcap: {named}"):
            read(bad)


def log_times(path: Path) -> dict[int, tuple[int, int]]:
    """Each trial's first and last log time, read with the plain MCAP reader."""
    spans = {}
    with path.open("rb") as f:
        for _, channel, message in make_reader(f).iter_messages(topics=["/graspal/trial/start", "/graspal/trial/end"]):
            tid = json.loads(message.data)["trial_id"]
            first = spans.get(tid, (message.log_time,))[0]
            spans[tid] = (first, message.log_time)
    return spans


def test_trials_lie_on_the_runs_timeline_one_minute_per_trial_id(tmp_path: Path) -> None:
    """Two workers' shards (even and odd ids), trials begun at the same wall-clock instant: each trial's messages
    lie in its own minute, none shared across the shards, none later than the moment of writing."""
    trials = [synthetic_trial(i, n_frames=2 + i) for i in range(6)]
    for trial in trials:
        trial.wall_start = WALL  # as two parallel workers would start them
    shards = [tmp_path / "shard-0.mcap", tmp_path / "shard-1.mcap"]
    write_shard(shards[0], trials[0::2])
    write_shard(shards[1], trials[1::2])
    written = time.time_ns()
    spans = {**log_times(shards[0]), **log_times(shards[1])}
    assert spans == {i: (i * SLOT_NS, i * SLOT_NS + 9 * 10**8) for i in range(6)}  # compress's last step at 0.9 s
    for shard in shards:  # every message, depth and transforms included, inside its trial's span
        with shard.open("rb") as f:
            for _, channel, message in make_reader(f).iter_messages():
                assert any(a <= message.log_time <= b for a, b in spans.values()), channel.topic
                assert message.log_time <= written and message.publish_time == message.log_time
    assert max(b for _, b in spans.values()) < FOXGLOVE_ABSOLUTE  # Foxglove shows durations, not 1970 dates
    back = [t for shard in shards for t in read_trials(shard)]
    assert sorted(t.trial_id for t in back) == list(range(6)) and {t.wall_start for t in back} == {WALL}


def test_a_shard_s_times_depend_on_its_trials_alone(tmp_path: Path) -> None:
    """Written in another order, on another shard, or resumed: each trial keeps its minute, and the same trials
    give the same bytes whatever the wall clock said while writing."""
    trials = [synthetic_trial(i) for i in (4, 1, 7)]
    write_shard(tmp_path / "a.mcap", trials)
    assert log_times(tmp_path / "a.mcap") == {i: (i * SLOT_NS, i * SLOT_NS + 9 * 10**8) for i in (4, 1, 7)}
    with ShardWriter(tmp_path / "b.mcap", CONFIG, {"worker": "0"}) as writer:
        writer.write(trials[0])
    with ShardWriter(tmp_path / "b.mcap", CONFIG, {"worker": "0"}, resume=True) as writer:
        for trial in trials[1:]:
            writer.write(trial)
    assert (tmp_path / "b.mcap").read_bytes() == (tmp_path / "a.mcap").read_bytes()


def test_a_trial_longer_than_its_minute_is_kept_and_named(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    long = synthetic_trial(3)
    long.traces["compress"].append(61.5, 0.1, 0.0, ControllerState.CONVERGED)
    path = tmp_path / "shard-0.mcap"
    with caplog.at_level(logging.WARNING, logger="graspal.recording.writer"):
        write_shard(path, [synthetic_trial(2), long])
    (record,) = caplog.records
    assert record.getMessage() == (f"{path}: trial 3 lasts 61.5 s, more than the 60 s each trial has on the run's "
                                   "timeline: in Foxglove it overlaps trial 4")
    assert [t.trial_id for t in read_trials(path)] == [2, 3]
    negative = synthetic_trial(1)
    negative.trial_id = -1
    with pytest.raises(ValueError, match=r"trial -1: expected a trial id ≥ 0"):
        write_shard(tmp_path / "negative.mcap", [negative])


V1_SHARD = Path(__file__).parent / "data" / "shard-v1.mcap"


def old_version_trial(trial_id: int, *, rng_seed: int, seed: int, split: str, speed: float,
                      missing: tuple[int, int, int], size: tuple[float, float, float] | None, poses: bool,
                      wall_start: int) -> Trial:
    """A trial of a committed shard of an earlier format version, from the values it was written from; ``missing``
    is the (frame, row, column) of its one missing depth pixel, ``poses`` whether its frames carry poses."""
    rng = np.random.default_rng(rng_seed)
    reach = Trace()
    for k in range(3):
        reach.append(0.025 * k, float(rng.normal()), float(rng.normal()), ControllerState.TRANSIENT)
    reach.append(0.075, 0.001, 0.0, ControllerState.CONVERGED)
    depth = [np.round(rng.uniform(0.4, 1.5, (6, 8)), 2).astype(np.float32) for _ in range(2)]
    frame, row, column = missing
    depth[frame][row, column] = np.nan
    camera = np.eye(4)
    camera[:3, 3] = (0.07, 0.0, 0.84)
    frame_poses = {"poses": {"camera": camera, "left_hand": np.eye(4)}} if poses else {}
    return Trial(
        trial_id=trial_id, seed=seed, split=split,
        goal=Goal((0.3, 0.1, 0.2), (0.3, -0.1, 0.2), speed),
        camera=Camera(8, 6, np.array([[6.0, 0, 3.5], [0, 6.0, 2.5], [0, 0, 1]]), camera),
        objects=[SceneObject("box", (0.3, 0.0, 0.1), (0.0, 0.0, 0.0, 1.0), "target", size)],
        joint_names=["head_tilt", "l_elbow"],
        frames=[Frame(t=0.05 * i, depth=depth[i], head_angle=1.0, joints=np.array([1.0, 0.1 * i]),
                      controller="reach", state=ControllerState.TRANSIENT, **frame_poses) for i in range(2)],
        traces={"reach": reach}, wall_start=wall_start, contacts=[(0.075, 0.0, 0.5)],
        outcome=ControllerState.CONVERGED)


def v1_trial(trial_id: int) -> Trial:
    """The trials in ``data/shard-v1.mcap``, written by graspal 74e2624 (format version 1) from these values."""
    return old_version_trial(trial_id, rng_seed=100 + trial_id, seed=500 + trial_id, split="train", speed=10.0,
                             missing=(0, 0, 0), size=None, poses=False,
                             wall_start=trial_id * 2 * 10**9)  # version 1's timeline: from 0 s, 2 s apart


def test_a_version_1_shard_still_reads(tmp_path: Path) -> None:
    assert read_header(V1_SHARD).format_version == 1 and FORMAT_VERSION == 3
    back = list(read_trials(V1_SHARD))
    assert [t.trial_id for t in back] == [0, 1]
    for i, trial in enumerate(back):
        assert_same_trial(v1_trial(i), trial)  # no poses, no object sizes: version 1 had none
    assert_resumed_in_this_version(tmp_path, V1_SHARD, [v1_trial(i) for i in range(2)])


V2_SHARD = Path(__file__).parent / "data" / "shard-v2.mcap"


def v2_trial(trial_id: int) -> Trial:
    """The trials 0 and 2 of ``data/shard-v2.mcap``, written by graspal's format version 2 from these values."""
    return old_version_trial(trial_id, rng_seed=200 + trial_id, seed=700 + trial_id, split="val", speed=12.0,
                             missing=(1, 2, 3), size=(0.1, 0.2, 0.3), poses=True,
                             wall_start=WALL + trial_id * 5 * 10**9)  # version 2: log times on the wall clock


def test_a_version_2_shard_still_reads(tmp_path: Path) -> None:
    assert read_header(V2_SHARD).format_version == 2
    back = list(read_trials(V2_SHARD))
    assert [t.trial_id for t in back] == [0, 2]
    for trial in back:
        assert_same_trial(v2_trial(trial.trial_id), trial)  # its wall-clock start read from its log times
    assert_resumed_in_this_version(tmp_path, V2_SHARD, [v2_trial(0), v2_trial(2)])


def assert_resumed_in_this_version(tmp_path: Path, old: Path, trials: list[Trial]) -> None:
    """Resuming a copy of the shard ``old`` (holding ``trials``) re-encodes them in this format version: every one
    kept with its wall-clock start, moved onto the run's timeline, the new trial after them."""
    path = tmp_path / "shard-0.mcap"
    path.write_bytes(old.read_bytes())
    added = synthetic_trial(5)
    with ShardWriter(path, CONFIG, resume=True) as writer:
        assert writer.trial_ids == tuple(t.trial_id for t in trials)
        writer.write(added)
    assert read_header(path).format_version == FORMAT_VERSION
    back = list(read_trials(path))
    for want, got in zip([*trials, added], back, strict=True):
        assert_same_trial(want, got)
    assert sorted(log_times(path).items()) == [
        (t.trial_id, (t.trial_id * SLOT_NS, t.trial_id * SLOT_NS + round(max(max(tr.t) for tr in t.traces.values())
                                                                           * 1e9)))
        for t in sorted([*trials, added], key=lambda t: t.trial_id)]


def test_poses_survive_their_quaternions() -> None:
    rng = np.random.default_rng(3)
    half_turns = [np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]), np.diag([-1.0, -1.0, 1.0])]
    for R in [np.eye(3), *half_turns, *(random_pose(rng)[:3, :3] for _ in range(200))]:
        q = quaternion(R)
        assert q[3] >= 0 and math.isclose(sum(v * v for v in q), 1.0)
        np.testing.assert_allclose(rotation(*q), R, rtol=0, atol=1e-14)
