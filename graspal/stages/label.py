"""label: re-derive every trial's γ from its φ, φ̇ traces with the controller's ε1, ε2 (000 eq. 1),
then build the dataset: training-object samples and novel-object test samples kept apart."""

from __future__ import annotations

import json
from itertools import chain
from typing import Any

import numpy as np

from graspal.config import LabelConfig
from graspal.control.relabel import relabel
from graspal.errors import InputError
from graspal.labelling import build_dataset
from graspal.orchestrator import StageContext
from graspal.recording import read_trials
from graspal.stages.collect import OBJECTS, sources

TRAIN, TEST, BALANCE = "train.npz", "test.npz", "balance.json"


class Label:
    """The label stage."""

    name = "label"
    sections = ("seed", "controller", "label")
    inputs = ("collect",)
    needs_backend = False
    Config = LabelConfig

    def run(self, ctx: StageContext) -> dict[str, Any]:
        settings: LabelConfig = ctx.settings
        controller = ctx.plugin("controller")
        eps1, eps2, settle_s = controller.eps1, controller.eps2, controller.settle_s
        trials = chain.from_iterable(read_trials(f) for f in sources(ctx.inputs["collect"]))
        dataset = build_dataset(
            trials,
            {"train": settings.train_frames, "test": settings.test_frames},
            np.random.default_rng([int(ctx.cfg.seed), 1]),
            outcome=lambda trial: relabel(trial, eps1, eps2, settle_s),
        )
        for split, file in (("train", TRAIN), ("test", TEST)):
            if split not in dataset.samples or len(dataset.samples[split]) == 0:
                raise InputError(f"label: no labelled {split} trials in {ctx.inputs['collect']}; collect more trials")
            dataset.samples[split].save(ctx.out / file)
        notes = ctx.inputs["collect"] / OBJECTS
        if notes.is_file():  # the designer's expectation per target, for the novel-object table
            (ctx.out / OBJECTS).write_text(notes.read_text())
        balance = dataset.balance()
        (ctx.out / BALANCE).write_text(json.dumps(balance, indent=2, sort_keys=True))
        train, test = dataset.samples["train"], dataset.samples["test"]
        return {
            "train_samples": len(train),
            "test_samples": len(test),
            "train_positive_rate": round(float(train.y.mean()), 4),
            "test_positive_rate": round(float(test.y.mean()), 4),
            "excluded_trials": len(dataset.excluded),
        }
