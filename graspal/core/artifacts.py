"""Every file one stage hands to another, the report or a user: its place in the run, its writer and its reader.

A run directory (the stage directories of an earlier run are read through ``from_run`` alike)::

    manifest.json               graspal.app.rundir: what each stage finished, with its config and inputs
    collect/sources.json        SOURCES: the MCAP shards of the trials, recorded here or adopted, with their sizes and
                                SHA-256: named relative to the run where they lie inside it (a copied run reads its
                                own), else by absolute path
    collect/objects.json        OBJECTS: target object -> "graspable" or why not, where the backend says
    label/<split>.npz           SAMPLES: per split (graspal.core.trial.SPLITS): the training-object pool train.npz,
                                the novel objects' pre-grasp frames val.npz, test.npz (sealed), near.npz
    label/balance.json          BALANCE: γ = 1 and γ = 0 counts per split, of trials and of samples
    label/objects.json          OBJECTS: the label stage's copy of collect's, for the train stage
    train/summary.json          TRAIN_SUMMARY: accuracies beside their base rates, the asymptote (000 §V)
    train/epochs.csv            METRICS: validation-object accuracy per epoch, which chose the epoch (001 Fig. 9)
    train/novel_objects.csv     NOVEL_OBJECTS: 001 Table I's counts per sealed test object (OBJECT_TABLES["test"])
    train/val_objects.csv       OBJECT_TABLES: the same for the validation objects, and near_objects.csv for the
                                near twins
    query/curve.csv             CURVE: test accuracy and measured times after each query (000 §IV-D)
    query/summary.json          QUERY_SUMMARY: the episode's motivator, seed, mode and mean times
    query/trials.mcap           QUERY_TRIALS: the trials a live episode executed

Files only their writer reads back (train/*.ckpt, query/state.pt) and files only people read (figures,
Markdown) are their writers' own. A reader refuses a missing, damaged or foreign file (a CSV cut mid-row, a
shard changed since it was listed) with one :class:`ArtifactError` line naming the file and what was expected;
writers replace files atomically.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import logging
import math
import os
import zipfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from graspal.core import atomic
from graspal.core.errors import InputError
from graspal.core.samples import Samples
from graspal.core.trial import GOAL_SIZE, NOVEL_SPLITS, SPLIT_NAMES, SPLITS, Camera

log = logging.getLogger(__name__)


class ArtifactError(InputError):
    """A run file is missing, damaged or not what its stage writes; the message names the file."""


@dataclass(frozen=True)
class Artifact:
    """One file of a stage's directory."""

    stage: str  # the stage whose directory holds it
    name: str  # its name there
    what: str  # what it holds, for messages

    def at(self, stage_dir: Path) -> Path:
        """The file in ``stage_dir`` (this run's stage directory, or an earlier run's)."""
        return Path(stage_dir) / self.name

    def of_run(self, run: Path) -> Path:
        """The file in the run directory ``run``."""
        return Path(run) / self.stage / self.name

    def existing(self, stage_dir: Path) -> Path:
        """The file in ``stage_dir``, refused when it is not there."""
        path = self.at(stage_dir)
        if not path.is_file():
            raise ArtifactError(f"{path}: missing; expected {self.what}")
        return path


SOURCES = Artifact("collect", "sources.json", "the collect stage's list of MCAP shards")
OBJECTS = Artifact("collect", "objects.json", "a JSON object mapping target objects to expected outcomes")
SAMPLES = {split: Artifact("label", f"{split}.npz", f"the label stage's samples of the {SPLIT_NAMES[split]}")
           for split in SPLITS}
BALANCE = Artifact("label", "balance.json", "the label stage's γ counts per split")
CAMERAS = Artifact("label", "cameras.json",
                   "a JSON list of the head camera as trials recorded it: head_angle, width, height, K, robot_T_camera")
TRAIN_SUMMARY = Artifact("train", "summary.json", "the train stage's summary")
METRICS = Artifact("train", "epochs.csv", "the train stage's metrics, one row per epoch")
OBJECT_TABLES = {split: Artifact("train", "novel_objects.csv" if split == "test" else f"{split}_objects.csv",
                                 f"the train stage's counts per target of the {SPLIT_NAMES[split]} (001 Table I)")
                 for split in NOVEL_SPLITS}
