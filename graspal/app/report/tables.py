"""Report tables, each as a displayed :class:`Table` and a :class:`Csv` of every number in it."""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from itertools import groupby
from typing import Mapping, Sequence

import numpy as np

from graspal.app.report.document import Table
from graspal.core.artifacts import TOTAL, ObjectRow
from graspal.evaluation.significance import RandomizationResult, wilson
from graspal.evaluation.sweep import SettingResult, mean_std


@dataclass
class Csv:
    """A CSV file's columns and rows (floats kept at full precision)."""

    header: tuple[str, ...]
    rows: list[tuple[object, ...]] = field(default_factory=list)

    def to_bytes(self) -> bytes:
        """``\\n`` line ends; floats in shortest round-trip form; NaN and None as empty cells."""
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(self.header)
        for row in self.rows:
            writer.writerow(["" if v is None or (isinstance(v, float) and math.isnan(v)) else v for v in row])
        return buf.getvalue().encode("utf-8")

    def with_column(self, name: str, value: object) -> Csv:
        """This table with a last column ``name`` holding ``value`` in every row."""
        return Csv((*self.header, name), [(*row, value) for row in self.rows])


def number(value: float, digits: int = 3) -> str:
    return "n/a" if math.isnan(value) else f"{value:.{digits}f}"


def table2(
    order: Sequence[str],
    labels: Mapping[str, str],
    results: Sequence[SettingResult],
    seconds: Mapping[str, Mapping[str, np.ndarray]],
) -> tuple[Table, Csv]:
    """000 Table II: mean ± std of ALC over episodes per setting, and mean CT per query.

    ``seconds[name]`` holds each episode's mean ``selection_s`` (CT, the motivator's scoring and choice),
    ``update_s`` and ``robot_s`` per query; the last two are shown beside CT, never inside it.
    """
    names = [r.setting.name for r in results]
    times = (("selection_s", "ct"), ("update_s", "update"), ("robot_s", "robot"))
    out = Csv(("motivator", "label", "episodes", *(f"alc_{s}_{m}" for s in names for m in ("mean", "std")),
               *(f"{short}_{m}_s" for _, short in times for m in ("mean", "std"))))
    shown = []
    for name in order:
        episodes = len(seconds[name]["selection_s"])
        cells: list[str] = [labels[name], str(episodes)]
        numbers: list[object] = [name, labels[name], episodes]
        for r in results:
            mean, std = mean_std(r.alc[name])
            cells.append(f"{number(mean)} ± {number(std)}")
            numbers += [mean, std]
        for column, _ in times:
            mean, std = mean_std(seconds[name][column])
            cells.append(f"{mean:.3g}")
            numbers += [mean, std]
        shown.append(tuple(cells))
        out.rows.append(tuple(numbers))
    caption = (
        "Mean ± sample std over episodes of the ALC, and the mean computation time per query, CT (Takahashi et "
        "al. 2018, Table "
        "II): the motivator's scoring of U_s and choice of x* alone. Beside it, not part of it: the network's "
        "update after each query, and the robot's time (drawing U_s and U_e and answering x*; live: the new "
        "scene's set-up and rendering and the trial)."
    )
    header = ("motivator", "episodes", *(f"ALC({s})" for s in names), "CT (s)", "update (s)", "robot (s)")
    return Table(header, tuple(shown), caption), out


def ranking(order: Sequence[str], labels: Mapping[str, str], result: SettingResult) -> str:
    """One setting's motivators best to worst by mean ALC over episodes, "ME > MEDO = MEIN > R" (= : equal means;
    equals in ``order``'s order)."""
    means = sorted(((float(np.mean(result.alc[n])), i, n) for i, n in enumerate(order)), key=lambda m: (-m[0], m[1]))
    return " > ".join(" = ".join(labels[n] for _, _, n in tied) for _, tied in groupby(means, key=lambda m: m[0]))


