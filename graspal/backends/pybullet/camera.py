"""The head's depth camera: an Asus-Xtion-like sensor rendered with TinyRenderer (DESIGN §6).

Metric depth from the z-buffer, far·near / (far − (far − near)·zbuf), then the sensor's faults:
axial noise growing with depth, σ(z) = a + b (z − 0.4)² (Nguyen, Izadi & Lovell 2012, measured
on a Kinect, whose structured-light design the Xtion shares), returns outside the working range
missing, pixels at depth discontinuities (jumps in inverse depth, which a structured-light
sensor measures) missing with some probability (the projector's shadow), and a few missing at
random. Missing pixels are NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as p
from pybullet_utils.bullet_client import BulletClient

from graspal.errors import require
from graspal.trial import Camera

# OpenCV optical axes (x right, y down, z forward) in the camera link's axes (x forward, y left, z up)
LINK_R_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


class DepthCamera:
    """Renders the depth image z of 001 §II-D / 000 §IV-B: (height, width) float32 metres, NaN missing."""

    @dataclass
    class Config:
        width: int = 160  # image width, px (the Xtion's 640×480 subsampled, 001 §II-D)
        height: int = 120  # image height, px
        vfov_deg: float = 45.0  # vertical field of view (Xtion: 58° × 45°; 160/120 gives 57.8° across)
        near: float = 0.05  # renderer near plane, m
        far: float = 6.0  # renderer far plane, m
        min_range: float = 0.35  # returns closer than this are missing, m
        max_range: float = 3.5  # returns farther than this are missing, m (Xtion: 0.8–3.5 m nominal)
        noise_base: float = 0.0012  # a of σ(z) = a + b (z − 0.4)², m
        noise_quad: float = 0.0019  # b of σ(z), 1/m
        dropout: float = 0.005  # fraction of pixels missing at random
        edge_dropout: float = 0.5  # probability that a pixel at a depth discontinuity is missing
        edge_jump: float = 0.1  # a jump in inverse depth to a neighbour larger than this is a discontinuity, 1/m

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

    def __init__(self, config: Config, client: BulletClient) -> None:
        self.config = config
        self.client = client
        c = config
        self.projection = client.computeProjectionMatrixFOV(c.vfov_deg, c.width / c.height, c.near, c.far)
        f = (c.height / 2) / math.tan(math.radians(c.vfov_deg) / 2)  # square pixels: fx = fy
        self.K = np.array([[f, 0.0, c.width / 2 - 0.5], [0.0, f, c.height / 2 - 0.5], [0.0, 0.0, 1.0]])
        self.view: list[float] = []
        self.pose = np.eye(4)

    def aim(self, position: np.ndarray, orientation: tuple[float, float, float, float]) -> None:
        """Place the camera at a link pose (robot frame = world frame); the link's x axis looks ahead."""
        R = np.asarray(self.client.getMatrixFromQuaternion(orientation)).reshape(3, 3)
        eye = np.asarray(position, dtype=float)
        self.view = self.client.computeViewMatrix(eye.tolist(), (eye + R[:, 0]).tolist(), R[:, 2].tolist())
        self.pose = np.eye(4)
        self.pose[:3, :3] = R @ LINK_R_OPTICAL
        self.pose[:3, 3] = eye

    def camera(self) -> Camera:
        """Intrinsics and the optical frame's pose (OpenCV axes) in the robot frame."""
        return Camera(self.config.width, self.config.height, self.K.copy(), self.pose.copy())

    def render(self) -> np.ndarray:
        """Noise-free metric depth (H, W) float64 along the optical axis, m."""
        c = self.config
        _, _, _, zbuf, _ = self.client.getCameraImage(
            c.width, c.height, self.view, self.projection, renderer=p.ER_TINY_RENDERER,
            flags=p.ER_NO_SEGMENTATION_MASK, shadow=0)
        zbuf = np.asarray(zbuf, dtype=np.float64).reshape(c.height, c.width)
        return c.far * c.near / (c.far - (c.far - c.near) * zbuf)

    def sense(self, rng: np.random.Generator) -> np.ndarray:
        """One depth frame as the sensor returns it: float32 metres, NaN where missing."""
        return corrupt(self.render(), self.config, rng)


def corrupt(depth: np.ndarray, c: DepthCamera.Config, rng: np.random.Generator) -> np.ndarray:
    """Apply the sensor model of the module docstring to noise-free depth."""
    noisy = depth + (c.noise_base + c.noise_quad * (depth - 0.4) ** 2) * rng.standard_normal(depth.shape)
    missing = (depth < c.min_range) | (depth > c.max_range) | (rng.random(depth.shape) < c.dropout)
    inverse = 1.0 / depth  # structured light measures disparity, ∝ 1/z: edges are jumps in it
    jump = np.zeros(depth.shape, dtype=bool)
    dx = np.abs(np.diff(inverse, axis=1)) > c.edge_jump
    dy = np.abs(np.diff(inverse, axis=0)) > c.edge_jump
    jump[:, 1:] |= dx
    jump[:, :-1] |= dx
    jump[1:, :] |= dy
    jump[:-1, :] |= dy
    missing |= jump & (rng.random(depth.shape) < c.edge_dropout)
    out = noisy.astype(np.float32)
    out[missing] = np.nan
    return out
