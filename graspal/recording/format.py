"""The graspal shard format (version 3): topics, schemas, and a Trial as MCAP messages.

Topics are fixed names shared by every trial, and every graspal message carries its
``trial_id``: a Foxglove layout or Plot panel bound to ``/graspal/control/compress.phi``
works for every trial and every shard, where per-trial topics would give each shard
thousands of channels. Log times are the run's timeline, not a date: trial ``i`` owns the
minute [i·60 s, (i+1)·60 s) counted from 0 (:func:`slot`), and its messages lie at the start of
its minute plus their time in the trial (simulated time on pybullet, the robot's clock on a real
robot). So the trials of one run never share a time, whichever worker's shard holds them, a
shard's times depend on its trials alone (never later than the moment of writing), and Foxglove,
which shows times under 20 years as durations, shows seconds since the run's timeline began. When a
trial began on the wall clock is its start message's ``wall_start``. Each trial is written
contiguously between a ``/graspal/trial/start`` and a ``/graspal/trial/end`` message. The depth
images (``foxglove.RawImage``) and the robot's frames (``foxglove.FrameTransform`` on ``/tf``, see
:mod:`graspal.recording.scene3d`) have no room for a trial id: they belong to the trial whose start
precedes them, and their MCAP ``sequence`` is the frame's index in that trial. The objects and goal
are drawn as a ``foxglove.SceneUpdate`` on ``/scene`` (for viewers; the reader takes them from
``/graspal/objects`` and ``/graspal/goal``).

Version 2 (still read): log times on the wall clock from the trial's start (a trial pushed past
the one before it in its shard), no ``wall_start`` field. Version 1 (still read): log times from
0 s, trials end to end, no ``/tf`` nor ``/scene``, objects without a size.

Non-finite floats in JSON are written as the strings ``"NaN"``, ``"Infinity"``,
``"-Infinity"`` so every message stays valid JSON; depth keeps NaN bit for bit.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from foxglove_schemas_protobuf.CameraCalibration_pb2 import CameraCalibration
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.RawImage_pb2 import RawImage
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap_protobuf.schema import build_file_descriptor_set

from graspal.core.trial import Camera, ControllerState, Frame, Goal, SceneObject, Trace, Trial, label
from graspal.recording.scene3d import frame_transforms, pose_of, scene_update, stamp
from graspal.robot.model import CAMERA_FRAME, TORSO_FRAME

FORMAT_VERSION = 3  # bump on any change a reader of the version before would misread
READABLE_VERSIONS = (1, 2, 3)  # format versions this reader understands
SLOT_NS = 60 * 10**9  # each trial id's span of the run's timeline, ns (trial i starts at i minutes)
METADATA_NAME = "graspal"  # MCAP metadata record holding format_version (and the writer's extras)
CONFIG_ATTACHMENT = "config.yaml"  # MCAP attachment holding the resolved config
DEPTH_ENCODING = "32FC1"  # float32 metres, NaN where the sensor returned nothing

TRIAL_START = "/graspal/trial/start"
TRIAL_END = "/graspal/trial/end"
GOAL = "/graspal/goal"
OBJECTS = "/graspal/objects"
FRAME = "/graspal/frame"
CONTACTS = "/graspal/contacts"
STATE_CHANGE = "/graspal/state_change"
CONTROL = "/graspal/control/"  # + controller name: one topic per controller
DEPTH = "/camera/depth"
CALIBRATION = "/camera/calibration"
TRANSFORMS = "/tf"
SCENE = "/scene"

_NUMBER = {"type": ["number", "string"], "description": "a float; non-finite as NaN, Infinity, -Infinity"}
_INT = {"type": "integer"}
_STR = {"type": "string"}
_STATE = {"type": "string", "enum": [s.value for s in ControllerState]}


def _vector(size: int | None = None) -> dict[str, Any]:
    schema: dict[str, Any] = {"type": "array", "items": _NUMBER}
    if size is not None:
        schema.update(minItems=size, maxItems=size)
    return schema


def _object(title: str, **properties: Any) -> dict[str, Any]:
    props = {"trial_id": _INT, **properties}
    return {"title": title, "type": "object", "properties": props, "required": list(props)}


_JSON_SCHEMAS: dict[str, dict[str, Any]] = {
    TRIAL_START: _object(
        "graspal.TrialStart",
        seed=_INT,
        split=_STR,
        wall_start={"type": "integer", "description": "when the trial began on the wall clock, ns since the epoch"},
        controllers={"type": "array", "items": _STR},
        joint_names={"type": "array", "items": _STR},
        camera={
            "type": "object",
            "properties": {"width": _INT, "height": _INT, "K": _vector(9), "robot_T_camera": _vector(16)},
        },
    ),
    GOAL: _object("graspal.Goal", left=_vector(3), right=_vector(3), force=_NUMBER),
    OBJECTS: _object(
        "graspal.SceneObjects",
        objects={
            "type": "array",
            "items": {
                "type": "object",
                "properties": {
                    "name": _STR,
                    "position": _vector(3),
                    "orientation": _vector(4),
                    "role": _STR,
                    "size": {**_vector(3), "type": ["array", "null"]},
                },
            },
        },
    ),
    FRAME: _object(
        "graspal.Frame",
        index=_INT,
        t=_NUMBER,
        head_angle=_NUMBER,
        joints=_vector(),
        controller=_STR,
        state=_STATE,
    ),
    CONTACTS: _object("graspal.Contacts", t=_NUMBER, left=_NUMBER, right=_NUMBER),
    STATE_CHANGE: _object(
        "graspal.StateChange", controller=_STR, t=_NUMBER, previous={"type": ["string", "null"]}, state=_STATE
    ),
    CONTROL: _object(
        "graspal.ControlStep", controller=_STR, t=_NUMBER, phi=_NUMBER, phidot=_NUMBER, state=_STATE
    ),
    TRIAL_END: _object(
        "graspal.TrialEnd",
        outcome=_STATE,
        label={"type": ["integer", "null"]},
        reason=_STR,
        frames=_INT,
        steps={"type": "object", "additionalProperties": _INT},
        contacts=_INT,
    ),
}
_PROTOBUF = {DEPTH: RawImage, CALIBRATION: CameraCalibration, TRANSFORMS: FrameTransform, SCENE: SceneUpdate}


@dataclass(frozen=True)
class Schema:
    """What an MCAP channel of one topic declares."""

    name: str
    encoding: str  # schema encoding: "jsonschema" or "protobuf"
    data: bytes
    message_encoding: str  # "json" or "protobuf"


def schema_for(topic: str) -> Schema:
    """The schema of a graspal topic (every ``/graspal/control/<name>`` shares one)."""
    key = CONTROL if topic.startswith(CONTROL) else topic
    if key in _PROTOBUF:
        cls = _PROTOBUF[key]
        fds = build_file_descriptor_set(cls).SerializeToString()
        return Schema(cls.DESCRIPTOR.full_name, "protobuf", fds, "protobuf")
    schema = _JSON_SCHEMAS[key]
    return Schema(schema["title"], "jsonschema", json.dumps(schema).encode(), "json")


@dataclass(frozen=True)
class Record:
    """One MCAP message of a trial, before it is given a channel."""

    topic: str
    log_time: int  # ns on the shard's timeline
    data: bytes
    sequence: int = 0


def _num(x: float) -> float | str:
    x = float(x)
    if math.isfinite(x):
        return x
    return "NaN" if math.isnan(x) else ("Infinity" if x > 0 else "-Infinity")


def _nums(xs: Any) -> list[float | str]:
    return [_num(x) for x in np.asarray(xs, dtype=np.float64).reshape(-1)]


def _json(topic: str, log_time: int, body: dict[str, Any]) -> Record:
    return Record(topic, log_time, json.dumps(body, separators=(",", ":"), allow_nan=False).encode())


def _ns(t: float, trial_id: int, what: str) -> int:
    if not (math.isfinite(t) and t >= 0):
        raise ValueError(f"trial {trial_id}: {what} time t={t!r}: expected a finite time ≥ 0 s")
    return round(t * 1e9)


def _depth_message(trial: Trial, index: int, frame: Frame, ns: int) -> RawImage:
    cam = trial.camera
    depth = frame.depth
    if depth.dtype != np.float32 or depth.shape != (cam.height, cam.width):
        raise ValueError(
            f"trial {trial.trial_id} frame {index}: depth {depth.dtype} {depth.shape}: "
            f"expected float32 ({cam.height}, {cam.width}) as its camera says"
        )
    return RawImage(
        timestamp=stamp(ns),
        frame_id=CAMERA_FRAME,
        width=cam.width,
        height=cam.height,
        encoding=DEPTH_ENCODING,
        step=cam.width * 4,
        data=depth.astype("<f4", copy=False).tobytes(),
    )


def _calibration(camera: Camera, ns: int) -> CameraCalibration:
    K = np.asarray(camera.K, dtype=np.float64).reshape(3, 3)
    P = np.hstack([K, np.zeros((3, 1))])
    return CameraCalibration(
        timestamp=stamp(ns),
        frame_id=CAMERA_FRAME,
        width=camera.width,
        height=camera.height,
        distortion_model="plumb_bob",
        D=[0.0] * 5,
        K=K.reshape(-1).tolist(),
        R=np.eye(3).reshape(-1).tolist(),
        P=P.reshape(-1).tolist(),
    )


def _state_changes(trial: Trial, base: int) -> list[Record]:
    """γ^t changes of every controller (derived from the traces, for viewers)."""
    out = []
    for name, trace in trial.traces.items():
        previous = None
        for t, state in zip(trace.t, trace.state):
            if state is not previous:
                body = {
                    "trial_id": trial.trial_id,
                    "controller": name,
                    "t": _num(t),
                    "previous": None if previous is None else previous.value,
                    "state": state.value,
                }
                out.append(_json(STATE_CHANGE, base + _ns(t, trial.trial_id, name), body))
            previous = state
    return out


def slot(trial_id: int) -> int:
    """Where trial ``trial_id`` starts on its run's timeline: ``trial_id`` minutes, in ns."""
    if trial_id < 0:
        raise ValueError(f"trial {trial_id}: expected a trial id ≥ 0 (its id places it on the run's timeline)")
    return trial_id * SLOT_NS


