"""001 Fig. 9 as PNG: held-out training-object accuracy (validation) against epochs, one line per network. The
train stage draws it for its one network, the report for the mean of each network's runs.

Figures are drawn on a bare Agg ``Figure`` (no pyplot, so no global backend or figure state) under matplotlib's
default style, and saved without the ``Software`` tag: the same data give the same bytes.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from graspal.core import atomic

if TYPE_CHECKING:
    from matplotlib.figure import Figure

TITLE = "validation on held-out training-object trials"


def png(fig: Figure) -> bytes:
    """``fig`` as PNG bytes, the same for the same figure (no ``Software`` tag)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, metadata={"Software": None})
    return buf.getvalue()


def validation_accuracy(series: Mapping[str, tuple[Sequence[float], Sequence[float]]], title: str = TITLE) -> bytes:
    """Validation accuracy per epoch, one line per named (epochs, accuracies) series (001 Fig. 9)."""
    from matplotlib import style  # loaded when a figure is drawn, not by `graspal --help`
    from matplotlib.figure import Figure

    with style.context("default"):
        fig = Figure(figsize=(7.0, 4.2))
        ax = fig.subplots()
        for name, (epoch, acc) in series.items():
            ax.plot(epoch, acc, label=name, linewidth=1.4)
        ax.set_xlabel("epoch")
        ax.set_ylabel("held-out training-object accuracy (per sample)")
        ax.set_title(title)
        ax.grid(True, linewidth=0.4, alpha=0.5)
        ax.legend(loc="best", fontsize="small")
        fig.tight_layout()
        return png(fig)


def plot_val_accuracy(curves: Mapping[str, Sequence[Mapping[str, float]]], path: Path) -> Path:
    """Write the figure of each named history (rows as in ``epochs.csv``) to ``path``, whole: a full disk leaves
    the old file or none (one line naming the file), never a cut one."""
    series = {name: ([r["epoch"] for r in rows], [r["val_accuracy"] for r in rows]) for name, rows in curves.items()}
    return atomic.write_bytes(path, validation_accuracy(series))
