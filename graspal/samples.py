"""Labelled samples (x, γ) with x = (z, g, s): the dataset the label stage builds (000 §IV-C)."""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from graspal import atomic


@dataclass
class Samples:
    """N samples, each a frame of one trial; every frame inherits its trial's label γ."""

    z: np.ndarray  # (N, H, W) float32 depth, metres, NaN where missing
    g: np.ndarray  # (N, 7) float32 goals
    s: np.ndarray  # (N, 1) float32 head angle, rad
    y: np.ndarray  # (N,) int64 label γ ∈ {0, 1}
    trial: np.ndarray  # (N,) int64 id of the trial the frame came from
    target: np.ndarray  # (N,) str name of the trial's target object
    t: np.ndarray  # (N,) float32 frame time within its trial, s

    def __len__(self) -> int:
        return int(self.y.shape[0])

    def subset(self, rows: np.ndarray) -> "Samples":
        return Samples(**{f.name: getattr(self, f.name)[rows] for f in fields(self)})

    def save(self, path: Path) -> None:
        """Write as an uncompressed .npz (no pickled objects), atomically."""
        with atomic.replacing(path) as tmp, tmp.open("wb") as out:
            np.savez(out, **{f.name: getattr(self, f.name) for f in fields(self)})

    @classmethod
    def load(cls, path: Path) -> "Samples":
        with np.load(path, allow_pickle=False) as data:
            missing = [f.name for f in fields(cls) if f.name not in data]
            if missing:
                raise ValueError(f"{path}: not a graspal samples file (missing arrays {', '.join(missing)})")
            return cls(**{f.name: data[f.name] for f in fields(cls)})
