"""PybulletBackend: the simulated uBot-6-like robot as a LiveBackend (001 §II-C, 000 §IV-C).

One BulletClient in ``p.DIRECT`` per worker process (DESIGN §6). ``new_scene`` builds the
seed's scene, lets it settle, and saves a snapshot; ``execute`` restores that snapshot and
runs the control program closed-loop, recording depth at ``frame_hz`` of simulated time plus a
frame whenever the controller state changes (001 §II-C), φ/φ̇ per controller, hand contact forces
per step, joint states, the camera and the objects' poses.

Random streams of one seed (numpy Generators, no global state): the scene (objects, poses, head
angle), the observation's depth noise, and the trial's depth noise. The same seed, goal and
controller config give the same trial bit for bit.
"""

from __future__ import annotations


import numpy as np

from graspal.backends.base import Observation, Scene
from graspal.backends.pybullet.bullet import BulletClient, connect, p
from graspal.backends.pybullet.camera import DepthCamera
from graspal.backends.pybullet.catalog import CATALOG
from graspal.backends.pybullet.config import PybulletConfig
from graspal.backends.pybullet.robot import COLLIDE, PybulletRobot
from graspal.backends.pybullet.scene import Placement, SceneObjects, SceneSampler
from graspal.control.base import Controller
from graspal.control.goals import GoalSampler
from graspal.core.errors import require
from graspal.core.trial import SPLITS, Goal, SceneObject, Trial

SCENE, OBSERVATION, TRIAL = 0, 1, 2  # random streams of one seed


