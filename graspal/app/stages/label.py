"""label: re-derive every trial's γ from its φ, φ̇ traces with the controller's ε1, ε2 (000 eq. 1),
then build the dataset, one file per split: training-object samples drawn from the whole trial, and for
each set of novel objects (validation, sealed test, near twins) every trial's pre-grasp frames."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from itertools import chain
from collections.abc import Iterable, Iterator
from typing import TYPE_CHECKING, Any

import numpy as np

from graspal.app.stage import Stage, StageContext
from graspal.control.relabel import relabel
from graspal.core import artifacts
from graspal.core.errors import InputError, require
from graspal.core.options import option
from graspal.core.trial import NOVEL_SPLITS, SPLIT_NAMES, Camera, Trial

if TYPE_CHECKING:
    from graspal.recording.labelling import Dataset


@dataclass
class LabelConfig:
    """label: re-derive γ from the traces (Takahashi et al. 2018 eq. 1, the controller's ε1, ε2) and build the dataset."""

    train_frames: int = option(
        20, "frames kept per training trial (Takahashi et al. 2018 §IV-C: 20); a novel-object trial keeps its "
        "pre-grasp frames (the backend's pregrasp_frames)")

    def __post_init__(self) -> None:
        require(self.train_frames > 0, "train_frames", self.train_frames, "a positive number of frames")


CAMERAS_NOTED = 8  # trials whose head camera the label stage records (cameras.json)


def noting_cameras(trials: Iterable[Trial], cameras: list[tuple[float, Camera]]) -> Iterator[Trial]:
    """``trials`` as they come, the first CAMERAS_NOTED trials' (head angle, camera) appended to ``cameras``."""
    for trial in trials:
        if len(cameras) < CAMERAS_NOTED and trial.frames:
            cameras.append((trial.frames[0].head_angle, trial.camera))
        yield trial


class Label(Stage):
    """The label stage."""

    name = "label"
    after = ("collect",)
    sections = ("seed", "controller", "label")
    inputs = ("collect",)
    Config = LabelConfig

    def run(self, ctx: StageContext) -> dict[str, Any]:
        from graspal.recording import read_trials  # MCAP's and Foxglove's modules: not for --help or a plan
        from graspal.recording.labelling import build_dataset

        settings: LabelConfig = ctx.settings
        controller = ctx.plugin("controller")
        eps1, eps2, settle_s = controller.eps1, controller.eps2, controller.settle_s
        cameras: list[tuple[float, Camera]] = []  # the head camera of the first trials, for the probes' check
        trials = chain.from_iterable(read_trials(f) for f in artifacts.read_sources(ctx.inputs["collect"]))
        dataset = build_dataset(
            noting_cameras(trials, cameras),
            {"train": settings.train_frames},
            np.random.default_rng([int(ctx.cfg.seed), 1]),
            outcome=lambda trial: relabel(trial, eps1, eps2, settle_s),
            pregrasp_splits=NOVEL_SPLITS,
        )
        if len(dataset.samples["train"]) == 0:  # the pool; the train stage asks for the novel sets it reads
            raise InputError(f"label: no labelled train trials ({SPLIT_NAMES['train']}) in {ctx.inputs['collect']}; "
                             f"collect more trials{_excluded_why(dataset, 'train')}")
        for split, samples in dataset.samples.items():
            if len(samples):
                artifacts.write_samples(ctx.out, split, samples)
        notes = artifacts.read_objects(ctx.inputs["collect"])
        if notes is not None:  # the designer's expectation per target, for the train stage's novel-object table
            artifacts.write_objects(ctx.out, notes)
        artifacts.write_balance(ctx.out, dataset.balance())
        artifacts.write_cameras(ctx.out, cameras)
        present = {split: s for split, s in dataset.samples.items() if len(s)}
        return {
            **{f"{split}_samples": len(s) for split, s in present.items()},
            **{f"{split}_positive_rate": round(float(s.y.mean()), 4) for split, s in present.items()},
            "excluded_trials": len(dataset.excluded),
        }


def _excluded_why(dataset: Dataset, split: str) -> str:
    """"; N were left out: <reasons>" for ``split``'s excluded trials, or ""."""
    reasons = Counter(e.reason for e in dataset.excluded if e.split == split)
    if not reasons:
        return ""
    return f"; {sum(reasons.values())} were left out: " + ", ".join(f"{n} × {r}" for r, n in reasons.items())
