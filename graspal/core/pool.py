"""Samples x = (z, g, s) with labels γ as tensors on one device, indexed by row, and lazy views of them."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import torch

from graspal.core.samples import Samples
from graspal.core.trial import GOAL_SIZE


def _tensor(array: np.ndarray, dtype: np.dtype, name: str, shape: tuple[int | None, ...],
            device: torch.device | str) -> torch.Tensor:
    if array.ndim != len(shape) or any(want is not None and got != want for got, want in zip(array.shape, shape)):
        raise ValueError(f"samples.{name}: expected shape {shape} (None: any), got {array.shape}")
    return torch.as_tensor(np.ascontiguousarray(array, dtype=dtype)).to(device)


@dataclass
class Candidates:
    """A set of samples x = (z, g, s), indexed lazily into a pool so a large U is never copied."""

    z: torch.Tensor  # (N, H, W) depth of the whole pool (or of one live scene, N = 1)
    g: torch.Tensor  # (N, 7) goals
    s: torch.Tensor  # (N, 1) head angles
    index: torch.Tensor  # (n,) long: which pool rows are the candidates
    z_index: torch.Tensor | None = None  # (n,) rows of z per candidate when z is shared (live: all 0)

    def __len__(self) -> int:
        return int(self.index.numel())

    def batch(self, rows: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(z, g, s) of candidates ``rows`` (positions in ``index``)."""
        idx = self.index[rows]
        zi = idx if self.z_index is None else self.z_index[rows]
        return self.z[zi], self.g[idx], self.s[idx]

    def batches(self, size: int) -> Iterator[tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]]:
        """(rows, z, g, s) of ``size`` candidates at a time, in order: the M_F = ⌈n / B⌉ forwards of 000 §III-B."""
        for start in range(0, len(self), size):
            rows = torch.arange(start, min(start + size, len(self)), device=self.index.device)
            yield (rows, *self.batch(rows))


@dataclass
class Pool:
    """N samples as tensors; ``pool[rows]`` is a batch (z, g, s, y), ``candidates(rows)`` a lazy view."""

    z: torch.Tensor  # (N, H, W) float32 depth, m, NaN missing
    g: torch.Tensor  # (N, 7) float32 goals
    s: torch.Tensor  # (N, 1) float32 head angle
    y: torch.Tensor  # (N,) int64 γ

    @classmethod
    def of(cls, samples: Samples, device: torch.device | str = "cpu") -> "Pool":
        """Checked tensors of ``samples`` on ``device`` (no copy on the CPU when dtypes already match)."""
        n = len(samples)
        if n and not bool(np.isin(samples.y, (0, 1)).all()):
            raise ValueError(f"samples.y: expected labels γ ∈ {{0, 1}}, got values {sorted(set(samples.y.tolist()))}")
        return cls(
            z=_tensor(samples.z, np.float32, "z", (n, None, None), device),
            g=_tensor(samples.g, np.float32, "g", (n, GOAL_SIZE), device),
            s=_tensor(samples.s, np.float32, "s", (n, 1), device),
            y=_tensor(samples.y, np.int64, "y", (n,), device),
        )

    def __len__(self) -> int:
        return int(self.y.shape[0])

    def __getitem__(self, rows: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        return self.z[rows], self.g[rows], self.s[rows], self.y[rows]

    def candidates(self, rows: np.ndarray) -> Candidates:
        """The rows ``rows`` as Candidates (indexed lazily, nothing copied)."""
        return Candidates(self.z, self.g, self.s, torch.as_tensor(rows, dtype=torch.long, device=self.y.device))

    def append(self, z: torch.Tensor, g: torch.Tensor, s: torch.Tensor, y: int) -> int:
        """Add one labelled sample (a live query's answer); return its row."""
        device = self.y.device
        self.z = torch.cat([self.z, z.reshape(1, *self.z.shape[1:]).to(device, torch.float32)])
        self.g = torch.cat([self.g, g.reshape(1, -1).to(device, torch.float32)])
        self.s = torch.cat([self.s, s.reshape(1, 1).to(device, torch.float32)])
        self.y = torch.cat([self.y, torch.tensor([y], dtype=torch.long, device=device)])
        return len(self) - 1
