"""Labelled samples (x, γ) with x = (z, g, s): the dataset the label stage builds (000 §IV-C)."""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from graspal.core import atomic
from graspal.core.errors import InputError

# Each array's dtype kinds (numpy's: f float, i/u integer, U text) and the dtype graspal writes it as.
KINDS = {"z": ("f", "float32"), "g": ("f", "float32"), "s": ("f", "float32"), "y": ("iu", "int64"),
         "trial": ("iu", "int64"), "target": ("U", "str"), "t": ("f", "float32")}
FINITE = ("g", "s", "t")  # every value finite; z: finite or NaN (missing), and not missing everywhere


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
        """The samples in ``path``, each array's dtype and values checked (ValueError naming the file and array)."""
        with np.load(path, allow_pickle=False) as data:
            missing = [f.name for f in fields(cls) if f.name not in data]
            if missing:
                raise ValueError(f"{path}: not a graspal samples file (missing arrays {', '.join(missing)})")
            samples = cls(**{f.name: data[f.name] for f in fields(cls)})
        why = samples.problem()
        if why is not None:
            raise ValueError(f"{path}: {why}")
        return samples

    def problem(self) -> str | None:
        """What is wrong with the arrays' dtypes or values (None: nothing); a NaN goal reaching the goal probes
        crashes torch (grid_sample), any other gives NaN weights."""
        for name, (kinds, dtype) in KINDS.items():
            array = getattr(self, name)
            if array.dtype.kind not in kinds:
                return f"array {name} of dtype {array.dtype} (graspal writes {dtype})"
        for name in FINITE:
            bad = ~np.isfinite(getattr(self, name))
            if bad.any():
                return f"array {name} holds {int(bad.sum())} non-finite value(s), the first in row {_row(bad)}"
        infinite = np.isinf(self.z)
        if infinite.any():
            return f"array z holds {int(infinite.sum())} infinite depth(s), the first in row {_row(infinite)}"
        if self.z.size and np.isnan(self.z).all():
            return "array z holds no depth at all (every value NaN, missing)"
        return None

    def require_depth_size(self, size: tuple[int, int], what: str) -> None:
        """Refuse depth images z of another (H, W) than ``size``, the network's, naming ``what`` they are."""
        got = tuple(self.z.shape[1:])
        if got != tuple(size):
            shown = "×".join(map(str, got)) or "no"
            raise InputError(f"{what}: depth images of {shown} px, but the network takes {size[0]}×{size[1]}"
                             " (network.input_height×network.input_width)")


def _row(bad: np.ndarray) -> int:
    """The first row (sample) where the mask ``bad`` is set."""
    return int(np.argwhere(np.atleast_1d(bad))[0][0])
