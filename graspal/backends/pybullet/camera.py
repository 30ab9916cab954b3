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

import numpy as np

from graspal.backends.pybullet.bullet import BulletClient, p
from graspal.backends.pybullet.config import CameraConfig
from graspal.core.trial import Camera
from graspal.robot import model as robot_model

LINK_R_OPTICAL = np.array(robot_model.LINK_R_OPTICAL)  # the optical (OpenCV) axes in the camera link's


class DepthCamera:
    """Renders the depth image z of 001 §II-D / 000 §IV-B: (height, width) float32 metres, NaN missing."""

    Config = CameraConfig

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