def encode_trial(trial: Trial) -> list[Record]:
    """The trial as MCAP messages from the start of its :func:`slot`: its start first, its end last, time
    order between."""
    tid = trial.trial_id
    base = slot(tid)
    cam = trial.camera
    start = {
        "trial_id": tid,
        "seed": int(trial.seed),
        "split": trial.split,
        "wall_start": int(trial.wall_start),
        "controllers": list(trial.traces),
        "joint_names": list(trial.joint_names),
        "camera": {
            "width": int(cam.width),
            "height": int(cam.height),
            "K": _nums(cam.K),
            "robot_T_camera": _nums(cam.robot_T_camera),
        },
    }
    goal = {
        "trial_id": tid,
        "left": _nums(trial.goal.left),
        "right": _nums(trial.goal.right),
        "force": _num(trial.goal.force),
    }
    objects = [
        {
            "name": o.name,
            "position": _nums(o.position),
            "orientation": _nums(o.orientation),
            "role": o.role,
            "size": None if o.size is None else _nums(o.size),
        }
        for o in trial.objects
    ]
    body: list[Record] = [
        _json(GOAL, base, goal),
        _json(OBJECTS, base, {"trial_id": tid, "objects": objects}),
        Record(CALIBRATION, base, _calibration(cam, base).SerializeToString()),
        Record(SCENE, base, scene_update(trial.objects, trial.goal, base).SerializeToString()),
    ]
    for i, frame in enumerate(trial.frames):
        ns = base + _ns(frame.t, tid, f"frame {i}")
        body.append(Record(DEPTH, ns, _depth_message(trial, i, frame, ns).SerializeToString(), sequence=i))
        body += [Record(TRANSFORMS, ns, tf.SerializeToString(), sequence=i) for tf in frame_transforms(frame.poses, ns)]
        meta = {
            "trial_id": tid,
            "index": i,
            "t": _num(frame.t),
            "head_angle": _num(frame.head_angle),
            "joints": _nums(frame.joints),
            "controller": frame.controller,
            "state": frame.state.value,
        }
        body.append(_json(FRAME, ns, meta))
    for name, trace in trial.traces.items():
        lengths = {len(trace.t), len(trace.phi), len(trace.phidot), len(trace.state)}
        if len(lengths) != 1:
            raise ValueError(f"trial {tid} trace {name!r}: t, phi, phidot, state differ in length")
        for t, phi, phidot, state in zip(trace.t, trace.phi, trace.phidot, trace.state):
            step = {
                "trial_id": tid,
                "controller": name,
                "t": _num(t),
                "phi": _num(phi),
                "phidot": _num(phidot),
                "state": state.value,
            }
            body.append(_json(CONTROL + name, base + _ns(t, tid, name), step))
    for t, left, right in trial.contacts:
        contact = {"trial_id": tid, "t": _num(t), "left": _num(left), "right": _num(right)}
        body.append(_json(CONTACTS, base + _ns(t, tid, "contact"), contact))
    body += _state_changes(trial, base)
    body.sort(key=lambda r: r.log_time)
    end = {
        "trial_id": tid,
        "outcome": trial.outcome.value,
        "label": label(trial.outcome),
        "reason": trial.reason,
        "frames": len(trial.frames),
        "steps": {name: len(trace.t) for name, trace in trial.traces.items()},
        "contacts": len(trial.contacts),
    }
    last = max([base] + [r.log_time for r in body])
    return [_json(TRIAL_START, base, start), *body, _json(TRIAL_END, last, end)]


