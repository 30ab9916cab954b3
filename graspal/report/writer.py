"""The report stage: 000's curves and tables and 001's training results, from recorded runs alone."""

from __future__ import annotations

import os
from collections.abc import Sequence
from functools import reduce
from pathlib import Path

import numpy as np

from graspal.evaluation.alc import ALC_RULE, HORIZON_RULE
from graspal.evaluation.curves import Setting, mean_filter, settings
from graspal.evaluation.significance import SIGNIFICANCE_RULE
from graspal.evaluation.sweep import SettingResult, evaluate_setting, pairwise
from graspal.report import figures
from graspal.report.document import Block, Bullets, Heading, Image, Paragraph, Table, to_html, to_markdown
from graspal.report.runs import Problem, QueryRun, TrainRun, expand_multirun, load_sweep
from graspal.report.tables import NOVEL_COLUMNS, Csv, novel_objects, table1, table2

# 000's motivators in its tables' order, with its abbreviations; other motivators follow, by name.
PAPER_LABELS = {"me": "ME", "medo": "MEDO", "mein": "MEIN", "ee": "EE", "hybrid": "H", "random": "R"}
TITLE = "graspal report"
MARKDOWN, HTML = "report.md", "report.html"
Episodes = dict[str, list[QueryRun]]  # motivator option -> its complete episodes


def label(name: str) -> str:
    """000's abbreviation of a motivator option, its swept options kept: "ee lookahead=head" → "EE lookahead=head"."""
    base, *options = name.split(" ")
    return " ".join([PAPER_LABELS.get(base, base), *options])


def paper_order(names: set[str]) -> list[str]:
    """000's motivators in its order (each followed by its swept variants), then the others by name."""
    ranks = {n: i for i, n in enumerate(PAPER_LABELS)}
    return sorted(names, key=lambda n: (ranks.get(n.split(" ")[0], len(ranks)), n))


def _root(dirs: Sequence[Path]) -> Path:
    """The directory runs are named relative to: their common parent (a lone job's parent)."""
    paths = [os.path.abspath(d) for d in dirs]
    common = os.path.commonpath(paths)
    return Path(common).parent if common in paths else Path(common)


