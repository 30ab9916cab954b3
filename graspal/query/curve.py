"""The learning curve of one episode: ``query/curve.csv``, one row per finished query.

COLUMNS come first; a motivator's notes on its queries (ALBL: ``arm``) follow as columns of their own,
empty where a row has none.
"""

from __future__ import annotations

import csv
import os
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

COLUMNS = ("query", "labelled", "accuracy", "selection_s", "robot_s", "update_s", "index", "label")


@dataclass(frozen=True)
class CurveRow:
    """Test accuracy after a query, with the query's measured times (time.perf_counter, seconds)."""

    query: int  # 0: the network trained on the initial L, before any query
    labelled: int  # |L| after this query
    accuracy: float  # novel-object test accuracy of the updated network
    selection_s: float  # the motivator's scoring of U_s and argmax: 000's CT (Table II); 0 for query 0
    robot_s: float  # drawing U_s and U_e and answering x* (live: the new scene's set-up and rendering, the
    # goals' sampling, the trial's execution and recording: the robot's time); 0 for query 0
    update_s: float  # the update after the query (query 0: the training on the initial L)
    index: int | None  # training-pool row of x*; None for query 0
    label: int | None  # its recorded label γ; None for query 0
    notes: dict[str, str] = field(default_factory=dict)  # the motivator's notes on the query (ALBL: arm)

    def as_dict(self) -> dict:
        return asdict(self)


def write_curve(path: Path, rows: list[CurveRow]) -> None:
    """Write ``rows`` as CSV with COLUMNS (empty index and label for query 0), then the notes' columns, atomically."""
    notes = list(dict.fromkeys(k for row in rows for k in row.notes))
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow([*COLUMNS, *notes])
        for row in rows:
            writer.writerow(["" if v is None else v for v in (getattr(row, c) for c in COLUMNS)]
                            + [row.notes.get(k, "") for k in notes])
    os.replace(tmp, path)


def read_curve(path: Path) -> list[CurveRow]:
    """Read a curve.csv written by :func:`write_curve`."""
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        if tuple(reader.fieldnames or ())[:len(COLUMNS)] != COLUMNS:
            raise ValueError(f"{path}: expected columns {','.join(COLUMNS)} first, got {reader.fieldnames}")
        types = {f.name: f.type for f in fields(CurveRow)}
        out = []
        for raw in reader:
            notes = {k: v for k, v in raw.items() if k not in types and v != ""}
            out.append(CurveRow(**{
                k: None if v == "" else (float(v) if types[k] == "float" else int(v)) for k, v in raw.items()
                if k in types
            }, notes=notes))
        return out
