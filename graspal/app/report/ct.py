"""The motivators' CT measured apart from the episodes, for `graspal report --ct FILE`.

``benchmarks/bench_motivators.py --csv FILE`` times each motivator's scoring and choice of x* at the
sizes it names, its reference implementation (the literal loops of Takahashi et al. 2018's equations)
and its fast one, and writes one row per motivator option, named as the report names it (``me``,
``ee lookahead=head``). The report can put the reference's median on every query of that motivator's
episodes in place of the CT each episode measured: the Q_t axes and Table II as the literal
implementations cost, the update and the robot's time untouched.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from graspal.app.report.runs import QueryRun
from graspal.core import artifacts
from graspal.core.artifacts import Artifact, ArtifactError, csv_count, csv_number, csv_rows
from graspal.core.errors import InputError

COLUMNS = ("motivator", "reference_s", "fast_s", "reference_repeats", "fast_repeats", "subset", "evaluation",
           "batch", "passes", "samples", "height", "width", "dropout", "threads", "cpu", "torch")
WHAT = "one row per motivator of its reference and fast CT, as benchmarks/bench_motivators.py --csv writes it"


def write_ct(path: Path, rows: Sequence[Mapping[str, object]]) -> Path:
    """Write the benchmark's rows (each a mapping of :data:`COLUMNS`) to ``path``, whole or not at all."""
    return artifacts.write_csv(path, COLUMNS, rows)


@dataclass(frozen=True)
class MeasuredCT:
    """A CT file: the reference implementation's median CT per query of each motivator option, and where."""

    path: Path
    seconds: dict[str, float]  # motivator option -> seconds per query
    measured_on: str  # the CPU, torch threads and sizes of its rows, in words

    def check(self, motivators: Iterable[str]) -> None:
        """Refuse the first of ``motivators`` the file has no row for."""
        missing = [m for m in motivators if m not in self.seconds]
        if missing:
            raise InputError(f"{self.path}: no CT for motivator {missing[0]!r} (its rows: {', '.join(self.seconds)});"
                             " expected a row for each motivator the report compares, named as its Runs table names "
                             "them (benchmarks/bench_motivators.py --motivators OPTION … --csv FILE)")

    def apply(self, run: QueryRun) -> QueryRun:
        """The episode with every query's CT its motivator's reference CT."""
        return replace(run, curve=run.curve.with_selection_s(self.seconds[run.job.motivator or ""]))


def _conditions(where: str, row: Mapping[str, str]) -> str:
    """Where and at what sizes one row was measured, in words."""
    sizes = {c: csv_count(where, c, row[c]) for c in ("threads", "subset", "evaluation", "batch", "passes", "samples",
                                                   "height", "width")}
    return (f"{row['cpu'] or 'an unnamed CPU'}, {sizes['threads']} torch thread(s), |U_s| = {sizes['subset']}, "
            f"|U_e| = {sizes['evaluation']}, B = {sizes['batch']}, N = {sizes['passes']}, "
            f"N_ε = {sizes['samples']}, {sizes['height']}×{sizes['width']} depth")


def read_ct(path: Path) -> MeasuredCT:
    """The file's reference CT per motivator; a damaged file, a repeated motivator or a negative time is refused
    in one line naming the file and the row."""
    path = Path(path)
    rows = csv_rows(Artifact("report", path.name, WHAT), path.parent, COLUMNS)
    seconds: dict[str, float] = {}
    conditions: list[str] = []
    for i, row in enumerate(rows, start=1):
        where = f"{path}: row {i}"
        name = row["motivator"].strip()
        if not name or name in seconds:
            raise ArtifactError(f"{where}, column motivator={row['motivator']!r}: expected a motivator option not "
                                "named in an earlier row")
        seconds[name] = csv_number(where, "reference_s", row["reference_s"])
        if seconds[name] < 0:
            raise ArtifactError(f"{where}, column reference_s={row['reference_s']!r}: expected seconds >= 0")
        text = _conditions(where, row)
        if text not in conditions:
            conditions.append(text)
    return MeasuredCT(path, seconds, "; ".join(conditions))
