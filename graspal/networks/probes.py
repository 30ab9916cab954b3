"""Goal probes: the depth the camera sees at points on the paddles' goal pose, against those points' own depth.

graspal's addition to 000 §IV-B, whose head joins the goals g and the head angle s to the trunk's
features and must learn from the labels alone where in the image a goal lies, through a head angle
that moves the image with every trial. The probes give the head that projection, from the robot's
geometry: a grid of points P on the plane midway between the two hands' goals, spanning a paddle's
length (x) and height (z) about the goal; each projected through the head camera at head angle s,
the pinhole model

    p_c = R_c(s)ᵀ (P − e(s)),   u = f·x_c / z_c + c_x,   v = f·y_c / z_c + c_y,

with the camera on the tilting head (e(s) = pivot + R_y(s)·mount, R_c(s) = R_y(s)·R_link→optical) and
f = (H/2) / tan(vfov/2); the depth image is sampled there (bilinear, at half resolution), and the
probe's value is (depth seen − z_c) / scale, clipped to ±3: negative where a surface lies in front of
the point (something between the paddles), positive where the camera sees past it. The probes are a
parameter-free function of (depth, g, s), so the head stays an MLP on its first layer's input, and
noise on g (000 eq. 4) moves the probes as it moves the goal.
"""

from __future__ import annotations

import math

import numpy as np

import torch
from torch import nn
from torch.nn import functional as F

from graspal.core.errors import InputError
from graspal.core.trial import Camera
from graspal.networks.config import ProbeConfig
from graspal.robot.model import LINK_R_OPTICAL

CLIP = 3.0  # a probe's value is clipped to ±CLIP units of ``scale``
POOL = 2  # the depth map the probes sample is the image averaged over POOL×POOL pixels
# A recorded camera agrees with the probes' model within these: its origin, axes, focal length and centre.
ORIGIN_M, AXES_RAD, PIXELS = 0.005, 0.005, 0.5


