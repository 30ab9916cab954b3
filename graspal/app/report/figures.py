"""Report figures as PNG bytes: 000 Figs. 6–8 (mean learning curves) and ALBL's arms (001 Fig. 9 the report draws
as the train stage does: graspal.training.plot).

Figures are drawn on a bare Agg ``Figure`` (no pyplot, so no global backend or figure state) under
matplotlib's default style, and saved without the ``Software`` tag: the same data give the same bytes.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np
from matplotlib import style
from matplotlib.figure import Figure

from graspal.evaluation.curves import mean_filter
from graspal.evaluation.sweep import SettingResult
from graspal.training.plot import png

FILTER_STEPS = 5  # 000 Figs. 6–8: a mean filter over five steps


def learning_curves(
    result: SettingResult, labels: Mapping[str, str], colours: Mapping[str, str], asymptote: float | None,
    measured_on: str = "novel objects",
) -> bytes:
    """Mean test accuracy per motivator over one setting's x-axis, 5-step mean filter (000 Figs. 6–8)."""
    setting = result.setting
    with style.context("default"):
        fig = Figure(figsize=(7.0, 4.2))
        ax = fig.subplots()
        for name, (x, y) in result.curves.items():
            ax.plot(x, mean_filter(y, FILTER_STEPS), color=colours[name], label=labels[name], linewidth=1.4)
        if asymptote is not None:
            ax.axhline(asymptote, color="0.4", linestyle="--", linewidth=1.0, label="whole training set")
        if setting.t is not None:
            ax.axvline(result.horizon, color="0.2", linestyle=":", linewidth=1.0, label="ALC horizon")
        ax.set_xlabel(setting.axis)
        ax.set_ylabel(f"test accuracy ({measured_on})")
        ax.set_title(f"{setting.name}: mean over episodes, mean filter over {FILTER_STEPS} steps")
        ax.grid(True, linewidth=0.4, alpha=0.5)
        ax.legend(loc="best", fontsize="small")
        fig.tight_layout()
        return png(fig)


def episode_curve(accuracy: np.ndarray, title: str) -> bytes:
    """One episode's test accuracy after each query (query 0: the network trained on the initial L)."""
    with style.context("default"):
        fig = Figure(figsize=(6.0, 3.6))
        ax = fig.subplots()
        ax.plot(np.arange(len(accuracy)), accuracy, linewidth=1.2)
        ax.set_xlabel("number of queries")
        ax.set_ylabel("test accuracy (novel objects)")
        ax.set_title(title)
        ax.grid(True, linewidth=0.4, alpha=0.5)
        fig.tight_layout()
        return png(fig)


def arm_shares(shares: Mapping[str, np.ndarray], title: str) -> bytes:
    """ALBL's share of episodes whose query q was chosen by each arm, stacked over q, mean filter over 5 steps."""
    with style.context("default"):
        fig = Figure(figsize=(7.0, 3.6))
        ax = fig.subplots()
        q = np.arange(1, len(next(iter(shares.values()))) + 1)
        ax.stackplot(q, *(mean_filter(s, FILTER_STEPS) for s in shares.values()), labels=list(shares))
        ax.set_xlabel("query")
        ax.set_ylabel("share of episodes")
        ax.set_ylim(0.0, 1.0)
        ax.set_title(f"{title}: arm of each query, mean filter over {FILTER_STEPS} steps")
        ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize="small")
        fig.tight_layout()
        return png(fig)
