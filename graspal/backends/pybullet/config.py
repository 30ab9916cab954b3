"""The pybullet backend's options (``+backend=pybullet``): importable without pybullet, for the command's
config and help. Each class of the backend takes its part (``DepthCamera.Config`` is :class:`CameraConfig`)."""

from __future__ import annotations

from dataclasses import dataclass

from graspal.backends.pybullet.catalog import CATALOG, TARGETS
from graspal.backends.pybullet.objects import DISTRACTORS
from graspal.control.goals import GoalSampler
from graspal.core.errors import require
from graspal.core.options import option
from graspal.core.trial import SPLITS


@dataclass
class CameraConfig:
    """The head's depth camera (DepthCamera): an Xtion-like sensor and its noise."""

    width: int = option(160, "image width, px (the Xtion's 640×480 subsampled, Wong et al. 2016 §II-D)")
    height: int = option(120, "image height, px")
    vfov_deg: float = option(45.0, "vertical field of view (Xtion: 58° × 45°; 160/120 gives 57.8° across)")
    near: float = option(0.05, "renderer near plane, m")
    far: float = option(6.0, "renderer far plane, m")
    min_range: float = option(0.35, "returns closer than this are missing, m")
    max_range: float = option(3.5, "returns farther than this are missing, m (Xtion: 0.8–3.5 m nominal)")
    noise_base: float = option(0.0012, "a of σ(z) = a + b (z − 0.4)², m")
    noise_quad: float = option(0.0019, "b of σ(z), 1/m")
    dropout: float = option(0.005, "fraction of pixels missing at random")
    edge_dropout: float = option(0.5, "probability that a pixel at a depth discontinuity is missing")
    edge_jump: float = option(0.1, "a jump in inverse depth to a neighbour larger than this is a discontinuity, 1/m")

    def __post_init__(self) -> None:
        require(self.width > 0 and self.height > 0, "width/height", (self.width, self.height), "positive pixels")
        require(0 < self.vfov_deg < 180, "vfov_deg", self.vfov_deg, "an angle in (0, 180) degrees")
        require(0 < self.near < self.far, "near", self.near, f"a positive distance below far={self.far}")
        require(0 <= self.min_range < self.max_range <= self.far, "min_range/max_range",
                (self.min_range, self.max_range), f"0 ≤ min_range < max_range ≤ far={self.far}")
        require(self.noise_base >= 0 and self.noise_quad >= 0, "noise_base/noise_quad",
                (self.noise_base, self.noise_quad), "non-negative numbers")
        for key in ("dropout", "edge_dropout"):
            require(0 <= getattr(self, key) <= 1, key, getattr(self, key), "a probability in [0, 1]")
        require(self.edge_jump > 0, "edge_jump", self.edge_jump, "a positive inverse distance in 1/m")


@dataclass
class RobotConfig:
    """The simulated robot's servos and rest posture (PybulletRobot)."""

    kp: float = option(120.0, "arm joint stiffness of the PD servo, N·m/rad")
    kd: float = option(3.0, "arm joint damping of the PD servo, N·m·s/rad")
    max_torque: float = option(40.0, "arm joint torque limit, N·m")
    wrist_force: float = option(20.0, "wrist and head position-motor force limit, N·m")
    home: list[float] = option([0.12, 0.34, 0.32], "left hand's rest, m (right mirrored)")
    pad_friction: float = option(1.2, "lateral friction of the paddles (Bullet multiplies it by the object's)")
    pad_spinning_friction: float = option(0.0, "torsional friction of the paddles about a contact's normal, m")
    pad_rolling_friction: float = option(0.0, "rolling friction of the paddles, m")

    def __post_init__(self) -> None:
        require(self.kp > 0, "kp", self.kp, "a positive stiffness")
        require(self.kd >= 0, "kd", self.kd, "a non-negative damping")
        require(self.max_torque > 0, "max_torque", self.max_torque, "a positive torque")
        require(self.wrist_force > 0, "wrist_force", self.wrist_force, "a positive torque")
        require(len(self.home) == 3, "home", self.home, "3 numbers (x, y, z) in m")
        for key in ("pad_friction", "pad_spinning_friction", "pad_rolling_friction"):
            require(getattr(self, key) >= 0, key, getattr(self, key), "a non-negative coefficient")


TARGET_KEYS = {split: f"{split}_objects" for split in SPLITS}  # SceneConfig's field of each split's targets