class PybulletBackend:
    """The LiveBackend of a simulated robot; one per worker process."""

    Config = PybulletConfig

    def __init__(self, config: Config) -> None:
        self.config = config
        self.max_workers = config.max_workers
        self.scenes = SceneSampler(config.scenes)
        self.goals = GoalSampler(config.goals)
        self.bounds = np.asarray(config.bounds).reshape(3, 2).T
        self.worker = -1
        self.client: BulletClient | None = None
        self.camera: DepthCamera | None = None
        self.robot: PybulletRobot | None = None
        self.objects: SceneObjects | None = None
        self._home: np.ndarray | None = None
        self._snapshot: int | None = None
        self._scene: Scene | None = None
        self._physics_done = 0.0

    @property
    def physics_seconds(self) -> float:
        """Wall time this backend has spent inside stepSimulation (benchmarks' physics floor)."""
        return self._physics_done + (self.robot.physics_seconds if self.robot is not None else 0.0)

    # -- lifecycle -------------------------------------------------------------------------
    def start(self, worker: int) -> None:
        """Open this process's BulletClient (p.DIRECT)."""
        self.stop()
        self.client = connect()
        self.camera = DepthCamera(self.config.camera, self.client)
        self.worker = worker

    def stop(self) -> None:
        if self.client is not None:
            self.client.disconnect()
        self.client = self.camera = self.robot = self.objects = None
        self._snapshot = None

    def _world(self, placements: list[Placement]) -> tuple[BulletClient, PybulletRobot, SceneObjects]:
        """A fresh world: floor, robot and the scene's objects (about 10 ms; the meshes are cached)."""
        client, c = self.client, self.config
        if client is None or self.camera is None:
            raise RuntimeError("PybulletBackend: call start(worker) before using it")
        self._physics_done = self.physics_seconds
        client.resetSimulation()
        client.setGravity(0, 0, -9.81)
        client.setPhysicsEngineParameter(fixedTimeStep=1.0 / c.physics_hz, numSolverIterations=c.solver_iterations,
                                         deterministicOverlappingPairs=1)
        half = [5.0, 5.0, 0.05]  # a 10 m × 10 m floor slab
        floor = client.createMultiBody(0.0, client.createCollisionShape(p.GEOM_BOX, halfExtents=half),
                                       client.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[0.8, 0.8, 0.8, 1]),
                                       [0.0, 0.0, -half[2]])
        client.changeDynamics(floor, -1, lateralFriction=c.floor_friction)
        client.setCollisionFilterGroupMask(floor, -1, COLLIDE, COLLIDE)
        self.robot = PybulletRobot(c.robot, client, self.camera, c.physics_hz, c.control_hz, home=self._home)
        self._home = self.robot.home
        self.objects = SceneObjects(client, placements)
        return client, self.robot, self.objects

    def _forget_contacts(self) -> None:
        """Drop every contact pair, so a rerun from the snapshot meets no contacts of the last run.

        Bullet keeps a pair (its contact points in body coordinates, warm-start impulses, GJK's
        cached separating axis) until its bounding boxes have stopped overlapping for a while,
        and restoreState does not touch pairs. Re-adding the colliders of the robot's links and
        of the objects to the broadphase (pybullet does that whenever a collision filter is set)
        destroys their pairs.
        """
        assert self.robot is not None and self.objects is not None
        self.robot.refresh_colliders()
        self.objects.refresh_colliders()

    # -- scenes ----------------------------------------------------------------------------
    def new_scene(self, seed: int, split: str) -> Observation:
        """Build the scene drawn from ``seed`` (objects, poses, head angle), settle it, snapshot it.

        Every scene is built in a reset world, so it depends on its seed alone, never on the
        scenes this process built before it.
        """
        rng = np.random.default_rng([seed, SCENE])
        placements = self.scenes.sample(rng, split)
        return self._settle(placements, float(rng.uniform(*self.config.head_tilt)), seed, split)

    def replay_scene(self, seed: int, split: str, rng: np.random.Generator, position_sd: float,
                     yaw_sd: float) -> Observation:
        """The scene of ``seed`` again, each object moved by N(0, position_sd²) m in x, y and turned by
        N(0, yaw_sd²) rad: the same scene as a real robot meets it twice (label repeatability)."""
        require(position_sd >= 0 and yaw_sd >= 0, "jitter", (position_sd, yaw_sd), "non-negative deviations")
        scene = np.random.default_rng([seed, SCENE])
        placements = [Placement(pl.spec, pl.position + np.array([*rng.normal(0.0, position_sd, 2), 0.0]),
                                pl.yaw + float(rng.normal(0.0, yaw_sd)), pl.role)
                      for pl in self.scenes.sample(scene, split)]
        return self._settle(placements, float(scene.uniform(*self.config.head_tilt)), seed, split)

    def _settle(self, placements: list[Placement], head: float, seed: int, split: str) -> Observation:
        """Build ``placements`` in a reset world, let them settle, snapshot; the observation.

        The scene settles for ``settle_s``, then on until every object is still (an object still
        rolling or sliding at the snapshot would move in a way no depth image of it shows), for at
        most ``settle_max_s``.
        """
        client, robot, objects = self._world(placements)
        robot.rest(head)
        c = self.config
        for step in range(round(c.settle_max_s * c.control_hz)):
            if step >= round(c.settle_s * c.control_hz) and objects.speed() < c.still_speed:
                break
            robot.step()
        self._scene = Scene(seed, split, objects.poses(), broken=objects.lost(self.bounds))
        self._snapshot = client.saveState()
        robot.rng = np.random.default_rng([seed, OBSERVATION])
        return Observation(depth=robot.depth(), head_angle=robot.head_angle())

    def object_notes(self) -> dict[str, str]:
        """What the designer expects of each target object: "graspable" or why not (objects.CAUSES)."""
        c = self.config.scenes
        return {name: CATALOG[name].cause or "graspable" for split in SPLITS for name in c.targets(split)}

    def sample_goal(self, rng: np.random.Generator) -> Goal:
        return self.goals.sample(rng)

    # -- trials ----------------------------------------------------------------------------
    @property
    def scene_objects(self) -> list[SceneObject]:
        """The current scene's objects and their poses after settling."""
        return list(self._scene.objects) if self._scene is not None else []

    @property
    def broken(self) -> str:
        """Why the current scene is unusable (an object thrown out while settling), or ""."""
        return self._scene.broken if self._scene is not None else ""

    def lost(self) -> str:
        """Why the world broke during a trial (a sim blow-up, an object thrown out), or ""."""
        assert self.robot is not None and self.objects is not None
        return self.objects.lost(self.bounds) or _robot_lost(self.robot)

    def rewind(self) -> PybulletRobot:
        """Back to the current scene's snapshot, ready for a trial; the robot."""
        client, robot = self.client, self.robot
        if client is None or robot is None or self.objects is None or self._snapshot is None or self._scene is None:
            raise RuntimeError("PybulletBackend: call start(worker) and new_scene(seed, split) first")
        self._forget_contacts()
        client.restoreState(self._snapshot)
        robot.restart()
        robot.rng = np.random.default_rng([self._scene.seed, TRIAL])
        return robot

    def execute(self, goal: Goal, controller: Controller, trial_id: int) -> Trial:
        """Run ``controller`` toward ``goal`` from the current scene's snapshot; the recorded trial."""
        robot = self.rewind()
        assert self._scene is not None  # rewind() refuses to run without a scene
        return self._scene.run(robot, controller, goal, trial_id, self.config.frame_hz, self.lost,
                               self.config.pregrasp_frames)


def _robot_lost(robot: PybulletRobot) -> str:
    if not np.all(np.isfinite(robot.joint_positions())):
        return "sim blow-up: a robot joint is not finite"
    return ""
