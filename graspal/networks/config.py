"""The conv grasp networks' options (``network=conv1|conv3|conv5``) and the shapes of their conv stack,
importable without torch for the command's config and help."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspal.core.errors import require
from graspal.core.options import option
from graspal.core.trial import GOAL_SIZE

# 001 Fig. 9: (filters, kernel, stride) of the five conv layers; conv_n stacks the first n.
CONV_STACK: tuple[tuple[int, int, int], ...] = ((16, 8, 4), (32, 4, 2), (32, 4, 2), (32, 2, 1), (32, 2, 1))
MAX_SIDE = 4096  # px: a depth image's height or width (the Xtion's is 160×120 or 640×480)
MAX_WEIGHTS = 2**28  # the hidden layer's weights (1 GiB of float32): 001's conv1 on 160×120 has 4.6 M
SCALE = (1e-6, 1e6)  # an input's scale: beyond it the scaled float32 inputs vanish or overflow
OFFSET = 1e6  # |offset| of an input, in its units
DEPTH_SPAN = 1e-3  # m: the least depth_max − depth_min (depth is scaled by its inverse)


def conv_output(size: int, kernel: int, stride: int) -> int:
    """Output length of a valid (unpadded) convolution: ⌊(size − kernel) / stride⌋ + 1 (≤ 0: too small)."""
    return (size - kernel) // stride + 1


def trunk_shapes(conv_layers: int, height: int, width: int) -> list[tuple[int, int, int]]:
    """(C, H, W) after each conv layer of the stack on a height×width depth image."""
    shapes = []
    for filters, kernel, stride in CONV_STACK[:conv_layers]:
        height, width = conv_output(height, kernel, stride), conv_output(width, kernel, stride)
        shapes.append((filters, height, width))
    return shapes


@dataclass
class ProbeConfig:
    """Goal probes (graspal.networks.probes): the head camera and the span of the paddles they are taken over.

    The defaults are the uBot-6-like robot's (assets/ubot.urdf: the head_tilt joint and the camera_mount,
    the paddles' length and height) and the pybullet backend's camera; another robot sets its own.
    """

    enabled: bool = option(False, "give the head the depth seen at points on the paddles' goal pose (graspal's, "
                                  "not the papers'; network=conv1|conv3|conv5 turn it on, their presets off)")
    pivot: list[float] = option([0.0, 0.0, 0.80], "the head's tilt axis in the robot frame, m (tilt about y)")
    mount: list[float] = option([0.07, 0.0, 0.04], "the camera in the head's frame (x forward, z up), m")
    vfov_deg: float = option(45.0, "the camera's vertical field of view, deg (square pixels, centred principal point)")
    span: list[float] = option([0.10, 0.12], "the probed span (x forward, z up) about the goal: a paddle's length "
                                             "and height, m")
    grid: list[int] = option([3, 5], "probes along x and along z across the span")
    scale: float = option(0.1, "m of depth per unit of a probe's value (clipped to ±3 units)")

    def __post_init__(self) -> None:
        require(isinstance(self.enabled, bool), "enabled", self.enabled, "true or false")
        for key in ("pivot", "mount"):
            require(len(getattr(self, key)) == 3, key, getattr(self, key), "a point [x, y, z] in metres")
        require(0.0 < self.vfov_deg < 180.0, "vfov_deg", self.vfov_deg, "an angle in (0, 180) degrees")
        require(len(self.span) == 2 and all(v >= 0 for v in self.span), "span", self.span,
                "[length along x, height along z] in metres, both ≥ 0")
        require(len(self.grid) == 2 and all(isinstance(n, int) and n >= 1 for n in self.grid), "grid", self.grid,
                "[probes along x, probes along z], each a positive integer")
        require(in_scale(self.scale), "scale", self.scale, f"a depth in [{SCALE[0]:g}, {SCALE[1]:g}] m")

    @property
    def count(self) -> int:
        """Probes per goal: the head's extra inputs when enabled."""
        return self.grid[0] * self.grid[1] if self.enabled else 0


def in_scale(value: float) -> bool:
    """Whether ``value`` is an input scale the network's float32 inputs hold (SCALE)."""
    return SCALE[0] <= value <= SCALE[1]


