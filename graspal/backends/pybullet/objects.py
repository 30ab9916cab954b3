"""The objects of the scenes: meshes from pybullet_data, scaled to toddler-robot sizes (001 Fig. 6).

Each object is a pybullet_data mesh scaled per axis to ``size`` (its extents in metres, in the
mesh's own axes), turned upright by ``rpy``, with its own mass and friction. Whether the robot can
squeeze it depends on what a depth image shows: its height (lower than the paddles' lower edge),
its width (narrower than the hands' closest approach), its shape (round things roll out).
``graspable`` records what the designer expects and ``cause`` why an object is not graspable, for
reports and tests; the label always comes from physics.

Three disjoint hand-made sets: TRAINING (12 targets, mostly graspable), NEAR (10 novel targets, half
of them not graspable, as in 001 §III, where they are not tall or massive enough; here each for a cause a
depth image shows) and DISTRACTORS (blocks, bats and
toys put out of reach, on top of others, or where they occlude, 001 §II-C). The distractors are
training targets too (SceneConfig.train_objects): each fails for a stated cause, so the training
trials meet every cause of failure the novel objects have, on the target itself. NEAR's objects are
near twins, not novel objects: 7 of 10 rescale a training mesh (cuboids, a sphere, a jenga block), so
they are reported beside the truly novel families of ``families.py``, never in their place. No
object's outcome hinges on mass or friction alone, which no depth image shows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import pybullet_data

DATA = Path(pybullet_data.getDataPath())
UPRIGHT_Y = (math.pi / 2, 0.0, 0.0)  # meshes modelled with y up (duck, teddy, lego)


@dataclass(frozen=True)
class ObjectSpec:
    name: str
    mesh: str  # .obj path inside pybullet_data
    size: tuple[float, float, float]  # extents after scaling, in the mesh's axes, m
    mass: float  # kg
    graspable: bool  # the designer's expectation; physics decides each trial's label
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)  # mesh axes → upright in the world
    friction: float = 0.8  # lateral friction coefficient
    rolling: float = 0.0  # rolling friction (balls roll when this is 0)
    color: tuple[float, float, float] = (0.7, 0.6, 0.5)
    cause: str = ""  # why it is not graspable, in terms a depth image shows (one of CAUSES); "" if graspable

    def __post_init__(self) -> None:
        if self.graspable == bool(self.cause) or (self.cause and self.cause not in CAUSES):
            raise ValueError(f"object {self.name}: cause={self.cause!r} with graspable={self.graspable}: "
                             f"expected one of {sorted(CAUSES)} exactly when not graspable")

    def upright_extents(self) -> np.ndarray:
        """Extents (x, y, z) in the world once turned upright (rpy in quarter turns)."""
        R = _rotation(self.rpy)
        return np.abs(R) @ np.asarray(self.size)


def _rotation(rpy: tuple[float, float, float]) -> np.ndarray:
    r, p, y = rpy
    cx, sx, cy, sy, cz, sz = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


@lru_cache(maxsize=None)
def mesh_bounds(mesh: str) -> tuple[np.ndarray, np.ndarray]:
    """(min, max) of a pybullet_data .obj's vertices."""
    vertices = [line.split()[1:4] for line in (DATA / mesh).read_text(errors="ignore").splitlines()
                if line.startswith("v ")]
    v = np.asarray(vertices, dtype=float)
    return v.min(axis=0), v.max(axis=0)


CUBE, SPHERE = "cube.obj", "sphere_smooth.obj"
CAUSES = {
    "too low": "lower than the paddles' lower edge at a grasp's height: the hands pass over it",
    "too narrow": "narrower than the hands' closest approach (COMPRESS's min_separation): the hands stop short",
    "too small": "both too low and too narrow",
}

