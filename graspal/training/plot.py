"""Held-out training-object accuracy (validation) against epochs, one line per network (001 Fig. 9)."""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from pathlib import Path

from graspal.core import atomic


def plot_val_accuracy(curves: Mapping[str, Sequence[Mapping[str, float]]], path: Path) -> Path:
    """Write a PNG of val_accuracy per epoch for each named history (rows as in ``epochs.csv``), whole: a full
    disk leaves the old file or none (one line naming the file), never a cut one."""
    from matplotlib.figure import Figure  # a bare Agg figure: no pyplot, no global backend or figure state

    fig = Figure(figsize=(6, 4))
    ax = fig.subplots()
    for name, rows in curves.items():
        ax.plot([r["epoch"] for r in rows], [r["val_accuracy"] for r in rows], label=name)
    ax.set_xlabel("epoch")
    ax.set_ylabel("held-out training-object accuracy (per sample)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    png = io.BytesIO()
    fig.savefig(png, format="png", dpi=100, metadata={"Software": None})
    return atomic.write_bytes(path, png.getvalue())