@dataclass
class ConvNetConfig:
    """ConvNet's layers, its input's size and its scaling of depth, goals and head angle."""

    conv_layers: int = option(
        3, "how many of Wong et al. 2016 Fig. 9's five conv layers to stack (1, 3 or 5 in the papers)")
    input_height: int = option(120, "H of the depth image z, px (Wong et al. 2016 §II-D: 160×120)")
    input_width: int = option(160, "W of the depth image z, px")
    hidden: int = option(256, "units of the ReLU layer after the trunk (Wong et al. 2016 §II-D)")
    dropout: float = option(0.0, "p of the dropout layer after the hidden layer; 0: none (MEDO needs > 0)")
    depth_fill: float = option(0.0, "metres put where depth is NaN (missing); 0 is what the Xtion reports")
    depth_min: float = option(0.3, "depth is clipped to [depth_min, depth_max] m, then scaled to [0, 1]")
    depth_max: float = option(1.6, "far end of the clip range, m (the workspace's floor lies within 0.4–1.5 m)")
    # g' = (g − goal_offset) / goal_scale per element of g = (x_L, y_L, z_L, x_R, y_R, z_R, F_ref):
    # positions centred on Takahashi et al. 2018 §IV-C's sampling ranges, one 0.1 m scale for all of them (keeps the
    # geometry; MEIN's r_i = 0.03 m noise is 0.3 units on every axis); F_ref centred on its 10 N.
    goal_offset: list[float] = option([0.34, 0.30, 0.30, 0.34, -0.30, 0.30, 10.0],
                                      "subtracted from g = (x_L, y_L, z_L, x_R, y_R, z_R, F_ref), in g's units")
    goal_scale: list[float] = option([0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 10.0], "g's units per unit of the scaled g'")
    head_offset: float = option(0.0, "s' = (s − head_offset) / head_scale, s the head angle in rad")
    head_scale: float = option(1.0, "rad per unit of s'")
    probes: ProbeConfig = option(ProbeConfig, "goal probes beside the trunk's features (graspal.networks.probes)")

    def __post_init__(self) -> None:
        require(1 <= self.conv_layers <= len(CONV_STACK), "conv_layers", self.conv_layers,
                f"an integer in 1..{len(CONV_STACK)} (001 Fig. 9 uses 1, 3, 5)")
        for key in ("input_height", "input_width"):
            require(0 < getattr(self, key) <= MAX_SIDE, key, getattr(self, key), f"a number of pixels in 1..{MAX_SIDE}")
        _, h, w = trunk_shapes(self.conv_layers, self.input_height, self.input_width)[-1]
        require(h > 0 and w > 0, "input_height/input_width", (self.input_height, self.input_width),
                f"an image large enough for {self.conv_layers} conv layers (the last would be {h}×{w})")
        require(self.hidden > 0, "hidden", self.hidden, "a positive number of units")
        weights = (h * w * CONV_STACK[self.conv_layers - 1][0] + self.probes.count + GOAL_SIZE + 1) * self.hidden
        require(weights <= MAX_WEIGHTS, "hidden", self.hidden,
                f"a hidden layer of at most {MAX_WEIGHTS} weights (this one would hold {weights} on "
                f"{self.input_height}×{self.input_width} images)")
        require(0.0 <= self.dropout < 1.0, "dropout", self.dropout, "a probability in [0, 1)")
        require(np.isfinite(self.depth_fill), "depth_fill", self.depth_fill, "a finite depth in metres")
        require(self.depth_min >= 0, "depth_min", self.depth_min, "a depth ≥ 0 m")
        require(self.depth_max - self.depth_min >= DEPTH_SPAN, "depth_max", self.depth_max,
                f"≥ depth_min + {DEPTH_SPAN} m = {self.depth_min + DEPTH_SPAN:g}")
        for key, values in (("goal_offset", self.goal_offset), ("goal_scale", self.goal_scale)):
            require(len(values) == GOAL_SIZE, key, values, f"{GOAL_SIZE} numbers, one per element of g")
        require(all(map(in_scale, self.goal_scale)), "goal_scale", self.goal_scale,
                f"scales in [{SCALE[0]:g}, {SCALE[1]:g}], g's units per unit")
        require(in_scale(self.head_scale), "head_scale", self.head_scale,
                f"a scale in [{SCALE[0]:g}, {SCALE[1]:g}] rad per unit")
        for key, values in (("goal_offset", self.goal_offset), ("head_offset", [self.head_offset])):
            require(all(abs(v) <= OFFSET for v in values), key, getattr(self, key),
                    f"offsets within ±{OFFSET:g}")
