"""collect: run N trials on a live backend, one MCAP shard per worker; or adopt recorded shards.

Trial ``i`` has its own seed (from the run's seed and ``i``) and split, so the same seed gives the
same trials whatever the number of workers; worker ``k`` runs the ids ``i ≡ k (mod K)``. A rerun
on the same directory keeps every finished trial and runs only the missing ones.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from graspal import artifacts, schema
from graspal.backends.base import LiveBackend, RecordedBackend
from graspal.options import option
from graspal.progress import progress
from graspal.recording import ShardWriter, scan
from graspal.errors import ConfigError, require
from graspal.stage import Stage, StageContext
from graspal.trial import trial_seed

log = logging.getLogger(__name__)


@dataclass
class CollectConfig:
    """collect: run trials on the backend and record them to MCAP (Wong et al. 2016 §II-C, Takahashi et al. 2018 §IV-C)."""

    trials: int = option(60, "N trials in all (training scenes and novel-object scenes)")
    test_fraction: float = option(
        0.25, "share of the N trials set on novel test objects (Takahashi et al. 2018: 127 of 512)")
    workers: int = option(
        1, "K parallel workers, one backend client and one MCAP shard each; 0: one per core (at most the backend's)")

    def __post_init__(self) -> None:
        require(self.trials > 0, "trials", self.trials, "a positive number of trials")
        require(0.0 <= self.test_fraction < 1.0, "test_fraction", self.test_fraction, "a fraction in [0, 1)")
        require(self.workers >= 0, "workers", self.workers, "a number of workers, or 0 for one per core")


def trial_split(trial_id: int, test_fraction: float) -> str:
    """Novel-object test trials spread evenly among the ids: ``test`` when ⌊(i+1)f⌋ > ⌊if⌋."""
    f = test_fraction
    return "test" if int((trial_id + 1) * f) > int(trial_id * f) else "train"


@dataclass(frozen=True)
class WorkerPlan:
    """What one worker does: its ids, its shard, and the config to rebuild its plugins from."""

    worker: int
    trial_ids: tuple[int, ...]
    shard: Path
    cfg: dict[str, Any]


def run_worker(plan: WorkerPlan, done: Any) -> int:
    """Run a worker's missing trials into its shard; put each finished trial's outcome on ``done``."""
    cfg: DictConfig = OmegaConf.create(plan.cfg)
    backend: LiveBackend = schema.build(cfg.backend, "backend")
    controller = schema.build(cfg.controller, "controller")
    settings: CollectConfig = schema.to_schema(CollectConfig, cfg.collect, "collect")
    ran = 0
    with ShardWriter(plan.shard, OmegaConf.to_yaml(cfg), {"worker": str(plan.worker)}, resume=True) as shard:
        finished = set(shard.trial_ids)
        todo = [i for i in plan.trial_ids if i not in finished]
        if not todo:
            return 0
        backend.start(plan.worker)
        try:
            for trial_id in todo:
                seed = trial_seed(int(cfg.seed), trial_id)
                backend.new_scene(seed, trial_split(trial_id, settings.test_fraction))
                goal = backend.sample_goal(np.random.default_rng(seed))
                trial = backend.execute(goal, controller, trial_id)
                shard.write(trial)
                ran += 1
                done.put(trial.outcome.value)
        finally:
            backend.stop()
    return ran


class Collect(Stage):
    """The collect stage."""

    name = "collect"
    sections = ("seed", "backend", "controller", "collect")
    needs_backend = True
    Config = CollectConfig

    def run(self, ctx: StageContext) -> dict[str, Any]:
        backend = ctx.plugin("backend")
        if isinstance(backend, RecordedBackend):
            files = backend.trial_files()
            artifacts.write_sources(ctx.out, files)
            return {"shards": len(files), "recorded": True}
        if not isinstance(backend, LiveBackend):
            raise ConfigError(f"backend._target_={ctx.cfg.backend._target_!r}: neither a live nor a recorded backend")
        notes = getattr(backend, "object_notes", None)  # optional: the designer's expectation per object
        if notes is not None:
            artifacts.write_objects(ctx.out, notes())
        return self._collect(ctx, ctx.settings, backend.max_workers)

    def _collect(self, ctx: StageContext, settings: CollectConfig, max_workers: int) -> dict[str, Any]:
        require(settings.workers <= max_workers, "collect.workers", settings.workers,
                       f"at most {max_workers} for backend {ctx.cfg.backend._target_}")
        k = settings.workers or min(os.cpu_count() or 1, max_workers, settings.trials)
        cfg = OmegaConf.to_container(ctx.cfg, resolve=True)
        plans = [
            WorkerPlan(w, tuple(range(w, settings.trials, k)), ctx.out / f"shard-{w}.mcap", cfg)  # type: ignore[arg-type]
            for w in range(k)
        ]
        already = sum(len(set(scan(p.shard).trial_ids) & set(p.trial_ids)) for p in plans if p.shard.exists())
        outcomes: Counter[str] = Counter()
        start = time.perf_counter()
        with progress(total=settings.trials, initial=already, desc="collect", unit="trial") as bar:
            if k == 1:
                run_worker(plans[0], _Tally(bar, outcomes))
            else:
                with mp.get_context("spawn").Manager() as manager:
                    queue = manager.Queue()
                    with mp.get_context("spawn").Pool(k) as pool:
                        pending = pool.map_async(_run_worker_star, [(p, queue) for p in plans])
                        while not pending.ready() or not queue.empty():
                            while not queue.empty():
                                outcomes[queue.get()] += 1
                                bar.update(1)
                            pending.wait(0.2)
                        pending.get()  # re-raise a worker's error here
        seconds = time.perf_counter() - start
        artifacts.write_sources(ctx.out, [p.shard for p in plans])
        ran = sum(outcomes.values())
        log.info("collect: %d trials, %d new in %.1f s, their outcomes %s", already + ran, ran, seconds, dict(outcomes))
        rate = round(ran / seconds, 3) if ran else 0.0
        return {"trials": already + ran, "new_trials": ran, **dict(sorted(outcomes.items())), "trials_per_s": rate}


class _Tally:
    """In-process stand-in for the workers' queue: counts the outcome and advances the bar."""

    def __init__(self, bar: Any, outcomes: Counter[str]) -> None:
        self.bar, self.outcomes = bar, outcomes

    def put(self, outcome: str) -> None:
        self.outcomes[outcome] += 1
        self.bar.update(1)


def _run_worker_star(args: tuple[WorkerPlan, Any]) -> int:
    return run_worker(*args)

