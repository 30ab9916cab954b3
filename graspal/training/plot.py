"""Held-out training-object accuracy (validation) against epochs, one line per network (001 Fig. 9)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from graspal import atomic


def plot_val_accuracy(curves: Mapping[str, Sequence[Mapping[str, float]]], path: Path) -> Path:
    """Write a PNG of val_accuracy per epoch for each named history (rows as in ``epochs.csv``)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for name, rows in curves.items():
        ax.plot([r["epoch"] for r in rows], [r["val_accuracy"] for r in rows], label=name)
    ax.set_xlabel("epoch")
    ax.set_ylabel("held-out training-object accuracy (per sample)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    with atomic.replacing(path) as tmp, tmp.open("wb") as f:
        fig.savefig(f, format="png", dpi=100, metadata={"Software": None})
    plt.close(fig)
    return Path(path)
