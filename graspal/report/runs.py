"""Read recorded runs (Hydra job dirs) for the report: query curves (000) and training records (001)."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from omegaconf import OmegaConf

from graspal.evaluation.curves import SECONDS, LearningCurve
from graspal.query.curve import COLUMNS
from graspal.training.evaluate import CSV_COLUMNS
from graspal.training.fit import METRICS_COLUMNS

CURVE = "query/curve.csv"
SUMMARY = "query/summary.json"
METRICS = "train/metrics.csv"
NOVEL = "train/novel_objects.csv"
TRAIN_SUMMARY = "train/summary.json"
TRAIN_SCORES = ("heldout_training_objects", "novel_objects_per_sample", "novel_objects_per_trial")  # its blocks
CURVE_COLUMNS = COLUMNS  # as the query stage writes them (graspal.query.curve)
ARM = "arm"  # curve.csv's note of ALBL (graspal.motivators.albl): the arm that chose each query's x*
NOVEL_COLUMNS = CSV_COLUMNS  # as the train stage writes them (graspal.training.evaluate)
TOTAL = "Total"  # the train stage's last row; the report adds its own totals


class RunError(ValueError):
    """A run file is missing, malformed or out of range; the message names the file."""


@dataclass(frozen=True)
class Job:
    """What a Hydra job dir says about itself (``.hydra/config.yaml``, ``.hydra/hydra.yaml``)."""

    path: Path
    motivator: str | None  # hydra.runtime.choices.motivator (else the _target_'s class name), with the
    # job's own motivator.* overrides, e.g. "ee lookahead=head", so that a sweep over an option compares them
    network: str | None  # hydra.runtime.choices.network, else the _target_'s class name, with the job's own
    # train.* overrides, e.g. "conv3 trials=300", so that a sweep over the training set's size compares them
    seed: int | None


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class QueryRun:
    """One episode of 000: a motivator's learning curve."""

    job: Job
    curve: LearningCurve
    asymptote: float | None  # query/summary.json "asymptote": accuracy with the whole training set
    arms: tuple[str, ...] | None = None  # the arm of each query 1..Q (curve.csv's arm column), if it has one


@dataclass(frozen=True)
class NovelObject:
    """One row of 001 Table I: correct predictions per controller outcome on one novel object."""

    name: str
    converged_correct: int
    converged_attempts: int
    quiescent_correct: int
    quiescent_attempts: int
    expected: str = ""  # "graspable" or why not, as the backend stated it; "" unknown


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class TrainRun:
    """One training of 001: held-out training-object accuracy per epoch and, if recorded, novel-object results."""

    job: Job
    epoch: np.ndarray  # (E,) int
    val_accuracy: np.ndarray  # (E,) float: accuracy on the held-out training-object trials, per sample
    novel_objects: tuple[NovelObject, ...] | None
    scores: dict[str, tuple[float, float]] | None = None  # train/summary.json: block -> (accuracy, majority's)
    warnings: tuple[str, ...] = ()  # train/summary.json "warnings": e.g. a network that learned nothing


@dataclass(frozen=True)
class Problem:
    """A run the report could not use, and why."""

    path: Path
    status: str  # "missing", "failed" or "partial"
    reason: str


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class Sweep:
    """Everything the report reads from a set of job dirs."""

    query: tuple[QueryRun, ...]  # complete episodes only
    train: tuple[TrainRun, ...]
    problems: tuple[Problem, ...]
    budget: int | None  # Q of the longest curve: the sweep's number of queries


def _natural(path: Path) -> tuple[tuple[int, int | str], ...]:
    return tuple((0, int(p)) if p.isdigit() else (1, p) for p in path.parts)


def expand_multirun(path: Path) -> list[Path]:
    """Job dirs under ``path``: itself if it holds ``.hydra/``, else every such directory below it.

    Sorted naturally (``2`` before ``10``); a job dir's own subdirectories are not searched.
    """
    path = Path(path)
    if (path / ".hydra").is_dir():
        return [path]
    if not path.is_dir():
        return []
    jobs = [job for sub in path.iterdir() if sub.is_dir() and not sub.name.startswith(".")
            for job in expand_multirun(sub)]
    return sorted(jobs, key=lambda p: _natural(p.relative_to(path)))


def _choice(config: Any, choices: Any, group: str) -> str | None:
    chosen = OmegaConf.select(choices, group, default=None) if choices is not None else None
    if isinstance(chosen, str):
        return chosen
    target = OmegaConf.select(config, f"{group}._target_", default=None)
    return target.rsplit(".", 1)[-1] if isinstance(target, str) else None


