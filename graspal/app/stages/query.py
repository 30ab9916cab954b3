"""query: one active-learning episode (000 §IV-D) — the chosen motivator picks x*, its label is revealed,
the network is updated, and the novel-object test accuracy is recorded after every query: on the sealed test
objects' pre-grasp frames, or the validation objects' (``query.test_set=val``) when choosing a recipe."""

from __future__ import annotations

import dataclasses
from contextlib import ExitStack
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from graspal.app import schema

from graspal.app.stage import Stage, StageContext
from graspal.core import artifacts, atomic
from graspal.core.artifacts import CurveRow
from graspal.core.errors import require
from graspal.core.progress import Bar, progress, show
from graspal.core.samples import Samples
from graspal.core.trial import NOVEL_SPLITS
from graspal.query.config import QueryConfig

CURVE_LOGGED = ("accuracy", "labelled", "selection_s", "robot_s", "update_s")  # curve.csv columns the loggers get


def is_live(cfg: DictConfig, settings: QueryConfig) -> bool:
    """Whether queries run on the robot: mode live, or auto with a live backend chosen."""
    live_backend = schema.chosen(cfg, "backend") and hasattr(schema.plugin_class(cfg.backend, "backend"), "execute")
    if settings.mode == "live":
        require(live_backend, "query.mode", settings.mode, "a live backend (+backend=pybullet or +backend=ros)")
    return settings.mode == "live" or (settings.mode == "auto" and live_backend)


def final_per_trial(network: Any, ctx: StageContext, loaded: dict[str, Samples]) -> dict[str, Any]:
    """The episode's last network scored per trial on every novel-object split the label stage wrote (Wong et al.
    2016 §III: each trial decided from the sum over its K pre-grasp frames, K = train.predictions_per_trial, as
    the train stage decides), with the normalised error against each split's majority class."""
    from graspal.training.evaluate import Scores
    from graspal.training.predict import predict_trials

    k = int(ctx.cfg.train.predictions_per_trial)
    scored: dict[str, Any] = {"predictions_per_trial": k}
    for split in NOVEL_SPLITS:
        if split in loaded or artifacts.SAMPLES[split].at(ctx.inputs["label"]).is_file():
            samples = loaded[split] if split in loaded else artifacts.read_samples(ctx.inputs["label"], split)
            trials = predict_trials(network, samples, k, ctx.settings.batch_size)
            scored[split] = dataclasses.asdict(Scores.of(trials.y, trials.predicted))
    return scored


class Query(Stage):
    """The query stage: pool-based (000 §IV-D) on recorded samples, or live on the robot."""

    name = "query"
    after = ("train",)
    sections = ("seed", "fabric", "backend", "controller", "network", "motivator", "query")
    inputs = ("label",)
    optional_inputs = ("train",)  # the train stage beside it: its asymptote is the curve's (000 §V), in the report
    Config = QueryConfig

    def check(self, cfg: DictConfig, settings: QueryConfig) -> None:
        if settings.mode == "live":  # a live episode needs a live backend (the class is imported to see)
            is_live(cfg, settings)

    def sections_for(self, cfg: DictConfig, settings: QueryConfig) -> tuple[str, ...]:
        """A pool-based episode never touches the robot: its results depend on neither backend nor controller."""
        robot = ("backend", "controller")
        return self.sections if is_live(cfg, settings) else tuple(k for k in self.sections if k not in robot)

    def run(self, ctx: StageContext) -> dict[str, Any]:
        import torch  # torch, Lightning, matplotlib: loaded when the stage runs, not for --help

        from graspal.app.loggers import log_row
        from graspal.query.loop import run_episode
        from graspal.query.sources import LiveSource
        from graspal.app.report.figures import episode_curve
        from graspal.training.inputs import probe_check

        settings: QueryConfig = ctx.settings
        train, test = (artifacts.read_samples(ctx.inputs["label"], split) for split in ("train", settings.test_set))
        seed = int(ctx.cfg.seed)
        network = ctx.plugin("network", seed=seed).to(ctx.fabric.device)
        for samples, split in ((train, "train"), (test, settings.test_set)):
            samples.require_depth_size(network.input_size, f"query: {artifacts.SAMPLES[split].at(ctx.inputs['label'])}")
        probe_check(network, ctx.inputs["label"])
        motivator = ctx.plugin("motivator")
        live = is_live(ctx.cfg, settings)
        queries = settings.budget - settings.initial_size
        with ExitStack() as stack:
            bars: list[Bar] = []  # opened once the episode knows where it starts: past the queries a resume restored

            def on_start(done: int) -> None:
                bars.append(stack.enter_context(progress(total=queries, initial=done, unit="query",
                                                         desc=f"query ({ctx.option('motivator')})")))

            def on_row(row: CurveRow) -> None:
                bar = bars[0]
                if row.query > 0:
                    bar.update(1)
                show(bar, acc=row.accuracy, s_per_query=row.selection_s + row.robot_s + row.update_s)
                log_row(ctx.fabric, {f"query/{k}": float(getattr(row, k)) for k in CURVE_LOGGED}, step=row.query)

            source = None
            if live:
                backend = ctx.plugin("backend")
                backend.start(0)
                stack.callback(backend.stop)
                source = stack.enter_context(LiveSource(backend, ctx.plugin("controller"), seed, settings.subset_size,
                                                        artifacts.QUERY_TRIALS.at(ctx.out), OmegaConf.to_yaml(ctx.cfg)))
            curve = run_episode(network, motivator, train, test, settings, seed, ctx.out,
                                device=ctx.fabric.device, on_row=on_row, on_start=on_start, source=source)
        last = curve[-1]

        def mean(seconds: str) -> float:
            values = [getattr(r, seconds) for r in curve[1:]]
            return sum(values) / len(values) if values else 0.0

        summary = {
            "motivator": ctx.option("motivator"),
            "motivator_target": ctx.cfg.motivator._target_,
            "seed": seed,
            "budget": settings.budget,
            "queries": len(curve) - 1,
            "initial_accuracy": curve[0].accuracy,
            "final_accuracy": last.accuracy,
            "mean_computation_s": mean("selection_s"),  # 000's CT: the motivator's scoring and choice
            "mean_robot_s": mean("robot_s"),  # drawing U_s, U_e and answering x* (live: scene, rendering, trial)
            "mean_update_s": mean("update_s"),  # the network's update after each query
            "torch_threads": torch.get_num_threads(),
            "device": str(ctx.fabric.device),
            "mode": "live" if live else "pool",
            "test_set": settings.test_set,
        }
        summary["final_network_per_trial"] = final_per_trial(network, ctx, {settings.test_set: test})
        artifacts.write_query_summary(ctx.out, summary)
        atomic.write_bytes(ctx.out / "curve.png", episode_curve(np.array([r.accuracy for r in curve]), summary["motivator"]))
        final = summary["final_network_per_trial"][settings.test_set]
        return {**{k: summary[k] for k in ("queries", "initial_accuracy", "final_accuracy", "mean_computation_s",
                                           "mean_update_s")},
                "final_accuracy_per_trial": final["accuracy"], "final_normalised_error_per_trial": final["normalised_error"]}