class _Report:
    """Collects blocks and files (figures, CSVs); names runs relative to ``root``."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.blocks: list[Block] = []
        self.files: dict[str, bytes] = {}

    def name(self, path: Path) -> str:
        return Path(os.path.relpath(os.path.abspath(path), self.root)).as_posix()

    def relative(self, text: str) -> str:
        return text.replace(f"{self.root}{os.sep}", "")

    def add(self, *blocks: Block) -> None:
        self.blocks.extend(blocks)

    def csv(self, file: str, table: Csv) -> None:
        self.files[file] = table.to_bytes()

    def image(self, file: str, png: bytes, caption: str) -> None:
        self.files[file] = png
        self.add(Image(file, png, caption))


def _runs_section(rep: _Report, episodes: Episodes, budget: int | None, problems: list[Problem]) -> None:
    rep.add(Heading("Runs"))
    if episodes:
        used = tuple((label(n), n, str(len(rs)), ", ".join(str(r.job.seed) for r in rs))
                     for n, rs in episodes.items())
        rep.add(Table(("motivator", "option", "episodes", "seeds"), used,
                      f"Complete episodes used, {budget} queries each."))
    rep.add(Heading("Missing or failed runs", 3))
    listed = [(rep.name(p.path), p.status, rep.relative(p.reason)) for p in problems]
    if listed:
        rep.add(Table(("run", "status", "reason"), tuple(listed), "Left out of every figure and table."))
    else:
        rep.add(Paragraph("None: every run is complete."))
    rep.csv("problems.csv", Csv(("run", "status", "reason"), listed))


def _method_section(rep: _Report, results: list[SettingResult], episodes: Episodes, asymptote: float | None) -> None:
    items = [
        "Q_A: x = number of queries. Q_t: x = t·(number of queries) + the measured computation time "
        "(selection + update) of those queries; query 0, the network trained on the initial L, is at x = 0.",
        ALC_RULE,
        "Horizon rule: " + HORIZON_RULE,
        SIGNIFICANCE_RULE,
        "Figures: mean over episodes at fixed x (the grid is each motivator's mean x of query k, kept "
        f"where every episode has data), then a centred mean filter over {figures.FILTER_STEPS} steps. "
        "Tables: mean ± sample standard deviation (ddof = 1) over episodes.",
        "Runs with fewer queries than the sweep's longest, and runs whose files cannot be read, are left out.",
    ]
    if asymptote is not None:
        items.append("Test accuracy with the whole training set as L (the asymptote, dashed in the figures): "
                     f"{asymptote:.3f}.")
    horizons = Csv(("setting", "t_s", "horizon", "unit", "set_by_run"))
    for r in results:
        name, i = r.horizon_set_by
        horizons.rows.append((r.setting.name, r.setting.t, r.horizon, r.setting.unit,
                              rep.name(episodes[name][i].job.path)))
    shown = tuple((s, f"{h:.6g}", u, by) for s, _, h, u, by in horizons.rows)
    rep.add(Heading("Method"), Bullets(tuple(items)),
            Table(("setting", "horizon", "unit", "set by run"), shown, "The shared horizon of each setting."))
    rep.csv("horizons.csv", horizons)


def _figures_section(rep: _Report, results: list[SettingResult], asymptote: float | None) -> None:
    labels = {n: label(n) for n in results[0].curves}
    colours = {n: f"C{i % 10}" for i, n in enumerate(results[0].curves)}
    rep.add(Heading("Learning curves (000 Figs. 6–8)"))
    points = Csv(("setting", "motivator", "x", "mean_accuracy", "filtered_accuracy"))
    for r in results:
        axis = "the number of queries" if r.setting.t is None else f"{r.setting.t:g} s per query + computation time"
        caption = (f"{r.setting.name}: mean test accuracy over episodes against {axis}, "
                   f"mean filter over {figures.FILTER_STEPS} steps.")
        rep.image(f"curves_{r.setting.name}.png", figures.learning_curves(r, labels, colours, asymptote), caption)
        for n, (x, y) in r.curves.items():
            smooth = mean_filter(y, figures.FILTER_STEPS)
            points.rows += [(r.setting.name, n, float(a), float(b), float(c)) for a, b, c in zip(x, y, smooth)]
    rep.csv("curves.csv", points)


def _episodes_csv(rep: _Report, results: list[SettingResult], episodes: Episodes) -> Csv:
    out = Csv(("run", "motivator", "seed", "queries", "mean_selection_s", "mean_update_s",
               *(f"alc_{r.setting.name}" for r in results)))
    for n, runs in episodes.items():
        for i, run in enumerate(runs):
            c = run.curve
            out.rows.append((rep.name(run.job.path), n, run.job.seed, c.queries, float(c.selection_s[1:].mean()),
                             float(c.update_s[1:].mean()), *(float(r.alc[n][i]) for r in results)))
    return out


def _query_sections(rep: _Report, episodes: Episodes, chosen: list[Setting]) -> None:
    curves = {n: [r.curve for r in rs] for n, rs in episodes.items()}
    results = [evaluate_setting(curves, s) for s in chosen]
    recorded = [r.asymptote for rs in episodes.values() for r in rs if r.asymptote is not None]
    asymptote = float(np.mean(recorded)) if recorded else None
    _method_section(rep, results, episodes, asymptote)
    _figures_section(rep, results, asymptote)

    order = list(episodes)
    labels = {n: label(n) for n in order}
    computation = {n: np.array([r.curve.mean_computation_s() for r in rs]) for n, rs in episodes.items()}
    shown, numbers = table2(order, labels, results, computation)
    rep.add(Heading("Table II: ALC and computation time"), shown)
    rep.csv("table2.csv", numbers)
    rep.csv("episodes.csv", _episodes_csv(rep, results, episodes))
    shown, numbers = table1(order, labels, {r.setting.name: pairwise(r.alc) for r in results})
    rep.add(Heading("Table I: significant differences"), shown)
    rep.csv("table1.csv", numbers)


def _train_sections(rep: _Report, train: Sequence[TrainRun]) -> None:
    networks = sorted({r.job.network for r in train})
    series, points, rows = {}, Csv(("network", "epoch", "runs", "mean_val_accuracy")), []
    for net in networks:
        runs = [r for r in train if r.job.network == net]
        epochs = reduce(np.intersect1d, [r.epoch for r in runs])
        acc = np.mean([r.val_accuracy[np.searchsorted(r.epoch, epochs)] for r in runs], axis=0)
        series[net] = (epochs, acc)
        points.rows += [(net, int(e), len(runs), float(a)) for e, a in zip(epochs, acc)]
        if epochs.size:
            rows.append((net, str(len(runs)), str(int(epochs[-1])), f"{acc[-1]:.3f}", f"{acc.max():.3f}"))
    rep.add(Heading("Training: validation accuracy (001 Fig. 9)"))
    rep.image("val_accuracy.png", figures.validation_accuracy(series),
              "Validation accuracy per epoch, mean over the runs of each network (epochs all its runs have).")
    rep.add(Table(("network", "runs", "last epoch", "last val accuracy", "best val accuracy"), tuple(rows)))
    rep.csv("val_accuracy.csv", points)

    novel = Csv(NOVEL_COLUMNS)
    tables = []
    for net in networks:
        runs = [r for r in train if r.job.network == net and r.novel_objects is not None]
        if runs:
            tables.append(novel_objects(net, len(runs), [o for r in runs for o in r.novel_objects], novel))
    if tables:
        rep.add(Heading("Novel objects (001 Table I)"), *tables)
        rep.csv("novel_objects.csv", novel)


def write_report(run_dirs: Sequence[Path], out_dir: Path, query_times: Sequence[float] = (30.0, 1.0)) -> Path:
    """Write ``report.md``, ``report.html`` (images embedded), PNGs and CSVs into ``out_dir``.

    ``run_dirs`` are Hydra job dirs or directories holding them (a multirun dir: see
    :func:`expand_multirun`). Every number comes from the recorded files; the same runs give the
    same bytes. Returns the Markdown file's path.
    """
    if not run_dirs:
        raise ValueError("run_dirs: expected at least one run directory")
    try:
        chosen = settings(query_times)
    except ValueError as err:
        raise ValueError(f"query_times={list(query_times)!r}: {err}") from None
    unique: dict[str, Path] = {}  # each job once, at its first place
    strays = []
    for d in map(Path, run_dirs):
        jobs = expand_multirun(d)
        for job in jobs:
            unique.setdefault(os.path.abspath(job), job)
        if not jobs:
            reason = f"{d}: no .hydra/ in it or below it; expected a Hydra job or multirun dir"
            strays.append(Problem(d, "failed", reason))
    dirs = list(unique.values())
    sweep = load_sweep(dirs)
    problems = list(sweep.problems) + strays
    rep = _Report(_root(dirs + [p.path for p in strays]))
    names = {r.job.motivator for r in sweep.query}
    order = paper_order(names)
    episodes = {n: [r for r in sweep.query if r.job.motivator == n] for n in order}

    rep.add(Heading(TITLE, 1), Paragraph(
        f"Written from the recorded runs alone: {len(dirs)} job dir(s), {len(sweep.query)} complete "
        f"episode(s) of {len(order)} motivator(s), {len(sweep.train)} training run(s), "
        f"{len(problems)} problem(s) listed under Runs."))
    _runs_section(rep, episodes, sweep.budget, problems)
    if episodes:
        _query_sections(rep, episodes, chosen)
    if sweep.train:
        _train_sections(rep, sweep.train)
    rep.add(Heading("Files"), Bullets(tuple(sorted([*rep.files, MARKDOWN, HTML]))))

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rep.files[MARKDOWN] = to_markdown(rep.blocks).encode("utf-8")
    rep.files[HTML] = to_html(rep.blocks, TITLE).encode("utf-8")
    for file, data in rep.files.items():
        (out_dir / file).write_bytes(data)
    return out_dir / MARKDOWN
