"""Scenes: which objects lie where for one trial, drawn from the trial's seed (001 §II-C, §III).

A scene has one target from the split's set (SceneConfig.targets), placed where 000's goal distribution straddles it
about half the time (in the band of goal x, near y = 0, any yaw), and distractors of three
kinds (001 §II-C): out of reach (beyond the arms, inside the 1 m × 1 m workspace), on top of the
target, or occluding (tall ones beside the hands' paths, hiding the floor behind them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from graspal.backends.pybullet.bullet import BulletClient, p
from graspal.backends.pybullet.catalog import CATALOG
from graspal.backends.pybullet.config import SceneConfig
from graspal.backends.pybullet.objects import DATA, ObjectSpec, mesh_bounds
from graspal.backends.pybullet.robot import COLLIDE
from graspal.core.trial import SceneObject

DISTRACTOR_KINDS = ("out_of_reach", "on_top", "occluding")


@dataclass
class Placement:
    """Where one object goes: its centre's floor point (or the top it rests on) and yaw."""

    spec: ObjectSpec
    position: np.ndarray
    yaw: float
    role: str  # "target" or "distractor" (graspal.core.trial.SceneObject.role)


class SceneSampler:
    """Draws the objects and poses of a scene from a numpy Generator."""

    Config = SceneConfig

    def __init__(self, config: Config) -> None:
        self.config = config

    def sample(self, rng: np.random.Generator, split: str) -> list[Placement]:
        c = self.config
        targets = c.targets(split)
        spec = CATALOG[targets[int(rng.integers(len(targets)))]]
        target = Placement(spec, np.array([rng.uniform(*c.target_x), rng.uniform(*c.target_y), 0.0]),
                           float(rng.uniform(-math.pi, math.pi)), "target")
        placed = [target]
        lo, hi = c.train_distractors if split == "train" else c.test_distractors
        count = int(rng.integers(lo, hi + 1))
        names = [c.distractors[i] for i in rng.permutation(len(c.distractors))[:count]]
        for name in names:
            kind = DISTRACTOR_KINDS[int(rng.integers(len(DISTRACTOR_KINDS)))]
            placement = self._distractor(CATALOG[name], kind, placed, rng)
            if placement is not None:
                placed.append(placement)
        return placed

    def _distractor(self, spec: ObjectSpec, kind: str, placed: list[Placement],
                    rng: np.random.Generator) -> Placement | None:
        c = self.config
        x0, x1, y0, y1 = c.workspace
        yaw = float(rng.uniform(-math.pi, math.pi))
        if kind == "on_top":  # stacked on the target and on whatever already lies on it
            target = placed[0]
            top = max(pl.position[2] + pl.spec.upright_extents()[2] for pl in placed
                      if np.linalg.norm(pl.position[:2] - target.position[:2]) < 0.1)
            xy = target.position[:2] + rng.uniform(-0.03, 0.03, size=2)
            return Placement(spec, np.array([xy[0], xy[1], top]), yaw, "distractor")
        for _ in range(20):  # rejection sampling against the footprints placed so far
            if kind == "out_of_reach":
                xy = np.array([rng.uniform(c.reach_x, x1), rng.uniform(y0, y1)])
            else:
                side = 1.0 if rng.random() < 0.5 else -1.0
                xy = np.array([rng.uniform(x0 + 0.1, c.reach_x), side * rng.uniform(c.beside_y, y1)])
            radius = _radius(spec)
            if all(np.linalg.norm(xy - q.position[:2]) > radius + _radius(q.spec) for q in placed):
                return Placement(spec, np.array([xy[0], xy[1], 0.0]), yaw, "distractor")
        return None


def _radius(spec: ObjectSpec) -> float:
    """Radius of the object's footprint, any yaw, m."""
    ext = spec.upright_extents()
    return 0.5 * float(math.hypot(ext[0], ext[1]))


class SceneObjects:
    """The placed objects of one scene, loaded into a freshly reset client."""

    def __init__(self, client: BulletClient, placements: list[Placement]) -> None:
        self.client = client
        self.placed = list(placements)
        self.bodies = [_load(client, pl) for pl in placements]

    def refresh_colliders(self) -> None:
        """Re-add the objects to the broadphase (drops their contact pairs; see PybulletBackend)."""
        for body in self.bodies:
            self.client.setCollisionFilterGroupMask(body, -1, COLLIDE, COLLIDE)

    def poses(self) -> list[SceneObject]:
        """The objects as they lie now, each with its box (the scaled mesh's, centred on the body's frame)."""
        out = []
        for pl, body in zip(self.placed, self.bodies):
            pos, orn = self.client.getBasePositionAndOrientation(body)
            out.append(SceneObject(pl.spec.name, tuple(pos), tuple(orn), pl.role, size=pl.spec.size))
        return out

    def speed(self) -> float:
        """The fastest object's linear speed, m/s (0 for an empty scene)."""
        return max((float(np.linalg.norm(self.client.getBaseVelocity(body)[0])) for body in self.bodies), default=0.0)

    def lost(self, bounds: np.ndarray) -> str:
        """Why the scene is broken (an object non-finite or thrown out of ``bounds`` (2, 3)), or ""."""
        for pl, body in zip(self.placed, self.bodies):
            pos = np.asarray(self.client.getBasePositionAndOrientation(body)[0])
            if not np.all(np.isfinite(pos)):
                return f"sim blow-up: {pl.spec.name} has a non-finite position"
            if np.any(pos < bounds[0]) or np.any(pos > bounds[1]):
                return f"sim blow-up: {pl.spec.name} was thrown out of the workspace to {tuple(np.round(pos, 2))}"
        return ""


def _load(client: BulletClient, placement: Placement) -> int:
    """One body from a pybullet_data mesh scaled to ``spec.size``, its frame at the mesh's box centre,
    resting upright at the placement (pybullet caches the parsed meshes, so reloading is cheap)."""
    spec = placement.spec
    lo, hi = mesh_bounds(spec.mesh)
    scale = np.asarray(spec.size) / (hi - lo)
    offset = (-(lo + hi) / 2 * scale).tolist()
    path = str(DATA / spec.mesh)
    collision = client.createCollisionShape(p.GEOM_MESH, fileName=path, meshScale=scale.tolist(),
                                            collisionFramePosition=offset)
    visual = client.createVisualShape(p.GEOM_MESH, fileName=path, meshScale=scale.tolist(),
                                      visualFramePosition=offset, rgbaColor=[*spec.color, 1.0])
    z = placement.position[2] + spec.upright_extents()[2] / 2 + 0.002
    _, quat = client.multiplyTransforms([0, 0, 0], client.getQuaternionFromEuler([0, 0, placement.yaw]),
                                        [0, 0, 0], client.getQuaternionFromEuler(spec.rpy))
    body = client.createMultiBody(spec.mass, collision, visual,
                                  [float(placement.position[0]), float(placement.position[1]), float(z)], quat)
    client.changeDynamics(body, -1, lateralFriction=spec.friction, rollingFriction=spec.rolling,
                          spinningFriction=0.001, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING)
    client.setCollisionFilterGroupMask(body, -1, COLLIDE, COLLIDE)
    return body
