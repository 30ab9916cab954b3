"""collect: run N trials on a live backend, one MCAP shard per worker; or adopt recorded shards.

Trial ``i`` has its own seed (from the run's seed and ``i``) and split, so the same seed gives the
same trials whatever the number of workers; worker ``k`` runs the ids ``i ≡ k (mod K)``. A rerun
on the same directory keeps every finished trial and runs only the missing ones, and counts the
trials on disk. Beside the shards goes a Foxglove layout whose φ plot names the controllers of the
program that ran (``foxglove_layout.json``). Workers end with the collect process: on Linux each asks the kernel to kill it when
its parent dies (``PR_SET_PDEATHSIG``), and an interrupted parent terminates its pool.
"""

from __future__ import annotations

import ctypes
import logging
import multiprocessing as mp
import os
import signal
import sys
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from omegaconf import DictConfig, OmegaConf

from graspal.app import schema

from graspal.app.stage import Stage, StageContext
from graspal.backends.base import LiveBackend, RecordedBackend
from graspal.core import artifacts
from graspal.core.errors import ConfigError, require
from graspal.core.options import option
from graspal.core.progress import progress
from graspal.core.trial import NOVEL_SPLITS, trial_seed

log = logging.getLogger(__name__)


MAX_TRIALS = 10**7  # about four robot-years at 000's 12 s a trial: more is a typo, not an experiment


@dataclass
class CollectConfig:
    """collect: run trials on the backend and record them to MCAP (Wong et al. 2016 §II-C, Takahashi et al. 2018 §IV-C)."""

    trials: int = option(60, "N trials in all (training scenes and novel-object scenes)")
    novel_fraction: float = option(
        0.25, "share of the N trials set on novel objects (Takahashi et al. 2018: 127 of 512), taken in turn by "
        "novel_splits")
    novel_splits: list[str] = option(
        list(NOVEL_SPLITS), 'the novel splits the novel trials rotate among: "val" (validation objects), "test" '
        '(sealed test objects), "near" (near twins of training objects)')
    workers: int = option(
        1, "K parallel workers, one backend client and one MCAP shard each; 0: one per core (at most the backend's)")

    def __post_init__(self) -> None:
        require(0 < self.trials <= MAX_TRIALS, "trials", self.trials, f"a positive number of trials, at most {MAX_TRIALS:,}")
        require(0.0 <= self.novel_fraction < 1.0, "novel_fraction", self.novel_fraction, "a fraction in [0, 1)")
        require(bool(self.novel_splits) and set(self.novel_splits) <= set(NOVEL_SPLITS)
                and len(set(self.novel_splits)) == len(self.novel_splits), "novel_splits", self.novel_splits,
                f"distinct names among {', '.join(NOVEL_SPLITS)}")
        require(self.workers >= 0, "workers", self.workers, "a number of workers, or 0 for one per core")


def trial_split(trial_id: int, novel_fraction: float, novel_splits: Sequence[str] = NOVEL_SPLITS) -> str:
    """Novel-object trials spread evenly among the ids, trial i novel when ⌊(i+1)f⌋ > ⌊if⌋; the n-th novel
    trial (n = ⌊if⌋) goes to ``novel_splits[n mod len]``, so each novel split gets an equal share."""
    f = novel_fraction
    novel = int(trial_id * f)
    return novel_splits[novel % len(novel_splits)] if int((trial_id + 1) * f) > novel else "train"


@dataclass(frozen=True)
class WorkerPlan:
    """What one worker does: its ids, its shard, and the config to rebuild its plugins from."""

    worker: int
    trial_ids: tuple[int, ...]
    shard: Path
    cfg: dict[str, Any]