def depth_map_size(height: int, width: int) -> tuple[int, int]:
    """(h, w) of the depth map that the trunk passes to the probes: the image at 1/POOL resolution."""
    return max(1, height // POOL), max(1, width // POOL)


def depth_map(depth: torch.Tensor, height: int, width: int) -> torch.Tensor:
    """Depth (B, H, W) → its average over POOL×POOL blocks, flattened (B, h·w), covering the same field of view."""
    return F.adaptive_avg_pool2d(depth.unsqueeze(1), depth_map_size(height, width)).flatten(1)


class GoalProbes(nn.Module):
    """(depth map, g, s) → the probes' values (B, n), n = grid[0]·grid[1]; no weights."""

    def __init__(self, config: ProbeConfig, input_size: tuple[int, int]) -> None:
        super().__init__()
        self.config = config
        self.input_size = input_size
        height, width = input_size
        self.focal = (height / 2) / math.tan(math.radians(config.vfov_deg) / 2)
        self.centre = ((width - 1) / 2, (height - 1) / 2)  # c_x, c_y: the image's centre, as the camera's
        (length, tall), (along, up) = config.span, config.grid
        dx, dz = torch.linspace(-length / 2, length / 2, along), torch.linspace(-tall / 2, tall / 2, up)
        if along == 1:
            dx = torch.zeros(1)
        if up == 1:
            dz = torch.zeros(1)
        offsets = torch.stack(torch.meshgrid(dx, torch.zeros(1), dz, indexing="ij"), -1).reshape(-1, 3)
        self.register_buffer("offsets", offsets, persistent=False)  # (n, 3), x-major
        self.register_buffer("pivot", torch.tensor(config.pivot), persistent=False)
        self.register_buffer("mount", torch.tensor(config.mount), persistent=False)
        self.register_buffer("link_r_optical", torch.tensor(LINK_R_OPTICAL), persistent=False)

    @property
    def count(self) -> int:
        return int(self.offsets.shape[0])

    def points(self, g: torch.Tensor) -> torch.Tensor:
        """Goals (B, 7) → the probe points P (B, n, 3) in the robot frame: the grid about the hands' midpoint."""
        middle = (g[:, 0:3] + g[:, 3:6]) / 2
        return middle[:, None, :] + self.offsets

    def camera_pose(self, s: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Head angle s (B, 1) → (R_c (B, 3, 3), e (B, 3)): the optical frame's axes and origin in the robot frame."""
        a = s[:, 0]
        cos, sin, zero, one = torch.cos(a), torch.sin(a), torch.zeros_like(a), torch.ones_like(a)
        tilt = torch.stack([torch.stack([cos, zero, sin], 1), torch.stack([zero, one, zero], 1),
                            torch.stack([-sin, zero, cos], 1)], 1)  # R_y(s): the head tilts about y
        return tilt @ self.link_r_optical, self.pivot + tilt @ self.mount

    def project(self, points: torch.Tensor, s: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Points (B, n, 3) in the robot frame → (u, v, z_c), each (B, n): pixel coordinates and depth."""
        rotation, eye = self.camera_pose(s)
        p = torch.einsum("bji,bnj->bni", rotation, points - eye[:, None, :])
        depth = p[..., 2].clamp(min=1e-3)
        return self.focal * p[..., 0] / depth + self.centre[0], self.focal * p[..., 1] / depth + self.centre[1], depth

    def forward(self, depth: torch.Tensor, g: torch.Tensor, s: torch.Tensor) -> torch.Tensor:
        """Depth map (B, h·w) in metres (:func:`depth_map`), goals (B, 7), head angle (B, 1) → values (B, n)."""
        height, width = self.input_size
        u, v, z = self.project(self.points(g), s)
        grid = torch.stack([(u + 0.5) / width * 2 - 1, (v + 0.5) / height * 2 - 1], -1).unsqueeze(2)
        finite = torch.isfinite(grid).flatten(1).all(1)
        if not bool(finite.all()):  # grid_sample reads out of bounds on a non-finite point
            raise InputError(f"goal probes: {int((~finite).sum())} of {len(finite)} samples project to no pixel; "
                             "expected finite goals g (metres) and head angles s (radians)")
        seen = F.grid_sample(depth.view(-1, 1, *depth_map_size(height, width)), grid.to(depth.dtype),
                             mode="bilinear", padding_mode="border", align_corners=False)[:, 0, :, 0]
        return ((seen - z) / self.config.scale).clamp(-CLIP, CLIP)


def camera_mismatch(probes: GoalProbes, head_angle: float, camera: Camera) -> str | None:
    """How the probes' head camera at ``head_angle`` differs from ``camera`` as a trial recorded it; None where
    it agrees (origin within ORIGIN_M, axes within AXES_RAD, focal length and centre within PIXELS)."""
    height, width = probes.input_size
    if (camera.height, camera.width) != (height, width):
        return f"the recorded image is {camera.width}×{camera.height} px, the network's {width}×{height}"
    with torch.no_grad():
        rotation, eye = (t[0].double().cpu().numpy() for t in probes.camera_pose(torch.tensor([[head_angle]])))
    pose = camera.robot_T_camera
    origin = float(np.linalg.norm(eye - pose[:3, 3]))
    axes = float(np.arccos(np.clip((np.trace(rotation.T @ pose[:3, :3]) - 1) / 2, -1.0, 1.0)))
    focal = max(abs(probes.focal - camera.K[0, 0]), abs(probes.focal - camera.K[1, 1]))
    centre = max(abs(probes.centre[0] - camera.K[0, 2]), abs(probes.centre[1] - camera.K[1, 2]))
    checks = ((origin > ORIGIN_M, f"origin by {origin * 1000:.1f} mm (pivot, mount)"),
              (axes > AXES_RAD, f"axes by {math.degrees(axes):.2f}° (pivot, mount)"),
              (focal > PIXELS, f"focal length by {focal:.1f} px (vfov_deg)"),
              (centre > PIXELS, f"principal point by {centre:.1f} px (the probes take the image's centre)"))
    wrong = [what for bad, what in checks if bad]
    return f"at head angle {head_angle:.3f} rad they differ in {', '.join(wrong)}" if wrong else None
