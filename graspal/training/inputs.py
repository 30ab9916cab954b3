"""Checks that the inputs reach the network's layers at a usable scale (graspal scales depth to [0, 1];
001 §II-D gives only the 160×120 subsampling),
and that a network's goal probes model the camera that recorded the trials.

ConvNet clips depth to [depth_min, depth_max] and scales it to [0, 1], and scales goals and head angle
by per-element offsets and scales (its Config). When those settings do not fit the recorded data, the
network sees a sliver of its input range, or inputs tens of units large; this says so in words.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torch import nn

from graspal.core import artifacts
from graspal.core.errors import InputError
from graspal.core.samples import Samples
from graspal.networks.probes import camera_mismatch

ROWS = 256  # samples the check looks at, evenly spread over the set
SPAN = 0.25  # depth's 1st–99th percentile should cover at least a quarter of [0, 1]
CLIPPED = 0.01  # at most this fraction of measured depth values outside [depth_min, depth_max]
LARGE = 5.0  # a scaled goal or head-angle input whose |mean| or std exceeds this is badly scaled
NAMES = ("x_L", "y_L", "z_L", "x_R", "y_R", "z_R", "F_ref", "head angle")


def input_check(network: nn.Module, samples: Samples) -> tuple[dict, list[str]]:
    """(statistics, warnings) of the inputs as the network's first layers see them.

    Networks without ConvNet's input settings (``config.depth_min``/``depth_max``, ``scaled``) are not checked.
    """
    config = getattr(network, "config", None)
    if not hasattr(config, "depth_max") or not callable(getattr(network, "scaled", None)) or len(samples) == 0:
        return {}, []
    rows = np.unique(np.linspace(0, len(samples) - 1, min(ROWS, len(samples))).astype(int))
    z = samples.z[rows]
    measured = z[np.isfinite(z)]
    low, high = config.depth_min, config.depth_max
    p1, p99 = ((np.percentile(measured, [1, 99]) - low) / (high - low)).clip(0, 1) if measured.size else (0.0, 0.0)
    clipped = float(((measured < low) | (measured > high)).mean()) if measured.size else 0.0
    device = next(network.parameters()).device
    with torch.no_grad():
        scaled = network.scaled(*(torch.as_tensor(a[rows], dtype=torch.float32, device=device)
                                  for a in (samples.g, samples.s))).cpu().numpy()
    mean, std = scaled.mean(0), scaled.std(0)
    stats = {
        "depth_missing_fraction": float(1.0 - np.isfinite(z).mean()),
        "depth_clipped_fraction": clipped,
        "depth_scaled_p1": float(p1),
        "depth_scaled_p99": float(p99),
        "scaled_mean": dict(zip(NAMES, map(float, mean))),
        "scaled_std": dict(zip(NAMES, map(float, std))),
    }
    warnings = []
    if p99 - p1 < SPAN:
        warnings.append(f"inputs: depth reaches the network as [{p1:.2f}, {p99:.2f}] of its [0, 1] (1st–99th "
                        f"percentile; depth_min={low}, depth_max={high} m): a narrower range would use more of it")
    if clipped > CLIPPED:
        warnings.append(f"inputs: {100 * clipped:.1f}% of measured depth lies outside [depth_min, depth_max] = "
                        f"[{low}, {high}] m and is clipped")
    for name, m, s in zip(NAMES, mean, std):
        if abs(m) > LARGE or s > LARGE:
            key = "head_offset/head_scale" if name == "head angle" else "goal_offset/goal_scale"
            warnings.append(f"inputs: {name} reaches the network with mean {m:.2f}, std {s:.2f} after scaling "
                            f"(expected within ±{LARGE:g}): set {key}")
    return stats, warnings


def probe_check(network: nn.Module, label_dir: Path) -> None:
    """Refuse goal probes (graspal.networks.probes) whose head camera is not the one the trials recorded.

    Their model of the camera comes from the network's options, not from the data; where it is another
    robot's, every probe samples the wrong place. A run labelled before graspal recorded cameras is not checked.
    """
    probes = getattr(network, "probes", None)
    if probes is None:
        return
    for head_angle, camera in artifacts.read_cameras(label_dir):
        why = camera_mismatch(probes, head_angle, camera)
        if why is not None:
            raise InputError(f"network.probes: the head camera recorded in {artifacts.CAMERAS.at(label_dir)} is "
                             f"not the probes' model: {why}; set network.probes.pivot, mount and vfov_deg to the "
                             "robot's, or network.probes.enabled=false")