NOVEL_OBJECTS = OBJECT_TABLES["test"]  # the table a report states: the sealed test objects
CURVE = Artifact("query", "curve.csv", "the query stage's learning curve, one row per query")
QUERY_SUMMARY = Artifact("query", "summary.json", "the query stage's summary")
QUERY_TRIALS = Artifact("query", "trials.mcap", "the trials a live episode executed")
ALL = (SOURCES, OBJECTS, *SAMPLES.values(), BALANCE, CAMERAS, TRAIN_SUMMARY, METRICS, *OBJECT_TABLES.values(), CURVE,
       QUERY_SUMMARY,
       QUERY_TRIALS)


# --- writing whole files ------------------------------------------------------------------------------------

def write_text(path: Path, text: str) -> Path:
    """Write ``text`` through a temporary file and a rename, so a killed writer leaves no half file."""
    return atomic.write_bytes(path, text.encode("utf-8"))


def write_json(path: Path, data: object) -> Path:
    return write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


def write_csv(path: Path, columns: Sequence[str], rows: Sequence[Mapping[str, object]]) -> Path:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(columns), lineterminator="\n", extrasaction="ignore")
    writer.writeheader()
    writer.writerows(rows)  # None as an empty field
    return write_text(path, buf.getvalue())


# --- checked reading ----------------------------------------------------------------------------------------

def _json(artifact: Artifact, stage_dir: Path) -> Any:
    path = artifact.existing(stage_dir)
    try:
        return json.loads(path.read_text())
    except (ValueError, UnicodeDecodeError) as err:
        raise ArtifactError(f"{path}: not JSON ({err}); expected {artifact.what}") from None


def _json_object(artifact: Artifact, stage_dir: Path) -> dict[str, Any]:
    data = _json(artifact, stage_dir)
    if not isinstance(data, dict):
        raise ArtifactError(f"{artifact.at(stage_dir)}: a JSON {type(data).__name__}; expected {artifact.what}")
    return data


def csv_rows(artifact: Artifact, stage_dir: Path, columns: Sequence[str]) -> list[dict[str, str]]:
    """The rows of a CSV file its writer ended with a line end, each with as many fields as the header."""
    path = artifact.existing(stage_dir)
    try:
        text = path.read_bytes().decode("utf-8")
        reader = csv.DictReader(io.StringIO(text, newline=""))
        missing = [c for c in columns if c not in (reader.fieldnames or [])]
        if missing:
            raise ArtifactError(f"{path}: missing column(s) {', '.join(missing)}; expected {','.join(columns)}")
        rows = list(reader)
    except (UnicodeDecodeError, csv.Error) as err:
        raise ArtifactError(f"{path}: not CSV ({err}); expected {artifact.what}") from None
    if not rows:
        raise ArtifactError(f"{path}: no rows; expected {artifact.what}")
    if not text.endswith("\n"):
        raise ArtifactError(f"{path}: cut short mid-row (its last line has no line end); expected {artifact.what}")
    for i, row in enumerate(rows, start=1):
        if None in row or None in row.values():  # DictReader's restkey and restval: more or fewer fields
            fewer = "fewer" if None in row.values() else "more"
            raise ArtifactError(f"{path}: row {i} has {fewer} fields than the header's"
                                f" {len(reader.fieldnames or ())}; expected {artifact.what}")
    return rows


def csv_number(where: str, column: str, value: object) -> float:
    """``value`` (CSV text, or a number) as a finite float; ``where`` names the file and the row."""
    try:
        number = float(value) if isinstance(value, (str, int, float)) and not isinstance(value, bool) else None
    except ValueError:
        number = None
    if number is None:
        raise ArtifactError(f"{where}, column {column}={value!r}: expected a number")
    if not math.isfinite(number):
        raise ArtifactError(f"{where}, column {column}={value!r}: expected a finite number")
    return number


def csv_count(where: str, column: str, value: object) -> int:
    number = csv_number(where, column, value)
    if number != int(number) or number < 0:
        raise ArtifactError(f"{where}, column {column}={value!r}: expected a count >= 0")
    return int(number)