def _option_overrides(config: Any, runtime: Any, group: str) -> list[str]:
    """The job's command-line overrides of ``group``'s options as ``key=value`` (the value it ran with) or
    ``~key`` (deleted), sorted by key, one per key: what tells the jobs of a sweep over an option apart."""
    task = OmegaConf.select(runtime, "hydra.overrides.task", default=None) if runtime is not None else None
    prefix, deleted, keys = f"{group}.", set(), set()
    for override in task or []:
        text = str(override)
        bare = text.lstrip("+~")
        if bare.startswith(prefix):
            key = bare[len(prefix):].split("=", 1)[0]
            keys.add(key)
            if text.startswith("~"):
                deleted.add(key)
            else:
                deleted.discard(key)

    def shown(key: str) -> str:
        value = OmegaConf.select(config, prefix + key, default=None)
        value = OmegaConf.to_container(value) if OmegaConf.is_config(value) else value
        return f"{key}={value if isinstance(value, str) else json.dumps(value)}".replace("|", "/")  # "|": tables

    return [f"~{key}" if key in deleted else shown(key) for key in sorted(keys)]


def read_job(path: Path) -> Job:
    """Motivator, network and seed of a Hydra job dir."""
    config_path = path / ".hydra" / "config.yaml"
    hydra_path = path / ".hydra" / "hydra.yaml"
    if not config_path.is_file():
        raise RunError(f"{config_path}: missing; expected a Hydra job dir")
    try:
        config = OmegaConf.load(config_path)
        runtime = OmegaConf.load(hydra_path) if hydra_path.is_file() else None
        choices = OmegaConf.select(runtime, "hydra.runtime.choices") if runtime is not None else None
        motivator, network = _choice(config, choices, "motivator"), _choice(config, choices, "network")
        if motivator is not None:
            motivator = " ".join([motivator, *_option_overrides(config, runtime, "motivator")])
        if network is not None:  # a sweep over a training option (train.trials=150,300) compares its values
            network = " ".join([network, *_option_overrides(config, runtime, "train")])
        seed = OmegaConf.select(config, "seed", default=None)
    except Exception as err:  # yaml and omegaconf raise many types; any of them means unreadable
        raise RunError(f"{path / '.hydra'}: unreadable config ({err})") from None
    if seed is not None and not isinstance(seed, int):
        raise RunError(f"{config_path}: seed={seed!r}: expected an integer")
    return Job(path, motivator, network, seed)


def _rows(path: Path, columns: tuple[str, ...]) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in columns if c not in (reader.fieldnames or [])]
        if missing:
            raise RunError(f"{path}: missing column(s) {', '.join(missing)}; expected {','.join(columns)}")
        return list(reader)


def _number(path: Path, row: int, column: str, text: str, blank: float | None = None) -> float:
    if text.strip() == "" and blank is not None:
        return blank
    try:
        value = float(text)
    except ValueError:
        raise RunError(f"{path}: row {row}, column {column}={text!r}: expected a number") from None
    if not math.isfinite(value):
        raise RunError(f"{path}: row {row}, column {column}={text!r}: expected a finite number")
    return value


def _count(path: Path, row: int, column: str, text: str) -> int:
    value = _number(path, row, column, text)
    if value != int(value) or value < 0:
        raise RunError(f"{path}: row {row}, column {column}={text!r}: expected a count >= 0")
    return int(value)


def read_curve(path: Path) -> LearningCurve:
    """``query/curve.csv``: rows for queries 0..Q (times of query 0 may be blank)."""
    rows = _rows(path, CURVE_COLUMNS)
    if not rows:
        raise RunError(f"{path}: no rows; expected query 0 at least")
    values = {c: [] for c in ("accuracy", *SECONDS)}
    for i, row in enumerate(rows, start=1):
        if _number(path, i, "query", row["query"]) != i - 1:
            raise RunError(f"{path}: row {i}, query={row['query']!r}: expected {i - 1} (queries 0, 1, 2, ...)")
        for c in values:
            values[c].append(_number(path, i, c, row[c], blank=0.0 if i == 1 and c != "accuracy" else None))
    try:
        return LearningCurve(**{c: np.array(v) for c, v in values.items()})
    except ValueError as err:
        raise RunError(f"{path}: {err}") from None


def read_arms(path: Path) -> tuple[str, ...] | None:
    """The ``arm`` column of ``query/curve.csv`` for queries 1..Q; None for a curve without one."""
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or ARM not in rows[0]:
        return None
    arms = tuple(row[ARM] for row in rows[1:])
    if not all(arms):
        raise RunError(f"{path}: column {ARM} is empty for query {arms.index('') + 1}; expected an arm per query")
    return arms


def read_asymptote(path: Path) -> float | None:
    """Optional ``asymptote`` of ``query/summary.json`` (000 §V: accuracy with the whole training set)."""
    if not path.is_file():
        return None
    try:
        value = json.loads(path.read_text()).get("asymptote")
    except (ValueError, AttributeError) as err:
        raise RunError(f"{path}: expected a JSON object ({err})") from None
    if value is None:
        return None
    if not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
        raise RunError(f"{path}: asymptote={value!r}: expected an accuracy in [0, 1]")
    return float(value)


