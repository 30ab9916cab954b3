"""The scene protocol: JSON on two std_msgs/String topics (Debian ships no std_srvs, no actionlib msgs).

Request (bridge → robot): ``{"id": "...", "op": "scene", "seed": 7, "split": "train"}`` sets up the
scene of that seed and split (the pybullet driver builds what ``+backend=pybullet`` would);
``{"id": "...", "op": "rewind"}`` puts the robot at rest in the current scene as it was set up, for
the next trial. Reply (robot → bridge), same ``id``: ``ok``, ``error`` when not, ``stamp`` (ns) of
the first state of the scene (the bridge waits for it), and optionally what the robot knows of the
scene: ``objects`` (name, position, orientation xyzw, role, optionally size: the box's extents in the
object's frame), ``broken`` (why the scene cannot be
used) and ``control_hz`` (its rate, checked against the bridge's).
Fault (robot → bridge): ``{"stamp": ns, "reason": "..."}``, after which the robot publishes no
state until the next request.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from typing import Any

from graspal.core.trial import SceneObject

SCENE, REWIND = "scene", "rewind"


@dataclass
class Request:
    id: str
    op: str  # SCENE or REWIND
    seed: int = 0
    split: str = "train"

    def encode(self) -> str:
        return json.dumps(asdict(self))

    @classmethod
    def decode(cls, text: str) -> Request:
        data = json.loads(text)
        if data.get("op") not in (SCENE, REWIND):
            raise ValueError(f"op={data.get('op')!r}: expected {SCENE!r} or {REWIND!r}")
        return cls(str(data["id"]), data["op"], int(data.get("seed", 0)), str(data.get("split", "train")))


@dataclass
class Reply:
    id: str
    ok: bool
    error: str = ""
    stamp: int = 0  # ns: the scene's first state
    control_hz: float | None = None
    broken: str = ""
    objects: list[SceneObject] = field(default_factory=list)

    def encode(self) -> str:
        return json.dumps(asdict(self))

    @classmethod
    def decode(cls, text: str) -> Reply:
        data: dict[str, Any] = json.loads(text)
        objects = [SceneObject(o["name"], tuple(o["position"]), tuple(o["orientation"]), o["role"],
                               tuple(o["size"]) if o.get("size") is not None else None)
                   for o in data.get("objects", [])]
        return cls(str(data["id"]), bool(data["ok"]), str(data.get("error", "")), int(data.get("stamp", 0)),
                   data.get("control_hz"), str(data.get("broken", "")), objects)


@dataclass
class Fault:
    stamp: int  # ns: the state in which the robot stopped
    reason: str

    def encode(self) -> str:
        return json.dumps(asdict(self))

    @classmethod
    def decode(cls, text: str) -> Fault:
        data = json.loads(text)
        return cls(int(data["stamp"]), str(data["reason"]))