def _fraction(path: Path, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
        raise ArtifactError(f"{path}: {key}={value!r}: expected an accuracy in [0, 1]")
    return float(value)


# --- collect ------------------------------------------------------------------------------------------------

SOURCES_FORMAT = 2  # 2: {"format", "shards": [{"path", "size", "sha256"}]}; 1: a list of absolute paths


def file_digest(path: Path) -> dict[str, Any]:
    """``{"size": bytes, "sha256": hex}`` of the file ``path``."""
    digest, size = hashlib.sha256(), 0
    with Path(path).open("rb") as f:
        while block := f.read(1 << 20):
            digest.update(block)
            size += len(block)
    return {"size": size, "sha256": digest.hexdigest()}


def _listed_once(listing: Path, shards: Sequence[Path]) -> None:
    """Refuse a list of shards naming one file twice (as the same path or through another)."""
    seen: dict[str, Path] = {}
    for shard in shards:
        key = os.path.realpath(shard)
        if key in seen:
            raise ArtifactError(f"{listing}: lists shard {shard} twice (also as {seen[key]}); expected each shard once")
        seen[key] = shard


def write_sources(collect_dir: Path, shards: Sequence[Path]) -> None:
    """List ``shards`` with their sizes and SHA-256: relative to the run (``collect_dir``'s parent) where they lie
    inside it, else by absolute path."""
    path = SOURCES.at(collect_dir)
    _listed_once(path, shards)
    run = Path(collect_dir).parent.resolve()
    entries = []
    for shard in shards:
        try:
            digest = file_digest(shard)
        except OSError as err:
            raise ArtifactError(f"{shard}: cannot read it ({err.strerror}); expected an MCAP shard to list") from None
        where = Path(shard).resolve()
        named = where.relative_to(run) if where.is_relative_to(run) else where
        entries.append({"path": named.as_posix(), **digest})
    write_json(path, {"format": SOURCES_FORMAT, "shards": entries})


def read_sources(collect_dir: Path) -> list[Path]:
    """The shards a collect stage recorded or adopted, each checked to be the file it listed (size and SHA-256).

    A list of absolute paths (format 1, before the sizes and digests) is read as it stands, with a warning.
    """
    path, data = SOURCES.at(collect_dir), _json(SOURCES, collect_dir)
    if isinstance(data, list) and all(isinstance(p, str) for p in data):
        log.warning("%s: an old list of absolute paths without digests: its shards are read unchecked (collect"
                    " again to list them relative to the run, with their digests)", path)
        shards = [Path(p) for p in data]
        _listed_once(path, shards)
        return shards
    entries = data.get("shards") if isinstance(data, dict) and data.get("format") == SOURCES_FORMAT else None
    if not isinstance(entries, list) or not all(
            isinstance(e, dict) and isinstance(e.get("path"), str) and isinstance(e.get("sha256"), str)
            and isinstance(e.get("size"), int) for e in entries):
        raise ArtifactError(f"{path}: expected {SOURCES.what} of format {SOURCES_FORMAT} (shards with path, size and"
                            " sha256)")
    run = Path(collect_dir).parent
    shards = [run / e["path"] for e in entries]  # an absolute path stays as it is
    _listed_once(path, shards)
    for shard, entry in zip(shards, entries):
        _check_listed(path, shard, entry)
    return shards


def _check_listed(listing: Path, shard: Path, entry: Mapping[str, Any]) -> None:
    """Refuse a listed shard that is missing or is no longer the file listed."""
    again = "collect again (a rerun of the collect stage lists its shards anew)"
    try:
        digest = file_digest(shard)
    except OSError as err:
        raise ArtifactError(f"{shard}: listed in {listing} but cannot be read ({err.strerror}); {again}") from None
    if digest != {"size": entry["size"], "sha256": entry["sha256"]}:
        raise ArtifactError(f"{shard}: changed since {listing} listed it ({digest['size']} bytes, listed"
                            f" {entry['size']}; SHA-256 differs); {again}")


def write_objects(stage_dir: Path, notes: Mapping[str, str]) -> None:
    write_text(OBJECTS.at(stage_dir), json.dumps(dict(notes), indent=1, sort_keys=True))


def read_objects(stage_dir: Path) -> dict[str, str] | None:
    """The backend's expectation per target object, None where the stage recorded none."""
    if not OBJECTS.at(stage_dir).is_file():
        return None
    notes = _json_object(OBJECTS, stage_dir)
    if not all(isinstance(v, str) for v in notes.values()):
        raise ArtifactError(f"{OBJECTS.at(stage_dir)}: expected {OBJECTS.what}")
    return notes


# --- label --------------------------------------------------------------------------------------------------

def write_samples(label_dir: Path, split: str, samples: Samples) -> None:
    samples.save(SAMPLES[split].at(label_dir))


def read_samples(label_dir: Path, split: str) -> Samples:
    """The label stage's ``split`` samples ("train": the pool; "val", "test", "near": novel objects)."""
    path = SAMPLES[split].existing(label_dir)
    try:
        samples = Samples.load(path)
    except (ValueError, OSError, EOFError, zipfile.BadZipFile) as err:
        raise ArtifactError(f"{path}: {str(err).removeprefix(f'{path}: ')}; expected {SAMPLES[split].what}") from None
    n = len(samples)
    shapes = {"z": (n, None, None), "g": (n, GOAL_SIZE), "s": (n, 1), "y": (n,), "trial": (n,), "target": (n,),
              "t": (n,)}
    for name, shape in shapes.items():
        got = getattr(samples, name).shape
        if len(got) != len(shape) or any(want is not None and g != want for g, want in zip(got, shape)):
            raise ArtifactError(f"{path}: array {name} of shape {got}, expected {shape} (None: any) beside y of"
                                f" {n}; expected {SAMPLES[split].what}")
    if samples.y.dtype.kind not in "iu" or not np.isin(samples.y, (0, 1)).all():
        raise ArtifactError(f"{path}: array y holds other than labels γ ∈ {{0, 1}}; expected {SAMPLES[split].what}")
    return samples


def sample_arrays(label_dir: Path) -> Iterator[tuple[str, np.ndarray]]:
    """Every split's arrays that the label stage wrote, as (``split.array``, array), in a fixed order."""
    for split in SPLITS:
        if SAMPLES[split].at(label_dir).is_file():
            samples = read_samples(label_dir, split)
            for f in fields(samples):
                yield f"{split}.{f.name}", np.ascontiguousarray(getattr(samples, f.name))


def hash_array(digest: Any, name: str, array: np.ndarray) -> None:
    """Add ``array`` (its name, dtype, shape and bytes) to the hash ``digest``."""
    digest.update(f"{name}:{array.dtype.str}:{array.shape};".encode())
    digest.update(array.tobytes())


def samples_digest(label_dir: Path) -> str:
    """SHA-256 of every split's arrays (name, dtype, shape and bytes, splits and arrays in a fixed order):
    equal for two label stages that wrote the same samples, whatever the .npz files' zip metadata."""
    digest = hashlib.sha256()
    for name, array in sample_arrays(label_dir):
        hash_array(digest, name, array)
    return digest.hexdigest()


def write_cameras(label_dir: Path, cameras: Sequence[tuple[float, Camera]]) -> None:
    """The head camera of some recorded trials, each with the head angle it was recorded at."""
    write_json(CAMERAS.at(label_dir), [{"head_angle": s, "width": c.width, "height": c.height, "K": c.K.tolist(),
                                        "robot_T_camera": c.robot_T_camera.tolist()} for s, c in cameras])


def read_cameras(label_dir: Path) -> list[tuple[float, Camera]]:
    """(head angle, camera) pairs of :func:`write_cameras`; none for a run labelled before graspal wrote them."""
    if not CAMERAS.at(label_dir).is_file():
        return []
    data = _json(CAMERAS, label_dir)
    try:
        cameras = [(float(r["head_angle"]), Camera(int(r["width"]), int(r["height"]), np.array(r["K"], dtype=float),
                                                   np.array(r["robot_T_camera"], dtype=float))) for r in data]
    except (TypeError, KeyError, ValueError):
        cameras = None
    if cameras is None or any(c.K.shape != (3, 3) or c.robot_T_camera.shape != (4, 4) for _, c in cameras):
        raise ArtifactError(f"{CAMERAS.at(label_dir)}: expected {CAMERAS.what} (K 3×3, robot_T_camera 4×4)")
    return cameras


def write_balance(label_dir: Path, balance: Mapping[str, Any]) -> None:
    write_json(BALANCE.at(label_dir), balance)


def read_balance(label_dir: Path) -> dict[str, Any]:
    """γ counts per split: ``{"splits": {split: {"trials": {"0": n, "1": n}, …}}, …}``."""
    balance = _json_object(BALANCE, label_dir)
    if not isinstance(balance.get("splits"), dict):
        raise ArtifactError(f"{BALANCE.at(label_dir)}: no 'splits'; expected {BALANCE.what}")
    return balance


# --- train --------------------------------------------------------------------------------------------------

# The blocks a report reads: the held-out training trials at the epoch the validation objects chose, and the
# sealed test objects ("novel objects"), per sample and per trial.
TRAIN_SCORES = ("heldout_training_objects", "novel_objects_per_sample", "novel_objects_per_trial")
# Each block of train/summary.json's scores as warnings and reports name it (a per-trial block's K after it).
SCORE_NAMES = {"heldout_training_objects": "held-out training objects, per sample",
               "validation_objects_per_sample": "validation objects, per sample",
               "validation_objects_per_trial": "validation objects, per trial",
               "novel_objects_per_sample": "sealed test objects, per sample",
               "novel_objects_per_trial": "sealed test objects, per trial",
               "near_objects_per_trial": "near twins of training objects, per trial"}


@dataclass(frozen=True)
class TrainSummary:
    """What the report reads of train/summary.json."""

    network: str  # the network option ("conv3"), else its class's name
    scores: dict[str, tuple[float, float]]  # block of TRAIN_SCORES -> (accuracy, majority-class accuracy)
    asymptote: float  # 000 §V: sealed test-object accuracy per sample with the whole training set labelled
    validation_asymptote: float | None  # the same on the validation objects (None: a summary from before them)
    warnings: tuple[str, ...]  # e.g. a network that learned nothing


def write_train_summary(train_dir: Path, summary: Mapping[str, Any]) -> None:
    write_json(TRAIN_SUMMARY.at(train_dir), summary)


def read_train_summary(train_dir: Path) -> TrainSummary:
    path, summary = TRAIN_SUMMARY.at(train_dir), _json_object(TRAIN_SUMMARY, train_dir)
    try:
        scores = {k: (_fraction(path, f"{k}.accuracy", summary[k]["accuracy"]),
                      _fraction(path, f"{k}.majority_accuracy", summary[k]["majority_accuracy"]))
                  for k in TRAIN_SCORES}
        network, warnings = summary["network"], summary["warnings"]
    except (KeyError, TypeError) as err:
        raise ArtifactError(f"{path}: no {err}; expected {TRAIN_SUMMARY.what}") from None
    if not isinstance(network, str) or not isinstance(warnings, list):
        raise ArtifactError(f"{path}: network={network!r}, warnings={warnings!r}; expected a name and a list")
    validation = summary.get("validation_objects_per_sample")
    return TrainSummary(network, scores, _fraction(path, "asymptote", summary.get("asymptote")),
                        None if validation is None else _fraction(
                            path, "validation_objects_per_sample.accuracy",
                            validation.get("accuracy") if isinstance(validation, dict) else validation),
                        tuple(str(w) for w in warnings))


METRICS_COLUMNS = ("epoch", "train_loss", "val_loss", "val_accuracy")  # epoch counted from 1


def write_metrics(train_dir: Path, history: Sequence[Mapping[str, object]]) -> None:
    write_csv(METRICS.at(train_dir), METRICS_COLUMNS, history)


def read_metrics(train_dir: Path) -> tuple[np.ndarray, np.ndarray]:
    """(epoch, val_accuracy): the validation objects' accuracy per epoch (per sample)."""
    path, rows = METRICS.at(train_dir), csv_rows(METRICS, train_dir, METRICS_COLUMNS)
    epoch = np.array([csv_count(f"{path}: row {i}", "epoch", r["epoch"]) for i, r in enumerate(rows, start=1)])
    acc = np.array([csv_number(f"{path}: row {i}", "val_accuracy", r["val_accuracy"])
                    for i, r in enumerate(rows, start=1)])
    if np.any(np.diff(epoch) <= 0):
        raise ArtifactError(f"{path}: epoch must increase row by row")
    if acc.min() < 0.0 or acc.max() > 1.0:
        raise ArtifactError(f"{path}: val_accuracy must lie in [0, 1]")
    return epoch, acc


@dataclass(frozen=True)
class ObjectRow:
    """One row of 001 Table I: correct/attempts for each terminal state of the target object's trials."""

    target: str
    correct_gamma1: int
    attempts_gamma1: int
    correct_gamma0: int
    attempts_gamma0: int
    expected: str = ""  # the designer's expectation: "graspable" or why not ("too low", …); "" unknown

    @property
    def correct(self) -> int:
        return self.correct_gamma1 + self.correct_gamma0

    @property
    def attempts(self) -> int:
        return self.attempts_gamma1 + self.attempts_gamma0

    @property
    def accuracy(self) -> float:
        """Correct over attempts, both states together (NaN for a row without attempts)."""
        return self.correct / self.attempts if self.attempts else float("nan")

    @property
    def cells(self) -> tuple[str, str]:
        """The γ = 1 and γ = 0 cells as 001 Table I shows them: correct/attempts, "-" where no trial ended so."""
        return (f"{self.correct_gamma1}/{self.attempts_gamma1}" if self.attempts_gamma1 else "-",
                f"{self.correct_gamma0}/{self.attempts_gamma0}" if self.attempts_gamma0 else "-")


TOTAL = "Total"  # the target of the table's last row, over every object
OBJECT_TABLE_COLUMNS = ("target", "correct_gamma1", "attempts_gamma1", "correct_gamma0", "attempts_gamma0",
                        "accuracy", "expected")


def write_object_table(train_dir: Path, rows: Sequence[ObjectRow], split: str = "test") -> None:
    """001 Table I's rows per target object of ``split`` (default: the sealed test objects) as its CSV."""
    write_csv(OBJECT_TABLES[split].at(train_dir), OBJECT_TABLE_COLUMNS,
              [{**asdict(r), "accuracy": f"{r.accuracy:.6f}"} for r in rows])


def read_object_table(train_dir: Path, split: str = "test") -> tuple[ObjectRow, ...]:
    """001 Table I's rows per target object of ``split`` (default: the sealed test objects), without Total."""
    table = OBJECT_TABLES[split]
    path, out = table.at(train_dir), []
    for i, r in enumerate(csv_rows(table, train_dir, OBJECT_TABLE_COLUMNS), start=1):
        counts = [csv_count(f"{path}: row {i}", c, r[c]) for c in OBJECT_TABLE_COLUMNS[1:5]]
        if counts[0] > counts[1] or counts[2] > counts[3]:
            raise ArtifactError(f"{path}: row {i}: more correct predictions than attempts")
        if r["target"] != TOTAL:
            out.append(ObjectRow(r["target"], *counts, r["expected"] or ""))
    return tuple(out)


# --- query --------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class CurveRow:
    """Test accuracy after a query, with the query's measured times (seconds of graspal.core.clock)."""

    query: int  # 0: the network trained on the initial L, before any query
    labelled: int  # |L| after this query
    accuracy: float  # novel-object test accuracy of the updated network
    selection_s: float  # the motivator's scoring of U_s and argmax: 000's CT (Table II); 0 for query 0
    robot_s: float  # drawing U_s and U_e and answering x* (live: the new scene's set-up and rendering, the
    # goals' sampling, the trial's execution and recording: the robot's time); 0 for query 0
    update_s: float  # the update after the query (query 0: the training on the initial L)
    index: int | None  # training-pool row of x*; None for query 0 and for a live trial without a label
    label: int | None  # its recorded label γ; None where index is
    notes: Mapping[str, str] = field(default_factory=dict)  # the motivator's notes on the query (ALBL: arm)

    def as_dict(self) -> dict:
        return asdict(self)


CURVE_COLUMNS = tuple(f.name for f in fields(CurveRow) if f.name != "notes")
CURVE_SECONDS = ("selection_s", "robot_s", "update_s")


def write_curve(query_dir: Path, rows: Sequence[CurveRow]) -> None:
    """The curve as CSV with CURVE_COLUMNS (empty index and label where there are none), then a column per
    note a motivator made on its queries (ALBL: ``arm``), empty where a row has none."""
    notes = list(dict.fromkeys(k for row in rows for k in row.notes))
    write_csv(CURVE.at(query_dir), (*CURVE_COLUMNS, *notes),
              [{**{c: getattr(row, c) for c in CURVE_COLUMNS}, **row.notes} for row in rows])


def curve_row(where: str, query: int, r: Mapping[str, Any], notes: Mapping[str, str]) -> CurveRow:
    """Row ``query`` of a learning curve from CSV text or numbers (``r`` holds CURVE_COLUMNS), checked: numbered in
    order, |L| a count, accuracy in [0, 1], times seconds >= 0, a label γ ∈ {0, 1}; ``where`` names file and row."""
    if csv_count(where, "query", r.get("query")) != query:
        raise ArtifactError(f"{where}, query={r.get('query')!r}: expected {query} (queries 0, 1, 2, ...)")
    labelled, accuracy = csv_count(where, "labelled", r.get("labelled")), csv_number(where, "accuracy", r.get("accuracy"))
    if not 0.0 <= accuracy <= 1.0:
        raise ArtifactError(f"{where}, accuracy={r.get('accuracy')!r}: expected an accuracy in [0, 1]")
    seconds = [csv_number(where, c, r.get(c)) for c in CURVE_SECONDS]
    if min(seconds) < 0.0:
        raise ArtifactError(f"{where}: a negative time; expected seconds >= 0")
    index, label = (None if r.get(c) in ("", None) else csv_count(where, c, r.get(c)) for c in ("index", "label"))
    if label not in (None, 0, 1) or (index is None) != (label is None):
        raise ArtifactError(f"{where}, index={r.get('index')!r}, label={r.get('label')!r}: expected a pool row and"
                            " its label γ ∈ {0, 1}, or neither")
    return CurveRow(query, labelled, accuracy, *seconds, index, label, dict(notes))


def read_curve(query_dir: Path) -> list[CurveRow]:
    """Rows for queries 0..Q, each checked (:func:`curve_row`)."""
    path = CURVE.at(query_dir)
    return [curve_row(f"{path}: row {i}", i - 1, r,
                      {k: v for k, v in r.items() if k not in CURVE_COLUMNS and v not in ("", None)})
            for i, r in enumerate(csv_rows(CURVE, query_dir, CURVE_COLUMNS), start=1)]


@dataclass(frozen=True)
class QuerySummary:
    """What the report reads of query/summary.json."""

    motivator: str  # the motivator option ("ee"), else its class's name
    seed: int
    queries: int
    test_set: str = "test"  # the split its curve is measured on ("test", or "val" when choosing)


def write_query_summary(query_dir: Path, summary: Mapping[str, Any]) -> None:
    write_json(QUERY_SUMMARY.at(query_dir), summary)


def read_query_summary(query_dir: Path) -> QuerySummary:
    path, summary = QUERY_SUMMARY.at(query_dir), _json_object(QUERY_SUMMARY, query_dir)
    values = {k: summary.get(k) for k in ("motivator", "seed", "queries")}
    if not isinstance(values["motivator"], str) or not all(
            isinstance(values[k], int) and not isinstance(values[k], bool) for k in ("seed", "queries")):
        raise ArtifactError(f"{path}: {values}: expected a motivator's name, an integer seed and a count of queries")
    test_set = summary.get("test_set", "test")
    if test_set not in ("test", "val"):
        raise ArtifactError(f"{path}: test_set={test_set!r}: expected test or val")
    return QuerySummary(**values, test_set=test_set)