TRAINING = (
    ObjectSpec("box", CUBE, (0.24, 0.20, 0.36), 0.8, True, color=(0.6, 0.4, 0.2)),
    ObjectSpec("crate", CUBE, (0.30, 0.28, 0.22), 1.2, True, color=(0.5, 0.5, 0.3)),
    ObjectSpec("jenga_tower", "jenga/jenga.obj", (0.12, 0.12, 0.42), 0.5, True),
    ObjectSpec("lego_brick", "lego/lego.obj", (0.26, 0.20, 0.28), 0.6, True, rpy=UPRIGHT_Y, color=(0.8, 0.1, 0.1)),
    ObjectSpec("duck", "duck_vhacd.obj", (0.30, 0.30, 0.22), 0.6, True, rpy=UPRIGHT_Y, color=(0.9, 0.8, 0.1)),
    ObjectSpec("teddy", "teddy2_VHACD_CHs.obj", (0.26, 0.34, 0.22), 0.5, True, rpy=UPRIGHT_Y),
    ObjectSpec("mug", "objects/mug.obj", (0.18, 0.26, 0.30), 0.6, True),
    ObjectSpec("shape_sorter", "toys/shape_sorter.obj", (0.26, 0.26, 0.32), 0.9, True),
    ObjectSpec("blob_a", "random_urdfs/004/004.obj", (0.24, 0.24, 0.38), 0.7, True),
    ObjectSpec("blob_b", "random_urdfs/008/008.obj", (0.22, 0.22, 0.28), 0.5, True),
    ObjectSpec("ball", SPHERE, (0.28, 0.28, 0.28), 0.4, True, color=(0.2, 0.5, 0.9)),
    ObjectSpec("tray", "tray/tray_textured2.obj", (0.42, 0.42, 0.025), 0.6, False, cause="too low"),
)

NEAR = (
    ObjectSpec("brown_box", CUBE, (0.22, 0.26, 0.24), 0.9, True, color=(0.5, 0.3, 0.1)),
    ObjectSpec("cardboard_box", CUBE, (0.34, 0.18, 0.20), 0.7, True, color=(0.8, 0.7, 0.5)),
    ObjectSpec("trash_can", "toys/cylinder.obj", (0.24, 0.24, 0.32), 0.8, True, color=(0.3, 0.3, 0.35)),
    ObjectSpec("computer", CUBE, (0.30, 0.10, 0.26), 1.5, True, color=(0.2, 0.2, 0.2)),
    ObjectSpec("bunny", "bunny.obj", (0.20, 0.22, 0.28), 0.7, True, rpy=UPRIGHT_Y),
    ObjectSpec("small_ball", SPHERE, (0.05, 0.05, 0.05), 0.05, False, color=(0.9, 0.2, 0.2), cause="too small"),
    ObjectSpec("wire_roll", "torus/torus_textured.obj", (0.22, 0.035, 0.22), 0.3, False, rpy=UPRIGHT_Y,
               cause="too narrow"),
    ObjectSpec("umbrella", CUBE, (0.60, 0.035, 0.035), 0.3, False, color=(0.1, 0.1, 0.5), cause="too low"),
    ObjectSpec("jenga_flat", "jenga/jenga.obj", (0.15, 0.05, 0.03), 0.05, False, cause="too low"),
    # a marker lies on its side; standing, an off-centre one tipped against a paddle and wedged there
    ObjectSpec("marker", CUBE, (0.14, 0.03, 0.03), 0.03, False, color=(0.1, 0.1, 0.1), cause="too small"),
)

DISTRACTORS = (
    ObjectSpec("block", CUBE, (0.06, 0.06, 0.06), 0.1, False, color=(0.1, 0.7, 0.2), cause="too small"),
    ObjectSpec("bat", CUBE, (0.40, 0.04, 0.04), 0.2, False, color=(0.6, 0.5, 0.3), cause="too low"),
    ObjectSpec("small_duck", "duck_vhacd.obj", (0.10, 0.09, 0.07), 0.1, False, rpy=UPRIGHT_Y, cause="too low"),
    ObjectSpec("lego", "lego/lego.obj", (0.06, 0.045, 0.045), 0.05, False, rpy=UPRIGHT_Y, cause="too small"),
    ObjectSpec("domino", CUBE, (0.05, 0.025, 0.10), 0.05, False, cause="too narrow"),
    ObjectSpec("pillar", "jenga/jenga.obj", (0.07, 0.07, 0.36), 0.3, False, cause="too narrow"),
)
