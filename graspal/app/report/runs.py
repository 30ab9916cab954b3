"""Read recorded runs for the report: query curves (000) and training records (001).

Every fact comes from the stage that made it, through graspal.core.artifacts: the curve and the motivator
from the query stage, the asymptote from the train stage the query was run beside (its manifest
input), the networks' records from the train stage. What the command line chose and overrode is in
each stage's record in the manifest (graspal.app.rundir).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from graspal.app.rundir import RunDir, StageRecord
from graspal.core import artifacts
from graspal.core.artifacts import CURVE, CURVE_SECONDS, METRICS, NOVEL_OBJECTS, OBJECT_TABLES, ArtifactError, ObjectRow
from graspal.core.errors import InputError
from graspal.core.order import natural
from graspal.evaluation.curves import LearningCurve

ARM = "arm"  # curve.csv's note of ALBL (graspal.motivators.albl): the arm that chose each query's x*


@dataclass(frozen=True)
class Job:
    """What a run says about the stage the report reads of it."""

    path: Path
    motivator: str | None  # the motivator option (else its class's name), with the job's own motivator.*
    # overrides, e.g. "ee lookahead=head", so that a sweep over an option compares them
    network: str | None  # the network option (else its class's name), with the job's own train.* overrides,
    # e.g. "conv3 trials=300", so that a sweep over the training set's size compares them
    seed: int
    task_name: str = ""  # the run's task_name and tags, as its manifest records them
    tags: tuple[str, ...] = ()
    torch_threads: int = 0  # the stage's torch thread count, as its manifest records it (0: not recorded)
    torch_kernels: str = ""  # the CPU kernels torch dispatched to, as its manifest records them ("": not recorded)
    cpu: str = ""  # the CPU model and its SIMD flags, as its manifest records them ("": not recorded)


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class QueryRun:
    """One episode of 000: a motivator's learning curve."""

    job: Job
    curve: LearningCurve
    asymptote: float | None  # the asymptote of the train stage the episode ran beside (000 §V), if any
    arms: tuple[str, ...] | None = None  # the arm of each query 1..Q (curve.csv's arm column), if it has one
    test_set: str = "test"  # the split the curve is measured on (query/summary.json)


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class TrainRun:
    """One training of 001: held-out training-object accuracy per epoch and, if recorded, novel-object results."""

    job: Job
    epoch: np.ndarray  # (E,) int
    val_accuracy: np.ndarray  # (E,) float: accuracy on the held-out training-object trials, per sample
    novel_objects: tuple[ObjectRow, ...] | None  # the sealed test objects' Table I
    scores: dict[str, tuple[float, float]] | None = None  # train/summary.json: block -> (accuracy, majority's)
    warnings: tuple[str, ...] = ()  # train/summary.json "warnings": e.g. a network that learned nothing
    near_objects: tuple[ObjectRow, ...] | None = None  # the near twins' Table I, where the run collected them


@dataclass(frozen=True)
class Problem:
    """A run the report could not use, and why."""

    path: Path
    status: str  # "missing", "failed", "partial", "running" (a process works in it) or "stopped" (killed)
    reason: str


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class Sweep:
    """Everything the report reads from a set of job dirs."""

    query: tuple[QueryRun, ...]  # complete episodes only
    train: tuple[TrainRun, ...]
    problems: tuple[Problem, ...]
    budget: int | None  # Q of the longest curve: the sweep's number of queries


def expand_multirun(path: Path) -> list[Path]:
    """Job dirs under ``path``: itself if it holds ``.hydra/`` or a manifest, else every such directory below it.

    Sorted naturally (``2`` before ``10``); a job dir's own subdirectories are not searched, nor are links
    followed (a link to a folder above would count its jobs again, or loop).
    """
    path = Path(path)
    if (path / ".hydra").is_dir() or RunDir(path).exists():
        return [path]
    if not path.is_dir():
        return []
    jobs = [job for sub in path.iterdir() if sub.is_dir() and not sub.is_symlink() and not sub.name.startswith(".")
            for job in expand_multirun(sub)]
    return sorted(jobs, key=lambda p: [natural(part) for part in p.relative_to(path).parts])


def _option_overrides(record: StageRecord, group: str) -> list[str]:
    """The run's command-line overrides of ``group``'s options as ``key=value`` (the value it ran with) or
    ``~key`` (deleted), sorted by key, one per key: what tells the jobs of a sweep over an option apart."""
    prefix, deleted, keys = f"{group}.", set(), set()
    for text in record.overrides:
        bare = text.lstrip("+~")
        if bare.startswith(prefix):
            key = bare[len(prefix):].split("=", 1)[0]
            keys.add(key)
            if text.startswith("~"):
                deleted.add(key)
            else:
                deleted.discard(key)

    def shown(key: str) -> str:
        value: object = record.config.get(group)
        for part in key.split("."):
            value = value.get(part) if isinstance(value, dict) else None
        return f"{key}={value if isinstance(value, str) else json.dumps(value)}".replace("|", "/")  # "|": tables

    return [f"~{key}" if key in deleted else shown(key) for key in sorted(keys)]


def _record(path: Path, stage: str) -> StageRecord:
    record = RunDir(path).done(stage)
    if record is None:
        raise ArtifactError(f"{path}: no finished {stage!r} stage in its manifest; expected a graspal run")
    return record


def _seed(path: Path, record: StageRecord) -> int:
    seed = record.config.get("seed")
    if not isinstance(seed, int) or isinstance(seed, bool):
        raise ArtifactError(f"{path}: the {record.config.get('seed')!r} seed of its manifest; expected an integer")
    return seed