def per_episode(order: Sequence[str], labels: Mapping[str, str], result: SettingResult,
                seeds: Mapping[str, Sequence[int]]) -> Table:
    """One setting's ALC of every episode: a row per seed, a column per motivator, so that the episodes a paired
    test compares sit side by side ("-": that seed not run; episodes that repeat a seed share its cell, in the
    order of episodes.csv, which holds every number)."""
    alc: dict[str, dict[int, list[float]]] = {n: {} for n in order}
    for n in order:
        for seed, value in zip(seeds[n], result.alc[n]):
            alc[n].setdefault(seed, []).append(float(value))
    rows = tuple((str(seed), *(", ".join(number(v) for v in alc[n].get(seed, ())) or "-" for n in order))
                 for seed in sorted({s for n in order for s in alc[n]}))
    caption = f"{result.setting.name}: ALC of each episode, by seed (the same initial L and U_s, U_e draws in a row)."
    return Table(("seed", *(labels[n] for n in order)), rows, caption)


def table1(
    order: Sequence[str],
    labels: Mapping[str, str],
    tests: Mapping[str, Mapping[tuple[str, str], RandomizationResult]],
) -> tuple[Table, Csv]:
    """000 Table I: for each ordered pair, the settings where the row is significantly better."""
    out = Csv(("setting", "row", "column", "test", "episodes_row", "episodes_column", "difference", "p_greater",
               "p_less", "p_two_sided", "smallest_p", "exact", "splits", "row_better"))
    shown = []
    for row in order:
        cells = [labels[row]]
        for col in order:
            if row == col:
                cells.append("-")
                continue
            cells.append(", ".join(s for s, pairs in tests.items() if pairs[row, col].better()))
            for s, pairs in tests.items():
                t = pairs[row, col]
                out.rows.append((s, row, col, t.test, *t.sizes, t.difference, t.p_greater, t.p_less,
                                 t.p_two_sided, t.smallest_p, int(t.exact), t.splits, int(t.better())))
        shown.append(tuple(cells))
    caption = (
        "An entry names the settings in which the row's motivator is significantly better than the "
        "column's (the test named under Method, over episodes, p < 0.05); no entry: not significant (Takahashi "
        "et al. 2018, Table I)."
    )
    return Table(("", *(labels[c] for c in order)), tuple(shown), caption), out


# The report's 001 Table I as CSV: a network's objects, summed over its runs (novel_objects() fills it).
TABLE1_COLUMNS = ("network", "object", "expected", "converged_correct", "converged_attempts", "quiescent_correct",
                  "quiescent_attempts", "accuracy")


def novel_objects(network: str, runs: int, objects: Sequence[ObjectRow], into: Csv,
                  what: str = "the sealed test objects") -> Table:
    """001 Table I for one network on ``what``: correct predictions over attempts per outcome, summed over runs;
    the Total row's accuracy with Wilson's 95% interval (over the runs' trials pooled)."""
    totals: dict[str, list[int]] = {}
    expected = {o.target: o.expected for o in objects}
    for o in objects:
        counts = totals.setdefault(o.target, [0, 0, 0, 0])
        for i, v in enumerate((o.correct_gamma1, o.attempts_gamma1, o.correct_gamma0, o.attempts_gamma0)):
            counts[i] += v
    totals[TOTAL] = [sum(c[i] for c in totals.values()) for i in range(4)]
    shown = []
    for name, counts in totals.items():
        row = ObjectRow(name, *counts, expected.get(name, ""))
        shown_accuracy = "n/a" if math.isnan(row.accuracy) else f"{100 * row.accuracy:.2f}%"
        if name == TOTAL and row.attempts:
            low, high = wilson(row.correct, row.attempts)
            shown_accuracy += f" (95% {100 * low:.1f}–{100 * high:.1f}%)"
        shown.append((name, row.expected, *row.cells, shown_accuracy))
        into.rows.append((network, name, row.expected, *counts, row.accuracy))
    caption = (
        f"{network}: correct predictions / grasp attempts per controller outcome on {what}, each trial decided "
        "from its K pre-grasp frames, "
        f"summed over {runs} run(s); '-': no attempt ended in that state (Wong et al. 2016, Table I). Expected: "
        "graspable, or why the object is not (a cause a depth image shows), as the backend states it."
    )
    return Table(("object", "expected", "converged", "quiescent", "accuracy"), tuple(shown), caption)