def upgrade(records: list[Record], version: int) -> list[Record]:
    """A recorded trial's messages in this format version: as they are if written in it, else re-encoded
    (its wall-clock start kept, its messages moved to its :func:`slot`)."""
    return records if version == FORMAT_VERSION else encode_trial(decode_trial(records, version))


class FormatError(ValueError):
    """A trial's messages are inconsistent with the format (the reader adds the file's name)."""


def trial_id_of(record: Record) -> int:
    """The trial id a JSON record carries (``TrialStart``/``TrialEnd`` are read this way while scanning); a
    record without one is a :class:`FormatError` naming its topic."""
    try:
        value = json.loads(record.data)["trial_id"]
    except (ValueError, KeyError, TypeError):
        raise FormatError(f"a {record.topic} record {bytes(record.data[:60])!r}: expected a JSON object with an "
                          "integer trial_id") from None
    if isinstance(value, bool) or not isinstance(value, int):
        raise FormatError(f"a {record.topic} record with trial_id={value!r}: expected an integer")
    return value


def _depth(data: bytes, camera: Camera, index: int) -> np.ndarray:
    img = RawImage.FromString(data)
    if img.encoding != DEPTH_ENCODING or (img.height, img.width) != (camera.height, camera.width):
        raise FormatError(
            f"depth frame {index} is {img.encoding} {img.height}×{img.width}: "
            f"expected {DEPTH_ENCODING} {camera.height}×{camera.width}"
        )
    rows = np.frombuffer(img.data, dtype="<f4").reshape(img.height, img.step // 4)
    return rows[:, : img.width].astype(np.float32)


def _floats(values: list[float | str]) -> tuple[float, ...]:
    """Inverse of :func:`_nums` (``float`` reads "NaN", "Infinity", "-Infinity" too)."""
    return tuple(float(v) for v in values)


def _expect(trial_id: int, what: str, got: Any, want: Any) -> None:
    if got != want:
        raise FormatError(f"trial {trial_id}: {what} recorded: {got}; its end record says {want}")


def decode_trial(records: list[Record], version: int) -> Trial:
    """The Trial that :func:`encode_trial` (of format ``version``) wrote as ``records``, start to end."""
    start = json.loads(records[0].data)
    end = json.loads(records[-1].data)
    tid = start["trial_id"]
    cam = start["camera"]
    camera = Camera(
        width=cam["width"],
        height=cam["height"],
        K=np.array(_floats(cam["K"])).reshape(3, 3),
        robot_T_camera=np.array(_floats(cam["robot_T_camera"])).reshape(4, 4),
    )
    traces = {name: Trace() for name in start["controllers"]}
    depths: dict[int, np.ndarray] = {}
    frames: dict[int, dict[str, Any]] = {}
    poses: dict[int, dict[str, np.ndarray]] = {}
    contacts: list[tuple[float, float, float]] = []
    goal = objects = None
    for record in records[1:-1]:
        if record.topic == DEPTH:
            depths[record.sequence] = _depth(record.data, camera, record.sequence)
            continue
        if record.topic == TRANSFORMS:
            tf = FrameTransform.FromString(record.data)
            frame_poses = poses.setdefault(record.sequence, {})
            if tf.parent_frame_id == TORSO_FRAME:
                frame_poses[tf.child_frame_id] = pose_of(tf)
            continue
        if record.topic in (CALIBRATION, SCENE):
            continue
        msg = json.loads(record.data)
        if msg["trial_id"] != tid:
            raise FormatError(f"a {record.topic} message of trial {msg['trial_id']} lies inside trial {tid}")
        if record.topic == GOAL:
            goal = msg
        elif record.topic == OBJECTS:
            objects = msg["objects"]
        elif record.topic == FRAME:
            frames[msg["index"]] = msg
        elif record.topic == CONTACTS:
            contacts.append(_floats([msg["t"], msg["left"], msg["right"]]))  # type: ignore[arg-type]
        elif record.topic.startswith(CONTROL):
            if msg["controller"] not in traces:
                raise FormatError(f"trial {tid}: steps of {msg['controller']!r}, not among its controllers")
            step = _floats([msg["t"], msg["phi"], msg["phidot"]])
            traces[msg["controller"]].append(*step, ControllerState(msg["state"]))
    _expect(tid, "frames", len(frames), end["frames"])
    _expect(tid, "depth images", len(depths), end["frames"])
    if set(frames) != set(range(end["frames"])) or set(depths) != set(frames):
        raise FormatError(f"trial {tid}: frame indices {sorted(frames)} do not match its depth images")
    if version >= 2 and set(poses) != set(frames):
        raise FormatError(f"trial {tid}: frame indices {sorted(frames)} do not match its {TRANSFORMS} transforms")
    _expect(tid, "contacts", len(contacts), end["contacts"])
    _expect(tid, "control steps", {n: len(tr.t) for n, tr in traces.items()}, end["steps"])
    if goal is None or objects is None:
        raise FormatError(f"trial {tid}: its {GOAL if goal is None else OBJECTS} message is missing")
    return Trial(
        trial_id=tid,
        seed=start["seed"],
        split=start["split"],
        goal=Goal(
            left=_floats(goal["left"]),  # type: ignore[arg-type]
            right=_floats(goal["right"]),  # type: ignore[arg-type]
            force=float(goal["force"]),
        ),
        camera=camera,
        objects=[
            SceneObject(
                name=o["name"],
                position=_floats(o["position"]),  # type: ignore[arg-type]
                orientation=_floats(o["orientation"]),  # type: ignore[arg-type]
                role=o["role"],
                size=None if version < 2 or o["size"] is None else _floats(o["size"]),  # type: ignore[arg-type]
            )
            for o in objects
        ],
        joint_names=list(start["joint_names"]),
        frames=[
            Frame(
                t=float(f["t"]),
                depth=depths[i],
                head_angle=float(f["head_angle"]),
                joints=np.array(_floats(f["joints"]), dtype=np.float64),
                controller=f["controller"],
                state=ControllerState(f["state"]),
                poses=poses.get(i, {}),
            )
            for i, f in sorted(frames.items())
        ],
        traces=traces,
        wall_start=int(start["wall_start"]) if version >= 3 else records[0].log_time,
        contacts=contacts,
        outcome=ControllerState(end["outcome"]),
        reason=end["reason"],
    )