def read_metrics(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """``train/metrics.csv``: (epoch, val_accuracy)."""
    rows = _rows(path, METRICS_COLUMNS)
    if not rows:
        raise RunError(f"{path}: no rows; expected one per epoch")
    epoch = np.array([_count(path, i, "epoch", r["epoch"]) for i, r in enumerate(rows, start=1)])
    acc = np.array([_number(path, i, "val_accuracy", r["val_accuracy"]) for i, r in enumerate(rows, start=1)])
    if np.any(np.diff(epoch) <= 0):
        raise RunError(f"{path}: epoch must increase row by row")
    if acc.min() < 0.0 or acc.max() > 1.0:
        raise RunError(f"{path}: val_accuracy must lie in [0, 1]")
    return epoch, acc


def read_novel_objects(path: Path) -> tuple[NovelObject, ...]:
    """``train/novel_objects.csv``: 001 Table I's counts per target object."""
    out = []
    for i, r in enumerate(_rows(path, NOVEL_COLUMNS), start=1):
        counts = [_count(path, i, c, r[c]) for c in NOVEL_COLUMNS[1:5]]
        if counts[0] > counts[1] or counts[2] > counts[3]:
            raise RunError(f"{path}: row {i}: more correct predictions than attempts")
        if r["target"] != TOTAL:
            out.append(NovelObject(r["target"], *counts, r["expected"]))
    return tuple(out)


def read_train_summary(path: Path) -> tuple[dict[str, tuple[float, float]] | None, tuple[str, ...]]:
    """Optional ``train/summary.json``: (accuracy, majority-class accuracy) per block of TRAIN_SCORES, and
    the warnings; (None, ()) for a run without one or one written before those blocks existed."""
    if not path.is_file():
        return None, ()
    try:
        summary = json.loads(path.read_text())
        scores = {k: (float(summary[k]["accuracy"]), float(summary[k]["majority_accuracy"])) for k in TRAIN_SCORES}
    except KeyError:
        return None, ()
    except (ValueError, TypeError, AttributeError) as err:
        raise RunError(f"{path}: expected the train stage's summary ({err})") from None
    return scores, tuple(str(w) for w in summary.get("warnings", []))


def _load_train(job: Job) -> TrainRun:
    if job.network is None:
        raise RunError(f"{job.path / '.hydra'}: no network (hydra.runtime.choices.network or network._target_)")
    epoch, acc = read_metrics(job.path / METRICS)
    novel = read_novel_objects(job.path / NOVEL) if (job.path / NOVEL).is_file() else None
    return TrainRun(job, epoch, acc, novel, *read_train_summary(job.path / TRAIN_SUMMARY))


def _load_query(job: Job) -> QueryRun:
    if job.motivator is None:
        raise RunError(f"{job.path / '.hydra'}: no motivator (hydra.runtime.choices.motivator or motivator._target_)")
    return QueryRun(job, read_curve(job.path / CURVE), read_asymptote(job.path / SUMMARY), read_arms(job.path / CURVE))


def load_sweep(run_dirs: Sequence[Path]) -> Sweep:
    """Read every job dir; what cannot be used becomes a :class:`Problem` instead of an error.

    *missing*: a job lacks ``query/curve.csv``, ``train/metrics.csv`` or ``train/novel_objects.csv``
    that a job beside it (same parent: the same multirun sweep) has, or lacks the curve or the
    metrics while its ``query/`` or ``train/`` directory exists (the stage started, never finished).
    *partial*: a curve with fewer queries than the longest; left out of every comparison.
    *failed*: a file that cannot be read, with the reason.
    """
    dirs = [Path(d) for d in run_dirs]
    had = {(d.parent, name) for d in dirs for name in (CURVE, METRICS, NOVEL) if (d / name).is_file()}
    problems: list[Problem] = []
    query: list[QueryRun] = []
    train: list[TrainRun] = []
    for d in dirs:
        try:
            job = read_job(d)
        except RunError as err:
            problems.append(Problem(d, "failed", str(err)))
            continue
        for name in (CURVE, METRICS, NOVEL):
            expected = (d.parent, name) in had or (name != NOVEL and (d / name).parent.is_dir())
            if expected and not (d / name).is_file():
                problems.append(Problem(d, "missing", f"no {name}"))
        for name, load, into in ((CURVE, _load_query, query), (METRICS, _load_train, train)):
            if (d / name).is_file():
                try:
                    into.append(load(job))
                except RunError as err:
                    problems.append(Problem(d, "failed", str(err)))
    budget = max((r.curve.queries for r in query), default=None)
    complete = [r for r in query if r.curve.queries == budget]
    problems += [
        Problem(r.job.path, "partial", f"{CURVE} has {r.curve.queries} of the sweep's {budget} queries")
        for r in query
        if r.curve.queries != budget
    ]
    order = {d: i for i, d in enumerate(dirs)}
    problems.sort(key=lambda p: order[p.path])
    return Sweep(tuple(complete), tuple(train), tuple(problems), budget)