def _job(path: Path, record: StageRecord, motivator: str | None, network: str | None, seed: int) -> Job:
    """A job with what its stage's manifest record says of the run and of the machine it ran on."""
    return Job(path, motivator, network, seed, record.task_name, tuple(record.tags), record.torch_threads,
               record.torch_kernels, record.cpu)


def _load_train(path: Path) -> TrainRun:
    record = _record(path, "train")
    summary = artifacts.read_train_summary(path / "train")
    network = " ".join([summary.network, *_option_overrides(record, "train")])
    epoch, acc = artifacts.read_metrics(path / "train")
    novel = artifacts.read_object_table(path / "train") if NOVEL_OBJECTS.of_run(path).is_file() else None
    near = artifacts.read_object_table(path / "train", "near") if OBJECT_TABLES["near"].of_run(path).is_file() else None
    job = _job(path, record, None, network, _seed(path, record))
    return TrainRun(job, epoch, acc, novel, summary.scores, summary.warnings, near)


def _load_query(path: Path) -> QueryRun:
    record = _record(path, "query")
    summary = artifacts.read_query_summary(path / "query")
    motivator = " ".join([summary.motivator, *_option_overrides(record, "motivator")])
    rows = artifacts.read_curve(path / "query")
    try:
        curve = LearningCurve(np.array([r.accuracy for r in rows]),
                              *(np.array([getattr(r, s) for r in rows]) for s in CURVE_SECONDS))
    except ValueError as err:
        raise ArtifactError(f"{CURVE.of_run(path)}: {err}") from None
    train = record.inputs.get("train")
    trained = artifacts.read_train_summary(Path(train)) if train else None
    asymptote = None if trained is None else (
        trained.validation_asymptote if summary.test_set == "val" else trained.asymptote)
    job = _job(path, record, motivator, None, summary.seed)
    return QueryRun(job, curve, asymptote, _arms(path, rows), summary.test_set)


def _arms(path: Path, rows: Sequence[artifacts.CurveRow]) -> tuple[str, ...] | None:
    """The ``arm`` note of queries 1..Q; None for a curve without one (a motivator other than ALBL)."""
    if not any(ARM in r.notes for r in rows):
        return None
    arms = tuple(r.notes.get(ARM, "") for r in rows[1:])
    if not all(arms):
        raise ArtifactError(f"{CURVE.of_run(path)}: column {ARM} is empty for query {arms.index('') + 1};"
                            " expected an arm per query")
    return arms


def load_sweep(run_dirs: Sequence[Path]) -> Sweep:
    """Read every job dir; what cannot be used becomes a :class:`Problem` instead of an error.

    *missing*: a job lacks ``query/curve.csv``, ``train/epochs.csv`` or ``train/novel_objects.csv``
    that a job beside it (same parent: the same multirun sweep) has, or lacks the curve or the
    metrics while its ``query/`` or ``train/`` directory exists (the stage started, never finished).
    *partial*: a curve with fewer queries than the longest; left out of every comparison.
    *failed*: a job whose manifest records why it failed, or a file that cannot be read, with the reason.
    *running*: a process holds the job's directory (its files are not read). *stopped*: a stage began and
    never ended, and no process holds the directory (killed): rerunning its command resumes it; that stage's
    files are not read.
    """
    dirs = [Path(d) for d in run_dirs]
    files = (CURVE, METRICS, NOVEL_OBJECTS)
    had = {(d.parent, a) for d in dirs for a in files if a.of_run(d).is_file()}
    problems: list[Problem] = []
    query: list[QueryRun] = []
    train: list[TrainRun] = []
    for d in dirs:
        holder = RunDir(d).holder()
        if holder is not None:
            problems.append(Problem(d, "running", f"process {holder} is working in it"))
            continue
        try:
            failures, stopped = RunDir(d).failures(), RunDir(d).unfinished()
        except InputError as err:
            failures, stopped = [str(err)], []
        if failures:  # a job that failed: its reason, not the files it lacks
            problems.append(Problem(d, "failed", "; ".join(failures)))
        elif stopped:
            problems.append(Problem(d, "stopped", f"stage {stopped[0]} began and did not end (killed or"
                                    " interrupted): rerun its command to resume it"))
            failures = stopped
        for a in files:
            expected = (d.parent, a) in had or (a is not NOVEL_OBJECTS and a.of_run(d).parent.is_dir())
            if expected and not failures and not a.of_run(d).is_file():
                problems.append(Problem(d, "missing", f"no {a.stage}/{a.name}"))
        for a, load, into in ((CURVE, _load_query, query), (METRICS, _load_train, train)):
            if a.of_run(d).is_file() and a.stage not in stopped:  # a stopped stage's files are cut short
                try:
                    into.append(load(d))
                except InputError as err:
                    problems.append(Problem(d, "failed", str(err)))
    budget = max((r.curve.queries for r in query), default=None)
    complete = [r for r in query if r.curve.queries == budget]
    problems += [
        Problem(r.job.path, "partial", f"{CURVE.stage}/{CURVE.name} has {r.curve.queries} of the sweep's {budget} queries")
        for r in query
        if r.curve.queries != budget
    ]
    order = {d: i for i, d in enumerate(dirs)}
    problems.sort(key=lambda p: order[p.path])
    return Sweep(tuple(complete), tuple(train), tuple(problems), budget)
