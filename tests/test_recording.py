"""Shards written by ShardWriter and read back by the real MCAP readers (graspal's and the plain one)."""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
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

from graspal.recording import FORMAT_VERSION, ShardError, ShardWriter, read_header, read_trials, scan
from graspal.recording.writer import WRITER
from graspal.trial import Camera, ControllerState, Frame, Goal, SceneObject, Trace, Trial

H, W = 120, 160
CONFIG = "backend:\n  _target_: graspal.backends.pybullet.PybulletBackend\nseed: 7\n"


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
    pose = np.eye(4)
    pose[:3, 3] = rng.normal(size=3)
    return Trial(
        trial_id=trial_id,
        seed=10_000 + trial_id,
        split=split,
        goal=Goal.from_vector(rng.uniform(0.1, 0.5, 7)),
        camera=Camera(width=W, height=H, K=K, robot_T_camera=pose),
        objects=[
            SceneObject(target, (0.3, 0.0, 0.05), (0.0, 0.0, 0.38268343236, 0.92387953251), "target"),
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
            )
            for i in range(n_frames)
        ],
        traces={"reach": reach, "compress": compress},
        contacts=[(0.8, 0.5, 0.4), (0.9, float(rng.uniform(1, 3)), 2.0)],
        outcome=outcome,
        reason="" if outcome is not ControllerState.UNDEFINED else "hands too close: safety stop",
    )


def assert_same_trial(a: Trial, b: Trial) -> None:
    """Every field equal; NaN equals NaN (depth, φ, φ̇)."""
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
                assert q.depth.dtype == np.float32 and q.depth.shape == (H, W)
                assert p.depth.tobytes() == q.depth.tobytes()  # NaN bits included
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
    originals = [f.depth for t in trials for f in t.frames]
    assert len(images) == len(originals) == 6
    for got, want in zip(images, originals):
        assert got.shape == (120, 160) and got.dtype == np.float32
        np.testing.assert_array_equal(got, want)  # NaN where the original has NaN
    assert [e["trial_id"] for e in ends] == [0, 1] and ends[0]["label"] == 1
    written = {m.get(key) for _, m in messages for key in ("phi", "phidot")}
    assert {"NaN", "Infinity", "-Infinity"} <= written
    assert list(calibrations[0].K) == trials[0].camera.K.reshape(-1).tolist()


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
