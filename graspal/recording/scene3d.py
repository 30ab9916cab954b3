"""A trial as Foxglove's 3D panel shows it: the robot's frames as ``foxglove.FrameTransform``s, the objects
and the goal as ``foxglove.SceneUpdate`` entities.

Frames: ``world`` is where the robot stands, its ``torso`` (the robot frame) fixed at the world's
origin; ``head``, ``camera`` (the depth camera's optical frame, the depth images' ``frame_id``) and
the hands (``left_hand``, ``right_hand``) are children of ``torso`` at :attr:`Frame.poses`. The
objects are boxes of their size in ``world``, the goal's two hand references g (000 §IV-B) spheres
in ``torso``.
"""

from __future__ import annotations

import math

import numpy as np
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CubePrimitive_pb2 import CubePrimitive
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.KeyValuePair_pb2 import KeyValuePair
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneEntityDeletion_pb2 import SceneEntityDeletion
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.TextPrimitive_pb2 import TextPrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.timestamp_pb2 import Timestamp

from graspal.core.trial import Goal, SceneObject
from graspal.robot.model import TORSO_FRAME, WORLD_FRAME

GOAL_DIAMETER = 0.04  # m, the spheres marking the goal's hand references
COLORS = {
    "target": Color(r=0.2, g=0.8, b=0.3, a=0.6),
    "distractor": Color(r=0.6, g=0.6, b=0.65, a=0.6),
    "left": Color(r=0.2, g=0.4, b=1.0, a=0.9),
    "right": Color(r=1.0, g=0.3, b=0.2, a=0.9),
}
WHITE = Color(r=1.0, g=1.0, b=1.0, a=1.0)


def stamp(ns: int) -> Timestamp:
    return Timestamp(seconds=ns // 10**9, nanos=ns % 10**9)


def quaternion(R: np.ndarray) -> tuple[float, float, float, float]:
    """The unit quaternion (x, y, z, w), w ≥ 0, of a rotation matrix (Shepperd's method: the largest of
    w, x, y, z is found first, so no division is by a small number)."""
    m = np.asarray(R, dtype=np.float64)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > max(m[0, 0], m[1, 1], m[2, 2]):
        s = 2.0 * math.sqrt(1.0 + trace)
        q = ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4)
    elif m[0, 0] >= m[1, 1] and m[0, 0] >= m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = (s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s)
    elif m[1, 1] >= m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = ((m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = ((m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4, (m[1, 0] - m[0, 1]) / s)
    v = np.array(q) * (1.0 if q[3] >= 0 else -1.0)
    x, y, z, w = (v / np.linalg.norm(v)).tolist()
    return x, y, z, w


def rotation(x: float, y: float, z: float, w: float) -> np.ndarray:
    """The rotation matrix of a quaternion (x, y, z, w), normalised first."""
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def transform(parent: str, child: str, pose: np.ndarray, ns: int) -> FrameTransform:
    """``child``'s pose (4×4) in ``parent`` at ``ns``."""
    T = np.asarray(pose, dtype=np.float64)
    x, y, z, w = quaternion(T[:3, :3])
    return FrameTransform(timestamp=stamp(ns), parent_frame_id=parent, child_frame_id=child,
                          translation=Vector3(x=T[0, 3], y=T[1, 3], z=T[2, 3]),
                          rotation=Quaternion(x=x, y=y, z=z, w=w))


def frame_transforms(poses: dict[str, np.ndarray], ns: int) -> list[FrameTransform]:
    """One frame's transforms: the torso in the world, then each of ``poses`` in the torso."""
    return [transform(WORLD_FRAME, TORSO_FRAME, np.eye(4), ns),
            *(transform(TORSO_FRAME, name, pose, ns) for name, pose in poses.items())]


def pose_of(message: FrameTransform) -> np.ndarray:
    """The 4×4 pose a FrameTransform carries (inverse of :func:`transform`)."""
    r, t = message.rotation, message.translation
    T = np.eye(4)
    T[:3, :3] = rotation(r.x, r.y, r.z, r.w)
    T[:3, 3] = (t.x, t.y, t.z)
    return T


def _pose(position: tuple[float, ...], orientation: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0)) -> Pose:
    x, y, z, w = orientation
    return Pose(position=Vector3(x=position[0], y=position[1], z=position[2]),
                orientation=Quaternion(x=x, y=y, z=z, w=w))


def _object(index: int, o: SceneObject, ns: int) -> SceneEntity:
    """A box of the object's size at its pose, labelled with its name (a label only where its size is unknown)."""
    entity = SceneEntity(timestamp=stamp(ns), frame_id=WORLD_FRAME, id=f"object/{index}",
                         metadata=[KeyValuePair(key="name", value=o.name), KeyValuePair(key="role", value=o.role)])
    pose = _pose(o.position, o.orientation)
    if o.size is not None:
        entity.cubes.append(CubePrimitive(pose=pose, size=Vector3(x=o.size[0], y=o.size[1], z=o.size[2]),
                                          color=COLORS.get(o.role, COLORS["distractor"])))
    entity.texts.append(TextPrimitive(pose=pose, billboard=True, font_size=14, scale_invariant=True,
                                      color=WHITE, text=o.name))
    return entity


def _goal(goal: Goal, ns: int) -> SceneEntity:
    d = Vector3(x=GOAL_DIAMETER, y=GOAL_DIAMETER, z=GOAL_DIAMETER)
    return SceneEntity(timestamp=stamp(ns), frame_id=TORSO_FRAME, id="goal",
                       metadata=[KeyValuePair(key="force", value=repr(float(goal.force)))],
                       spheres=[SpherePrimitive(pose=_pose(goal.left), size=d, color=COLORS["left"]),
                                SpherePrimitive(pose=_pose(goal.right), size=d, color=COLORS["right"])])


def scene_update(objects: list[SceneObject], goal: Goal, ns: int) -> SceneUpdate:
    """A trial's scene at ``ns``: the entities of the trial before are deleted, its objects and goal added."""
    return SceneUpdate(deletions=[SceneEntityDeletion(timestamp=stamp(ns), type=SceneEntityDeletion.ALL)],
                       entities=[*(_object(i, o, ns) for i, o in enumerate(objects)), _goal(goal, ns)])
