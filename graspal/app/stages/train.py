"""train: fit the chosen network to the whole labelled training set (001 §II-D, Lightning), then test it.

The epoch is chosen on the validation objects (split ``val``: novel objects of their own family), the
set every choice rests on; no figure below is of the set that chose it. Each accuracy stands beside its
base rate (the fraction γ = 1 and the accuracy of always predicting the majority class):

- held-out training-object accuracy: per sample, on the training trials held out, at the epoch the
  validation objects chose (001 Fig. 9);
- validation-object accuracy per sample and per trial (``validation_objects_*``): for choosing;
- sealed test-object accuracy per sample (``novel_objects_per_sample``: every pre-grasp frame alone;
  000 §V calls it the asymptote of the learning curves, kept as ``asymptote``, which the report reads)
  and per trial (``novel_objects_per_trial``: 001 Table I, the K pre-grasp frames' summed predictions);
- the near twins' accuracy per trial (``near_objects_per_trial``), where the collection has them.

Where a network predicts one class for everything or is no better than the base rate (normalised error
≥ 0.9), ``warnings`` in summary.json and in the headline say so, as do input-scaling problems.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from omegaconf import DictConfig

import numpy as np

from graspal.app.stage import Stage, StageContext
from graspal.app.trainer_numbers import check_trainer_numbers
from graspal.core import artifacts
from graspal.core.errors import InputError, require
from graspal.core.samples import Samples
from graspal.core.trial import NOVEL_SPLITS
from graspal.training.config import TrainConfig


class Train(Stage):
    """The train stage."""

    name = "train"
    after = ("label",)
    sections = ("seed", "fabric", "network", "train", "trainer", "callbacks")
    inputs = ("label",)
    Config = TrainConfig

    def check(self, cfg: DictConfig, settings: TrainConfig) -> None:
        check_trainer_numbers(cfg.get("trainer"))

    def check_libraries(self, cfg: DictConfig, settings: TrainConfig) -> None:
        from graspal.app.trainer_groups import build_callbacks, check_trainer  # Lightning: loaded last in the plan

        check_trainer(cfg.get("trainer"))
        build_callbacks(cfg.get("callbacks"))

    def fingerprinted(self, sections: dict[str, Any]) -> dict[str, Any]:
        """Trainer arguments at Lightning's defaults left out (graspal.app.trainer_groups.fingerprinted)."""
        from graspal.app.trainer_groups import fingerprinted

        return {**sections, "trainer": fingerprinted(sections["trainer"])} if sections.get("trainer") else sections

    def run(self, ctx: StageContext) -> dict[str, Any]:
        # torch and Lightning: loaded when the stage runs, not for --help
        from graspal.app.trainer_groups import build_callbacks, trainer_factory
        from graspal.training.checkpoint import load_weights
        from graspal.training.data import first_trials, split_by_trial, subsample_frames
        from graspal.training.evaluate import Scores, learned_nothing, write_object_tables
        from graspal.training.fit import fit
        from graspal.training.inputs import input_check, probe_check
        from graspal.training.predict import predict_trials, probabilities

        settings: TrainConfig = ctx.settings
        seed = int(ctx.cfg.seed)
        label = ctx.inputs["label"]
        labelled = first_trials(artifacts.read_samples(label, "train"), settings.trials)
        novel = {split: artifacts.read_samples(label, split) for split in NOVEL_SPLITS
                 if split != "near" or artifacts.SAMPLES[split].at(label).is_file()}
        k = settings.predictions_per_trial
        for split, samples in novel.items():
            fewest = int(np.bincount(np.unique(samples.trial, return_inverse=True)[1]).min())
            require(fewest >= k, "train.predictions_per_trial", k,
                    f"at most the {fewest} pre-grasp frames each trial of {artifacts.SAMPLES[split].at(label)} "
                    f"holds (the backend's pregrasp_frames)")
        trials = int(np.unique(labelled.trial).size)  # train.trials, where set, is at least 2 (TrainConfig)
        if trials < 2:  # train.val_fraction holds some out, and at least one must stay to train on
            raise InputError(f"{artifacts.SAMPLES['train'].at(label)}: {trials} training-object trial(s); expected at"
                             " least 2: train.val_fraction holds some out and the rest train")
        train, heldout = split_by_trial(labelled, settings.val_fraction, seed)
        network = ctx.plugin("network", seed=seed)
        probe_check(network, label)
        inputs, warnings = input_check(network, train)
        result = fit(network, train, novel["val"], settings, ctx.out, seed, trainer=trainer_factory(ctx.cfg.trainer),
                     loggers=ctx.fabric.loggers, callbacks=build_callbacks(ctx.cfg.get("callbacks"), ctx.out))
        load_weights(network, result.best_checkpoint)
        expected = artifacts.read_objects(label)

        def scores(samples: Samples) -> Scores:
            return Scores.of(samples.y, probabilities(network, samples, settings.eval_batch_size).argmax(1).numpy())

        def per_trial(split: str) -> Scores:
            trials = predict_trials(network, novel[split], k, settings.eval_batch_size)
            return write_object_tables(trials, ctx.out, expected, split)

        scored = {
            "heldout_training_objects": scores(subsample_frames(heldout, settings.subsample)),
            "validation_objects_per_sample": scores(novel["val"]),
            "validation_objects_per_trial": per_trial("val"),
            "novel_objects_per_sample": scores(novel["test"]),
            "novel_objects_per_trial": per_trial("test"),
            **({"near_objects_per_trial": per_trial("near")} if "near" in novel else {}),
        }
        names = {key: name + (f" (K = {k})" if key.endswith("_per_trial") else "")
                 for key, name in artifacts.SCORE_NAMES.items()}
        warnings = [w for key, s in scored.items() if (w := learned_nothing(names[key], s))] + warnings
        heldout, sample, trial = (scored[key] for key in artifacts.TRAIN_SCORES)
        validation = scored["validation_objects_per_trial"]
        summary = {
            "network": ctx.option("network") + ("+probes" if getattr(network, "probes", None) is not None else ""),
            "network_target": ctx.cfg.network._target_,
            **result.summary(),
            **{key: dataclasses.asdict(s) for key, s in scored.items()},
            "predictions_per_trial": settings.predictions_per_trial,
            "asymptote": sample.accuracy,  # 000 §V, the report's: novel-object accuracy per sample
            "inputs": inputs,
            "warnings": warnings,
        }
        artifacts.write_train_summary(ctx.out, summary)
        return {
            "heldout_training_object_accuracy": heldout.accuracy,
            "heldout_majority_accuracy": heldout.majority_accuracy,
            "novel_object_accuracy_per_sample": sample.accuracy,
            "novel_majority_accuracy_per_sample": sample.majority_accuracy,
            "novel_object_accuracy_per_trial": trial.accuracy,
            "novel_majority_accuracy_per_trial": trial.majority_accuracy,
            "novel_gamma1_fraction_per_trial": trial.base_rate,
            "novel_normalised_error_per_trial": trial.normalised_error,
            "validation_object_accuracy_per_trial": validation.accuracy,
            "validation_normalised_error_per_trial": validation.normalised_error,
            **({"near_object_accuracy_per_trial": scored["near_objects_per_trial"].accuracy} if "near" in novel else {}),
            "warnings": warnings,
        }
