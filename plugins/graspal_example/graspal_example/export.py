"""The `export` stage: a run's labelled trials as one CSV, for tools outside graspal.

One row per trial of the label stage's samples (or per frame): its id, split (train: the training
objects; test: the novel objects), target object, goal g = (x_L, y_L, z_L, x_R, y_R, z_R, F_ref), head
angle s and label γ (000 eq. 1). Runs after graspal's own stages when chosen:
``graspal stages=[export] from_run=<a run with a label stage>``.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from typing import Any

import numpy as np

from graspal.app.stage import Stage, StageContext
from graspal.core.artifacts import read_samples
from graspal.core.errors import require
from graspal.core.options import option

GOAL = ("x_left", "y_left", "z_left", "x_right", "y_right", "z_right", "force")
COLUMNS = ("split", "trial", "time_s", "target", *GOAL, "head", "gamma")


@dataclass
class ExportConfig:
    """export: the labelled trials as CSV."""

    per: str = option("trial", "one row per \"trial\" (its first kept frame's goal and head angle) or per \"frame\"")

    def __post_init__(self) -> None:
        require(self.per in ("trial", "frame"), "per", self.per, "trial or frame")


class Export(Stage):
    """Writes export/trials.csv from the label stage's samples."""

    name = "export"
    after = ("report",)
    inputs = ("label",)
    sections = ("export",)
    default = False  # runs when chosen: stages=[…,export]
    Config = ExportConfig

    def run(self, ctx: StageContext) -> dict[str, Any]:
        settings: ExportConfig = ctx.settings
        rows = 0
        with (ctx.out / "trials.csv").open("w", newline="") as f:
            writer = csv.writer(f, lineterminator="\n")
            writer.writerow(COLUMNS)
            for split in ("train", "test"):
                samples = read_samples(ctx.inputs["label"], split)
                keep = np.arange(len(samples)) if settings.per == "frame" else np.unique(samples.trial, return_index=True)[1]
                for i in keep:
                    writer.writerow([split, int(samples.trial[i]), float(samples.t[i]), str(samples.target[i]),
                                     *(float(v) for v in samples.g[i]), float(samples.s[i, 0]), int(samples.y[i])])
                rows += len(keep)
        return {"rows": rows, "per": settings.per}
