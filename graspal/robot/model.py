"""The uBot-6-like robot of both papers' experiments as graspal models it: its URDF and its names.

``assets/ubot.urdf``: a fixed torso, two arms of three joints (shoulder roll, shoulder pitch,
elbow) ending in paddle hands, and a tilting head carrying the depth camera. A slaved two-joint
wrist keeps each paddle level and facing the other hand, and the paddle's centre lies on both wrist
axes, so the hand's position depends only on the three arm joints (their 3×3 Jacobian is the one the
controllers invert). The robot frame is the URDF's root: origin on the ground plane under the
torso, x forward, y left, z up.

The pybullet backend simulates this robot; the ROS driver (graspal-ros) serves the same robot over
ROS, and the ROS bridge's defaults name its joints and links.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from xml.etree import ElementTree

URDF = Path(__file__).parent / "assets" / "ubot.urdf"
HANDS = ("left", "right")
ARM_JOINTS = {h: (f"{h[0]}_shoulder_roll", f"{h[0]}_shoulder_pitch", f"{h[0]}_elbow") for h in HANDS}  # τ per hand
WRIST_JOINTS = {h: (f"{h[0]}_wrist_pitch", f"{h[0]}_wrist_roll") for h in HANDS}  # slaved: keep the paddle level
HAND_LINK = {h: f"{h[0]}_hand" for h in HANDS}  # the paddle; its origin is the hand's endpoint σ
HEAD_JOINT = "head_tilt"  # s of 000 §IV-B
CAMERA_LINK = "camera"  # the depth camera, body axes (x forward, z up)

# Named frames of Robot.link_poses() and of the recordings' transforms: the robot frame is "torso"
# (the URDF's root), "camera" is the depth camera's optical frame (OpenCV axes: x right, y down,
# z forward), the others are their URDF links' frames.
WORLD_FRAME = "world"  # where the robot stands; the torso is fixed at its origin
TORSO_FRAME = "torso"
CAMERA_FRAME = "camera"
HEAD_FRAME = "head"


def hand_frame(hand: str) -> str:
    """The named frame of a hand ("left" → "left_hand")."""
    return f"{hand}_hand"


# The camera link's axes (x forward, y left, z up) → its optical frame's (OpenCV: x right, y down, z forward):
# the columns are the optical axes in link coordinates.
LINK_R_OPTICAL = ((0.0, 0.0, 1.0), (-1.0, 0.0, 0.0), (0.0, -1.0, 0.0))

FRAME_LINK = {HEAD_FRAME: "head", **{hand_frame(h): HAND_LINK[h] for h in HANDS}}  # frame → URDF link


@lru_cache(maxsize=1)
def paddle_extents() -> tuple[float, float, float]:
    """The paddle hands' collision box (x along the reach, y across the squeeze, z up), m, from the URDF.

    Both hands carry the same paddle; where they differ, the URDF is refused.
    """
    links = {link.get("name"): link for link in ElementTree.parse(URDF).getroot().iter("link")}
    sizes = {tuple(float(v) for v in links[HAND_LINK[h]].find("collision/geometry/box").get("size").split())
             for h in HANDS}
    if len(sizes) != 1:
        raise ValueError(f"{URDF}: the hands' paddles differ ({sorted(sizes)}); expected one paddle size")
    return sizes.pop()
