"""collect: run N trials on a live backend, one MCAP shard per worker; or adopt recorded shards.

Trial ``i`` has its own seed (from the run's seed and ``i``) and split, so the same seed gives the
same trials whatever the number of workers; worker ``k`` runs the ids ``i ≡ k (mod K)``. A rerun
on the same directory keeps every finished trial and runs only the missing ones.
"""

from __future__ import annotations

import json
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

from graspal import schema
from graspal.backends.base import LiveBackend, RecordedBackend
from graspal.config import CollectConfig
from graspal.errors import ConfigError, require
from graspal.orchestrator import StageContext
from graspal.progress import progress
from graspal.recording import ShardWriter, scan
from graspal.trial import trial_seed

log = logging.getLogger(__name__)
SOURCES = "sources.json"  # the shards later stages read, whether recorded here or adopted
OBJECTS = "objects.json"  # target object -> "graspable" or why not, where the backend knows (object_notes)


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


class Collect:
    """The collect stage."""

    name = "collect"
    sections = ("seed", "backend", "controller", "collect")
    inputs = ()
    needs_backend = True
    Config = CollectConfig

    def run(self, ctx: StageContext) -> dict[str, Any]:
        backend = ctx.plugin("backend")
        if isinstance(backend, RecordedBackend):
            files = [str(f) for f in backend.trial_files()]
            (ctx.out / SOURCES).write_text(json.dumps(files, indent=1))
            return {"shards": len(files), "recorded": True}
        if not isinstance(backend, LiveBackend):
            raise ConfigError(f"backend._target_={ctx.cfg.backend._target_!r}: neither a live nor a recorded backend")
        notes = getattr(backend, "object_notes", None)  # optional: the designer's expectation per object
        if notes is not None:
            (ctx.out / OBJECTS).write_text(json.dumps(notes(), indent=1, sort_keys=True))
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
        shards = [str(p.shard) for p in plans]
        (ctx.out / SOURCES).write_text(json.dumps(shards, indent=1))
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


def sources(collect_dir: Path) -> list[Path]:
    """The shards a collect stage recorded or adopted."""
    path = collect_dir / SOURCES
    if not path.exists():
        raise ConfigError(f"{path}: missing; {collect_dir} is not a finished collect stage")
    return [Path(p) for p in json.loads(path.read_text())]