def run_worker(plan: WorkerPlan, done: Any) -> int:
    """Run a worker's missing trials into its shard; put each finished trial's outcome on ``done``."""
    from graspal.recording import PLANNED, ShardWriter  # MCAP and protobuf: loaded when trials are recorded

    cfg: DictConfig = OmegaConf.create(plan.cfg)
    backend: LiveBackend = schema.build(cfg.backend, "backend")
    controller = schema.build(cfg.controller, "controller")
    settings: CollectConfig = schema.to_schema(CollectConfig, cfg.collect, "collect")
    ran = 0
    extras = {"worker": str(plan.worker), PLANNED: str(len(plan.trial_ids))}
    with ShardWriter(plan.shard, OmegaConf.to_yaml(cfg), extras, resume=True) as shard:
        finished = set(shard.trial_ids)
        todo = [i for i in plan.trial_ids if i not in finished]
        if not todo:
            return 0
        backend.start(plan.worker)
        try:
            for trial_id in todo:
                seed = trial_seed(int(cfg.seed), trial_id)
                backend.new_scene(seed, trial_split(trial_id, settings.novel_fraction, settings.novel_splits))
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
        from graspal.recording import write_layout  # MCAP and protobuf: loaded when trials are recorded

        require(settings.workers <= max_workers, "collect.workers", settings.workers,
                       f"at most {max_workers} for backend {ctx.cfg.backend._target_}")
        k = settings.workers or min(os.cpu_count() or 1, max_workers, settings.trials)
        cfg = OmegaConf.to_container(ctx.cfg, resolve=True)
        plans = [
            WorkerPlan(w, tuple(range(w, settings.trials, k)), ctx.out / f"shard-{w}.mcap", cfg)  # type: ignore[arg-type]
            for w in range(k)
        ]
        already = on_disk(plans)
        outcomes: Counter[str] = Counter()
        start = time.perf_counter()
        with progress(total=settings.trials, initial=already, desc="collect", unit="trial") as bar:
            tally = _Tally(bar, outcomes)
            if k == 1:
                run_worker(plans[0], tally)
            else:
                run_pool(plans, tally)
        seconds = time.perf_counter() - start
        trials = on_disk(plans)
        if trials != settings.trials:
            raise artifacts.ArtifactError(f"collect: the shards in {ctx.out} hold {trials} of the {settings.trials}"
                                          " trials: were they deleted while it ran? Rerun to collect the rest")
        artifacts.write_sources(ctx.out, [p.shard for p in plans])
        write_layout(ctx.out, ctx.plugin("controller").names)
        ran = trials - already
        log.info("collect: %d trials, %d new in %.1f s, their outcomes %s", trials, ran, seconds, dict(outcomes))
        rate = round(ran / seconds, 3) if ran else 0.0
        return {"trials": trials, "new_trials": ran, **dict(sorted(outcomes.items())), "trials_per_s": rate}


def on_disk(plans: list[WorkerPlan]) -> int:
    """How many of the planned trials the shards hold finished (what a rerun keeps)."""
    from graspal.recording import scan

    return sum(len(set(scan(p.shard).trial_ids) & set(p.trial_ids)) for p in plans if p.shard.exists())


def run_pool(plans: list[WorkerPlan], tally: "_Tally") -> None:
    """One spawned worker process per plan; each finished trial's outcome reaches ``tally`` as it ends.

    Leaving this function in any way (a worker's error, SIGINT or SIGTERM in the parent) terminates the
    workers; a parent killed outright takes them with it (:func:`_start_worker`).
    """
    context = mp.get_context("spawn")
    queue = context.SimpleQueue()  # put() writes to the pipe at once: nothing is in flight once a worker returns
    with context.Pool(len(plans), initializer=_start_worker, initargs=(os.getpid(), queue)) as pool:
        pending = pool.map_async(_run_worker_queued, plans)
        while not pending.ready() or not queue.empty():
            while not queue.empty():
                tally.put(queue.get())
            pending.wait(0.2)
        pending.get()  # re-raise a worker's error here


PR_SET_PDEATHSIG = 1  # linux/prctl.h
_queue: Any = None  # a worker's end of the outcomes queue, set by _start_worker


def _start_worker(parent: int, queue: Any) -> None:
    """A worker's initializer: die with ``parent``, leave SIGINT (a terminal's Ctrl-C) to it, keep the queue."""
    global _queue
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != parent:  # the parent died before the request was made
        os._exit(1)
    _queue = queue


def _run_worker_queued(plan: WorkerPlan) -> int:
    return run_worker(plan, _queue)


class _Tally:
    """Counts each finished trial's outcome and advances the bar (a worker's queue when in process)."""

    def __init__(self, bar: Any, outcomes: Counter[str]) -> None:
        self.bar, self.outcomes = bar, outcomes

    def put(self, outcome: str) -> None:
        self.outcomes[outcome] += 1
        self.bar.update(1)


