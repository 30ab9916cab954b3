"""train: fit the chosen network to the whole labelled training set (001 §II-D, Lightning), then test it.

Three accuracies, each beside its base rate (the fraction γ = 1 and the accuracy of always predicting
the majority class):

- held-out training-object accuracy: per sample, on the training trials held out for validation, at
  the best epoch (001 Fig. 9's validation accuracy);
- novel-object accuracy per sample: every test frame alone; 000 §V calls it the asymptote of the
  learning curves (kept as ``asymptote`` in summary.json, which the report reads);
- novel-object accuracy per trial: 001 Table I, K summed predictions per trial (001 §III).

Where a network predicts one class for everything or is no better than the base rate (normalised error
≥ 0.9), ``warnings`` in summary.json and in the headline say so, as do input-scaling problems.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from omegaconf import DictConfig

from graspal import artifacts
from graspal.samples import Samples
from graspal.stage import Stage, StageContext
from graspal.training.config import TrainConfig


class Train(Stage):
    """The train stage."""

    name = "train"
    after = ("label",)
    sections = ("seed", "fabric", "network", "train", "trainer", "callbacks")
    inputs = ("label",)
    Config = TrainConfig

    def check(self, cfg: DictConfig, settings: TrainConfig) -> None:
        from graspal.trainer_groups import build_callbacks, check_trainer  # Lightning: loaded when a run is planned

        check_trainer(cfg.get("trainer"))
        build_callbacks(cfg.get("callbacks"))

    def run(self, ctx: StageContext) -> dict[str, Any]:
        # torch and Lightning: loaded when the stage runs, not for --help
        from graspal.trainer_groups import build_callbacks, trainer_factory
        from graspal.training.checkpoint import load_weights
        from graspal.training.data import first_trials, split_by_trial, subsample_frames
        from graspal.training.evaluate import Scores, learned_nothing, write_novel_objects
        from graspal.training.fit import fit
        from graspal.training.inputs import input_check, probe_check
        from graspal.training.predict import predict_trials, probabilities

        settings: TrainConfig = ctx.settings
        seed = int(ctx.cfg.seed)
        labelled = first_trials(artifacts.read_samples(ctx.inputs["label"], "train"), settings.trials)
        test = artifacts.read_samples(ctx.inputs["label"], "test")
        train, val = split_by_trial(labelled, settings.val_fraction, seed)
        network = ctx.plugin("network", seed=seed)
        probe_check(network, ctx.inputs["label"])
        inputs, warnings = input_check(network, train)
        result = fit(network, train, val, settings, ctx.out, seed, trainer=trainer_factory(ctx.cfg.trainer),
                     loggers=ctx.fabric.loggers, callbacks=build_callbacks(ctx.cfg.get("callbacks")))
        load_weights(network, result.best_checkpoint)

        def scores(samples: Samples) -> Scores:
            return Scores.of(samples.y, probabilities(network, samples, settings.eval_batch_size).argmax(1).numpy())

        scored = {
            "heldout_training_objects": scores(subsample_frames(val, settings.subsample)),  # those fit validated on
            "novel_objects_per_sample": scores(test),
            "novel_objects_per_trial": write_novel_objects(
                predict_trials(network, test, settings.predictions_per_trial, settings.eval_batch_size), ctx.out,
                artifacts.read_objects(ctx.inputs["label"])),
        }
        names = {"heldout_training_objects": "held-out training objects, per sample",
                 "novel_objects_per_sample": "novel objects, per sample",
                 "novel_objects_per_trial": f"novel objects, per trial (K = {settings.predictions_per_trial})"}
        warnings = [w for key, s in scored.items() if (w := learned_nothing(names[key], s))] + warnings
        heldout, sample, trial = scored.values()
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
            "warnings": warnings,
        }
