"""Forward kinematics and endpoint Jacobians of a URDF's joint tree (numpy only).

The bridge computes the controllers' σ (hand positions) and J = ∂x/∂q from the robot's URDF —
published by its driver on the ``robot_description`` parameter, as ROS robots do — and the joint
state of the same message, so a position, its Jacobian and the joint angles always belong to one
instant. Frames follow the URDF: a joint's child link frame is the joint's ``origin`` (xyz, then
rpy = R_z(yaw) R_y(pitch) R_x(roll)) after the parent's, moved by the joint (revolute and continuous:
a rotation about ``axis``; prismatic: a translation along it).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from graspal.core.errors import ConfigError

MOVING = ("revolute", "continuous", "prismatic")
# REP 103: a camera's optical frame (z forward, x right, y down) in its body frame (x forward, y left, z up)
BODY_R_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class Joint:
    """One URDF joint: its parent and child link, fixed origin transform, axis and limits."""

    name: str
    kind: str  # revolute, continuous, prismatic, fixed (floating and planar are refused)
    parent: str
    child: str
    origin: np.ndarray  # 4×4 parent link → joint frame at q = 0
    axis: np.ndarray  # unit axis in the joint frame
    lower: float
    upper: float


def _floats(text: str | None, n: int, default: float = 0.0) -> np.ndarray:
    values = [float(v) for v in text.split()] if text else [default] * n
    if len(values) != n:
        raise ValueError(f"expected {n} numbers, got {text!r}")
    return np.array(values)


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF's fixed-axis roll, pitch, yaw: R = R_z(yaw) R_y(pitch) R_x(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation by ``angle`` about the unit ``axis``."""
    x, y, z = axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


class Kinematics:
    """The joint tree of one URDF: link poses in the root link's frame and linear Jacobians."""

    def __init__(self, urdf: str, source: str = "robot_description") -> None:
        try:
            root = ET.fromstring(urdf)
        except ET.ParseError as err:
            raise ConfigError(f"{source}: not a URDF ({err})") from None
        self.joints: dict[str, Joint] = {}
        self._parent_joint: dict[str, Joint] = {}
        try:
            for j in root.iter("joint"):
                kind = j.get("type", "")
                if kind not in (*MOVING, "fixed"):
                    raise ValueError(f"joint {j.get('name')!r} is of type {kind!r}; expected one of {(*MOVING, 'fixed')}")
                origin, axis, limit = j.find("origin"), j.find("axis"), j.find("limit")
                T = np.eye(4)
                if origin is not None:
                    T[:3, :3] = rpy_matrix(_floats(origin.get("rpy"), 3))
                    T[:3, 3] = _floats(origin.get("xyz"), 3)
                a = _floats(axis.get("xyz"), 3) if axis is not None else np.array([1.0, 0.0, 0.0])  # URDF's default
                lo = float(limit.get("lower", "-inf")) if limit is not None and kind != "continuous" else -math.inf
                hi = float(limit.get("upper", "inf")) if limit is not None and kind != "continuous" else math.inf
                joint = Joint(j.get("name", ""), kind, j.find("parent").get("link"), j.find("child").get("link"),
                              T, a / np.linalg.norm(a), lo, hi)
                self.joints[joint.name] = joint
                self._parent_joint[joint.child] = joint
        except (AttributeError, ValueError, TypeError) as err:
            raise ConfigError(f"{source}: malformed URDF joint ({err})") from None
        links = {link.get("name") for link in root.iter("link")}
        roots = sorted(links - set(self._parent_joint))
        if len(roots) != 1:
            raise ConfigError(f"{source}: expected one root link, found {roots}")
        self.root = roots[0]
        self.links = links

    def chain(self, link: str) -> list[Joint]:
        """The joints from the root to ``link``, root first."""
        if link not in self.links:
            raise ConfigError(f"link {link!r}: not in the URDF (its links: {', '.join(sorted(self.links))})")
        out = []
        while link in self._parent_joint:
            joint = self._parent_joint[link]
            out.append(joint)
            link = joint.parent
        return out[::-1]

    def limits(self, names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper limits of the named joints."""
        for n in names:
            if n not in self.joints:
                raise ConfigError(f"joint {n!r}: not in the URDF (its joints: {', '.join(sorted(self.joints))})")
        return np.array([self.joints[n].lower for n in names]), np.array([self.joints[n].upper for n in names])

    def _walk(self, link: str, q: Mapping[str, float]) -> tuple[list[tuple[Joint, np.ndarray]], np.ndarray]:
        """The moving joints of ``link``'s chain with their frames' poses (root frame), and ``link``'s pose."""
        T = np.eye(4)
        moving = []
        for joint in self.chain(link):
            T = T @ joint.origin
            if joint.kind in MOVING:
                moving.append((joint, T))
                move = np.eye(4)
                if joint.kind == "prismatic":
                    move[:3, 3] = joint.axis * float(q[joint.name])
                else:
                    move[:3, :3] = axis_rotation(joint.axis, float(q[joint.name]))
                T = T @ move
        return moving, T

    def pose(self, link: str, q: Mapping[str, float]) -> np.ndarray:
        """4×4 pose of ``link``'s frame in the root frame at joint positions ``q`` (by name)."""
        return self._walk(link, q)[1]

    def jacobian(self, link: str, q: Mapping[str, float], joints: Sequence[str]) -> np.ndarray:
        """∂p/∂q (3, n) of ``link``'s origin p over ``joints`` (a joint off the chain has a zero column)."""
        moving, T_link = self._walk(link, q)
        p = T_link[:3, 3]
        columns = {}
        for joint, T in moving:
            axis = T[:3, :3] @ joint.axis
            columns[joint.name] = axis if joint.kind == "prismatic" else np.cross(axis, p - T[:3, 3])
        return np.stack([columns.get(n, np.zeros(3)) for n in joints], axis=1)