@dataclass
class SceneConfig:
    """Which objects a scene holds and where they are placed (SceneSampler)."""

    train_objects: list[str] = option([s.name for s in TARGETS["train"]],
                                      'targets, split "train" (the distractors too: each fails for its cause)')
    val_objects: list[str] = option([s.name for s in TARGETS["val"]],
                                    'novel targets, split "val": the validation objects every choice rests on')
    test_objects: list[str] = option([s.name for s in TARGETS["test"]],
                                     'novel targets, split "test": sealed, for the figures a report states')
    near_objects: list[str] = option([s.name for s in TARGETS["near"]],
                                     'near-twin targets (rescaled training meshes), split "near"')
    distractors: list[str] = option([s.name for s in DISTRACTORS], "distractor objects")
    train_distractors: list[int] = option([0, 3], "[min, max] distractors per train scene")
    test_distractors: list[int] = option([0, 2], "[min, max] distractors per test scene")
    target_x: list[float] = option([0.25, 0.43], "target centre x range, m")
    target_y: list[float] = option([-0.04, 0.04], "target centre y range, m")
    workspace: list[float] = option([0.1, 1.1, -0.5, 0.5], "x0, x1, y0, y1 in front, m")
    reach_x: float = option(0.65, 'distractors "out of reach" lie beyond this x, m')
    beside_y: float = option(0.4, "\"occluding\" distractors lie beyond |y| = this (outside the hands' paths), m")

    def __post_init__(self) -> None:
        for key in (*TARGET_KEYS.values(), "distractors"):
            names = getattr(self, key)
            unknown = [n for n in names if n not in CATALOG]
            require(not unknown, key, unknown, f"names of objects in {sorted(CATALOG)}")
            require(key == "distractors" or len(names) > 0, key, names, "at least one object")
        seen = set(self.train_objects)
        for key in ("val_objects", "test_objects", "near_objects"):
            shared = sorted(seen & set(getattr(self, key)))
            require(not shared, key, shared, "objects of no other split (novel objects: never trained on)")
            seen |= set(getattr(self, key))

    def targets(self, split: str) -> list[str]:
        """The target objects of ``split`` (one of graspal.core.trial.SPLITS)."""
        require(split in TARGET_KEYS, "split", split, f"one of {', '.join(TARGET_KEYS)}")
        return getattr(self, TARGET_KEYS[split])
        for key in ("train_distractors", "test_distractors"):
            lo_hi = getattr(self, key)
            require(len(lo_hi) == 2 and 0 <= lo_hi[0] <= lo_hi[1], key, lo_hi, "[min, max] with 0 ≤ min ≤ max")
            require(lo_hi[1] <= len(self.distractors), key, lo_hi,
                    f"at most {len(self.distractors)} (the number of distractor objects)")
        for key in ("target_x", "target_y"):
            lo_hi = getattr(self, key)
            require(len(lo_hi) == 2 and lo_hi[0] <= lo_hi[1], key, lo_hi, "a range [low, high]")
        require(len(self.workspace) == 4, "workspace", self.workspace, "[x0, x1, y0, y1]")


@dataclass
class PybulletConfig:
    """The simulation: rates, the head, the world's bounds, and its parts' options."""

    physics_hz: int = option(240, "stepSimulation rate, Hz")
    control_hz: int = option(40, "control rate (one controller step per period), Hz; divides physics_hz")
    frame_hz: float = option(10.0, "depth frames per second of simulated time (Wong et al. 2016 §II-C: 10 Hz)")
    pregrasp_frames: int = option(
        5, "frames each trial takes at rest before its program acts, each with its own sensor noise: the novel "
        "trials' samples, and the K frames that decide a trial (Wong et al. 2016 §III: K = 5)")
    solver_iterations: int = option(50, "pybullet's numSolverIterations")
    settle_s: float = option(0.3, "a new scene settles at least this long before its snapshot, s")
    settle_max_s: float = option(0.3, "and on until every object is still, at most this long, s (wong2016: 2)")
    still_speed: float = option(0.01, "an object is still below this speed, m/s")
    head_tilt: list[float] = option([0.85, 1.15], "range of the random head angle s, rad")
    bounds: list[float] = option([-0.5, 2.0, -1.5, 1.5, -0.2, 2.0], "objects beyond: blow-up")
    floor_friction: float = option(0.8, "lateral friction of the floor")
    max_workers: int = option(64, "parallel workers (one client per process)")
    camera: CameraConfig = option(CameraConfig, "the head's depth camera")
    robot: RobotConfig = option(RobotConfig, "servo gains, home posture")
    scenes: SceneConfig = option(SceneConfig, "object sets and placement")
    goals: GoalSampler.Config = option(GoalSampler.Config, "Takahashi et al. 2018 §IV-C's goal distribution")

    def __post_init__(self) -> None:
        require(self.physics_hz > 0, "physics_hz", self.physics_hz, "a positive rate in Hz")
        require(self.control_hz > 0 and self.physics_hz % self.control_hz == 0, "control_hz", self.control_hz,
                f"a positive rate that divides physics_hz={self.physics_hz}")
        require(0 < self.frame_hz <= self.control_hz, "frame_hz", self.frame_hz,
                f"a rate in (0, control_hz={self.control_hz}]")
        require(self.pregrasp_frames > 0, "pregrasp_frames", self.pregrasp_frames, "a positive number of frames")
        require(self.solver_iterations > 0, "solver_iterations", self.solver_iterations, "a positive integer")
        require(self.settle_s >= 0, "settle_s", self.settle_s, "a non-negative number of seconds")
        require(self.settle_max_s >= self.settle_s, "settle_max_s", self.settle_max_s,
                f"at least settle_s={self.settle_s} s")
        require(self.still_speed > 0, "still_speed", self.still_speed, "a positive speed in m/s")
        require(len(self.head_tilt) == 2 and self.head_tilt[0] <= self.head_tilt[1], "head_tilt",
                self.head_tilt, "a range [low, high] in rad")
        require(len(self.bounds) == 6, "bounds", self.bounds, "[x0, x1, y0, y1, z0, z1] in m")
        require(self.floor_friction >= 0, "floor_friction", self.floor_friction, "a non-negative coefficient")
        require(self.max_workers > 0, "max_workers", self.max_workers, "a positive integer")

