"""The report stage: 000's curves and tables and 001's training results, from recorded runs alone."""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Sequence
from dataclasses import replace
from functools import reduce
from pathlib import Path

import numpy as np

from graspal.app.report import figures
from graspal.app.report.ct import MeasuredCT, read_ct
from graspal.app.report.document import Block, Bullets, Heading, Image, Paragraph, Table, to_html, to_markdown
from graspal.app.report.runs import Problem, QueryRun, TrainRun, expand_multirun, load_sweep
from graspal.app.report.tables import (TABLE1_COLUMNS, Csv, novel_objects, number, per_episode, ranking, table1,
                                       table2)
from graspal.app.rundir import RunDir
from graspal.core import atomic
from graspal.core.artifacts import CURVE_SECONDS, SCORE_NAMES, TRAIN_SCORES
from graspal.core.order import natural
from graspal.core.trial import SPLIT_NAMES
from graspal.evaluation.alc import ALC_RULE, HORIZON_RULE
from graspal.evaluation.curves import Setting, mean_filter, settings
from graspal.evaluation.significance import ALPHA, SIGNIFICANCE_RULES, TESTS, RandomizationResult
from graspal.evaluation.sweep import SettingResult, evaluate_setting, mean_std, pairwise

# 000's motivators in its tables' order, with its abbreviations; other motivators follow, by name.
PAPER_LABELS = {"me": "ME", "medo": "MEDO", "mein": "MEIN", "ee": "EE", "hybrid": "H", "random": "R"}
TITLE = "graspal report"
CT_TITLE = f"{TITLE}, CT of the reference implementations"  # with a CT file (graspal.app.report.ct)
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


def _recorded(what: str, values: Sequence[int | str | None], why: str) -> str:
    """A sentence naming the distinct recorded ``values`` of every job (None: its manifest predates the record), and
    how many jobs lack one: a report whose runs mix settings must not speak for all of them with some."""
    named = sorted({v for v in values if v is not None})
    if not named:
        return ""
    missing = sum(v is None for v in values)
    return (f" {what}: {', '.join(map(str, named))} ({why})" + (f"; not recorded for {missing} of {len(values)} run(s)"
                                                                if missing else "") + ".")


def _ct_line(ct: MeasuredCT | None, motivators: Iterable[str]) -> str:
    """The report's first line: which CT the Q_t axes and Table II use."""
    if ct is not None:
        return (f"CT: the reference implementations' CT from {ct.path}, measured on {ct.measured_on}, applied to "
                "every query.")
    named = any("implementation=" in m for m in motivators)
    return f"CT: measured in each episode (implementation=fast{', else as its motivator names it' if named else ''})."


def _root(dirs: Sequence[Path]) -> Path:
    """The directory runs are named relative to: their common parent (a lone job's parent)."""
    paths = [os.path.abspath(d) for d in dirs]
    common = os.path.commonpath(paths)
    return Path(common).parent if common in paths else Path(common)


class _Report:
    """Collects blocks and files (figures, CSVs); names runs relative to ``root``; ``ct``: the CT file the Q_t
    axes and Table II use (None: each episode's own)."""

    def __init__(self, root: Path, ct: MeasuredCT | None) -> None:
        self.root = root
        self.ct = ct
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

    def timed_csv(self, file: str, table: Csv) -> None:
        """A CSV of numbers that depend on CT, with a last column ``ct`` saying which: measured or reference."""
        self.csv(file, table.with_column("ct", "measured" if self.ct is None else "reference"))

    def ct_words(self) -> str:
        """The CT in use, in a few words."""
        if self.ct is None:
            return "CT measured in each episode"
        return f"the reference implementations' CT from {self.ct.path}"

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


def _method_section(rep: _Report, results: list[SettingResult], episodes: Episodes, asymptote: float | None,
                    test: str) -> None:
    timed = [r.setting for r in results if r.setting.t is not None]
    update = ("; the network's update after each query is added too, so those settings are named "
              "Q_t+update (not Takahashi et al. 2018's Q_t)") if any(s.count_update for s in timed) else (
              "; not the network's update after the query (Table II shows it beside CT) nor the robot's time")
    measured = "the measured computation time CT of those queries" if rep.ct is None else (
        f"the computation time CT of those queries as the reference implementations cost (their median per query "
        f"from {rep.ct.path}, the same on every query of a motivator, in place of the CT each episode measured)")
    items = [
        f"Q_A: x = number of queries. Q_t: x = t·(number of queries) + {measured}: the motivator's scoring of U_s "
        "and choice of x* (Takahashi et al. 2018, Table II)" + update +
        "; query 0, the network trained on the initial L, is at x = 0.",
        ALC_RULE,
        "Horizon rule: " + HORIZON_RULE,
        SIGNIFICANCE_RULES[test],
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
    rep.timed_csv("horizons.csv", horizons)


def _figures_section(rep: _Report, results: list[SettingResult], asymptote: float | None, measured_on: str) -> None:
    labels = {n: label(n) for n in results[0].curves}
    colours = {n: f"C{i % 10}" for i, n in enumerate(results[0].curves)}
    rep.add(Heading("Learning curves (Takahashi et al. 2018, Figs. 6–8)"))
    points = Csv(("setting", "motivator", "x", "mean_accuracy", "filtered_accuracy"))
    for r in results:
        caption = (f"{r.setting.name}: mean test accuracy on the {measured_on} over episodes against "
                   f"{r.setting.axis}, mean filter over {figures.FILTER_STEPS} steps.")
        rep.image(f"curves_{r.setting.name}.png",
                  figures.learning_curves(r, labels, colours, asymptote, measured_on), caption)
        for n, (x, y) in r.curves.items():
            smooth = mean_filter(y, figures.FILTER_STEPS)
            points.rows += [(r.setting.name, n, float(a), float(b), float(c)) for a, b, c in zip(x, y, smooth)]
    rep.timed_csv("curves.csv", points)


def _episodes_csv(rep: _Report, results: list[SettingResult], episodes: Episodes) -> Csv:
    out = Csv(("run", "motivator", "seed", "queries", *(f"mean_{s}" for s in CURVE_SECONDS),
               *(f"alc_{r.setting.name}" for r in results)))
    for n, runs in episodes.items():
        for i, run in enumerate(runs):
            c = run.curve
            out.rows.append((rep.name(run.job.path), n, run.job.seed, c.queries, *(c.mean_s(s) for s in CURVE_SECONDS),
                             *(float(r.alc[n][i]) for r in results)))
    return out


def reachable_p(tests: Sequence[RandomizationResult]) -> str:
    """What p the comparisons' episode counts allow at all, and whether p < ALPHA is among it (000 §V)."""
    if not tests:
        return "One motivator only: nothing to compare."
    bounds = sorted({(t.test, tuple(sorted(t.sizes)), t.exact, t.smallest_p) for t in tests}, key=lambda b: b[1:])
    formulas = {"unpaired": "exact, n vs m episodes: 2/C(n+m, n) when n = m, else 1/C(n+m, n)",
                "paired": "exact, n pairs: 2/2^n"}
    parts = [(f"{n} pairs" if kind == "paired" else f"{n} vs {m} episodes") + ("" if exact else " (Monte Carlo)")
             + f": {p:.3g}" for kind, (n, m), exact, p in bounds]
    text = (f"The smallest two-sided p a comparison can reach at these episode counts, whatever the ALCs "
            f"({'; '.join(formulas[k] for k in sorted({b[0] for b in bounds}))}): " + "; ".join(parts) + ". ")
    if all(p >= ALPHA for *_, p in bounds):
        return text + f"None can fall below {ALPHA}: this table is empty by construction; run more episodes."
    if any(p >= ALPHA for *_, p in bounds):
        return text + f"Comparisons at {ALPHA} or above cannot be significant, whatever their ALCs."
    return text + f"Every comparison can reach p < {ALPHA}."


def _query_sections(rep: _Report, episodes: Episodes, chosen: list[Setting], test: str) -> None:
    curves = {n: [r.curve for r in rs] for n, rs in episodes.items()}
    results = [evaluate_setting(curves, s) for s in chosen]
    recorded = [r.asymptote for rs in episodes.values() for r in rs if r.asymptote is not None]
    asymptote = float(np.mean(recorded)) if recorded else None
    _method_section(rep, results, episodes, asymptote, test)
    sets = sorted({r.test_set for rs in episodes.values() for r in rs})
    _figures_section(rep, results, asymptote, " and ".join(SPLIT_NAMES[s] for s in sets))

    order = list(episodes)
    labels = {n: label(n) for n in order}
    seconds = {n: {s: np.array([r.curve.mean_s(s) for r in rs]) for s in CURVE_SECONDS} for n, rs in episodes.items()}
    shown, numbers = table2(order, labels, results, seconds)
    if rep.ct is not None:
        shown = replace(shown, caption=f"{shown.caption} CT here: {rep.ct_words()}, the same on every query.")
    rep.add(Heading("Table II: ALC and computation time"), shown, Paragraph(
        f"Ranking by mean ALC, best to worst, with {rep.ct_words()}: "
        + "; ".join(f"{r.setting.name}: {ranking(order, labels, r)}" for r in results) + "."))
    rep.timed_csv("table2.csv", numbers)
    rep.timed_csv("episodes.csv", _episodes_csv(rep, results, episodes))
    seeds = {n: [r.job.seed for r in rs] for n, rs in episodes.items()}
    rep.add(Heading("ALC per episode", 3), *(per_episode(order, labels, r, seeds) for r in results))
    tests = {r.setting.name: pairwise(r.alc, test=test, seeds=seeds) for r in results}
    shown, numbers = table1(order, labels, tests)
    rep.add(Heading("Table I: significant differences"), shown,
            Paragraph(f"Test: {test}. " + reachable_p([t for pairs in tests.values() for t in pairs.values()])))
    rep.timed_csv("table1.csv", numbers)
    _arms_section(rep, episodes)


def _arms_section(rep: _Report, episodes: Episodes) -> None:
    """Each ALBL option's share of queries per arm (curve.csv's arm column): mean ± sd over its episodes, and
    each episode's own (arms_per_episode.csv), since one episode's bandit may settle on one arm."""
    chosen = {n: rs for n, rs in episodes.items() if all(r.arms is not None for r in rs)}
    if not chosen:
        return
    shown, numbers = [], Csv(("motivator", "arm", "episodes", "share", "share_sd"))
    per_episode = Csv(("motivator", "seed", "arm", "share"))
    figures_of, tables = [], []
    for n, rs in chosen.items():
        runs = [np.array(r.arms) for r in rs]
        arms = sorted({str(a) for run in runs for a in run})
        for a in arms:
            mean, sd = mean_std([float(np.mean(run == a)) for run in runs])
            shown.append((label(n), a, f"{mean:.3f} ± {number(sd)}"))
            numbers.rows.append((n, a, len(runs), mean, sd))
        rows = []
        for r, run in zip(rs, runs):
            shares = [float(np.mean(run == a)) for a in arms]
            per_episode.rows.extend((n, r.job.seed, a, x) for a, x in zip(arms, shares))
            rows.append((str(r.job.seed), *(f"{x:.2f}" for x in shares)))
        tables.append(Table(("seed", *arms), tuple(rows), f"{label(n)}: each episode's share of its queries per arm."))
        by_query = {a: np.mean([run == a for run in runs], axis=0) for a in arms}
        file = f"arms_{re.sub(r'[^A-Za-z0-9]+', '_', n).strip('_')}.png"
        figures_of.append((file, figures.arm_shares(by_query, label(n)),
                           f"{label(n)}: share of its {len(runs)} episodes whose query q each arm chose."))
    rep.add(Heading("Arms chosen (ALBL)"), Table(("motivator", "arm", "share of queries"), tuple(shown),
                                                 "Share of each episode's queries chosen by each arm, mean ± sd "
                                                 "(ddof = 1) over episodes."), *tables)
    for file, png, caption in figures_of:
        rep.image(file, png, caption)
    rep.csv("arms.csv", numbers)
    rep.csv("arms_per_episode.csv", per_episode)


def _accuracy_table(rep: _Report, networks: Sequence[str], train: Sequence[TrainRun]) -> None:
    """Each network's three accuracies beside the majority class's (train/summary.json), and its warnings."""
    heads = {key: SCORE_NAMES[key] + (" (K summed pre-grasp predictions)" if key.endswith("_per_trial") else "")
             for key in TRAIN_SCORES}
    shown, numbers = [], Csv(("network", "runs", *(f"{k}_{m}" for k in heads for m in ("accuracy", "majority")),
                              *(f"{k}_accuracy_sd" for k in heads)))
    for net in networks:
        runs = [r.scores for r in train if r.job.network == net and r.scores is not None]
        if runs:
            means = [float(np.mean([r[k][i] for r in runs])) for k in heads for i in (0, 1)]
            sds = [float(np.std([r[k][0] for r in runs], ddof=1)) if len(runs) > 1 else float("nan") for k in heads]
            spread = [f" ± {sd:.3f}" if len(runs) > 1 else "" for sd in sds]
            shown.append((net, str(len(runs)), *(f"{a:.3f}{pm} ({m:.3f})"
                                                 for a, pm, m in zip(means[::2], spread, means[1::2]))))
            numbers.rows.append((net, len(runs), *means, *sds))
    if shown:
        rep.add(Table(("network", "runs", *heads.values()), tuple(shown),
                      "Accuracy, mean (± sample sd, ddof = 1, where a network has several runs: other seeds, so "
                      "other initial weights, held-out trials and batches) over runs at the epoch each run's "
                      "validation objects chose (a set apart from every set shown here); "
                      "in brackets, the accuracy of always predicting the majority class (the base rate to beat)."))
        rep.csv("accuracy.csv", numbers)
    warned = tuple(f"{r.job.network} ({rep.name(r.job.path)}): {w}" for r in train for w in r.warnings)
    if warned:
        rep.add(Heading("Warnings: networks that learned nothing, inputs out of scale", 3), Bullets(warned))


def _train_sections(rep: _Report, train: Sequence[TrainRun]) -> None:
    networks = sorted({r.job.network for r in train}, key=natural)  # "conv3 trials=300" before "… trials=1200"
    series, points, rows = {}, Csv(("network", "epoch", "runs", "mean_val_accuracy")), []
    for net in networks:
        runs = [r for r in train if r.job.network == net]
        epochs = reduce(np.intersect1d, [r.epoch for r in runs])
        acc = np.mean([r.val_accuracy[np.searchsorted(r.epoch, epochs)] for r in runs], axis=0)
        series[net] = (epochs, acc)
        points.rows += [(net, int(e), len(runs), float(a)) for e, a in zip(epochs, acc)]
        if epochs.size:
            rows.append((net, str(len(runs)), str(int(epochs[-1])), f"{acc[-1]:.3f}", f"{acc.max():.3f}"))
    rep.add(Heading("Training: validation-object accuracy (Wong et al. 2016, Fig. 9)"))
    figure = figures.validation_accuracy(series, "validation on held-out training-object trials (mean over runs of "
                                                 "each network)")
    rep.image("val_accuracy.png", figure,
              "Accuracy per sample on the validation objects' pre-grasp frames (val_accuracy), the set that "
              "chooses each run's epoch, per epoch, mean over the runs of each network (epochs all its runs have).")
    rep.add(Table(("network", "runs", "last epoch", "last validation accuracy", "best validation accuracy"),
                  tuple(rows)))
    rep.csv("val_accuracy.csv", points)
    _accuracy_table(rep, networks, train)

    for attr, heading, what, file in (
            ("novel_objects", "Sealed test objects (Wong et al. 2016, Table I)", "the sealed test objects",
             "novel_objects.csv"),
            ("near_objects", "Near twins of training objects, beside the sealed test objects",
             "near twins of training objects (rescaled training meshes)", "near_twins.csv")):
        numbers, tables = Csv(TABLE1_COLUMNS), []
        for net in networks:
            runs = [r for r in train if r.job.network == net and getattr(r, attr) is not None]
            if runs:
                tables.append(novel_objects(net, len(runs), [o for r in runs for o in getattr(r, attr)], numbers,
                                            what))
        if tables:
            rep.add(Heading(heading), *tables)
            rep.csv(file, numbers)


def write_report(run_dirs: Sequence[Path], out_dir: Path, query_times: Sequence[float] = (30.0, 1.0), *,
                 test: str = "unpaired", count_update: bool = False, ct: Path | None = None) -> Path:
    """Write ``report.md``, ``report.html`` (images embedded), PNGs and CSVs into ``out_dir``.

    ``run_dirs`` are Hydra job dirs or directories holding them (a multirun dir: see
    :func:`expand_multirun`). ``test``: Table I's significance test, one of TESTS (000's unpaired
    randomization test, or the paired sign-flip test over shared seeds). ``count_update``: Q_t adds
    the network's update to CT (settings named Q_t+update). ``ct``: a CT file (graspal.app.report.ct) whose
    reference CT per motivator replaces every query's measured CT; a motivator it lacks is refused before
    anything is written. Every number comes from the recorded files; the same runs give the same bytes.
    Returns the Markdown file's path.
    """
    if not run_dirs:
        raise ValueError("run_dirs: expected at least one run directory")
    if test not in TESTS:
        raise ValueError(f"test={test!r}: expected one of {', '.join(TESTS)}")
    try:
        chosen = settings(query_times, count_update)
    except ValueError as err:
        raise ValueError(f"query_times={list(query_times)!r}: {err}") from None
    measured = None if ct is None else read_ct(ct)
    unique: dict[str, Path] = {}  # each job once, at its first place
    strays = []
    for d in map(Path, run_dirs):
        jobs = expand_multirun(d)
        for job in jobs:
            unique.setdefault(os.path.abspath(job), job)
        sweeping = RunDir(d).holder() if jobs != [d] else None
        if sweeping is not None:
            strays.append(Problem(d, "running", f"the sweep is still running (process {sweeping}): the jobs it"
                                  " has not started yet are not listed"))
        if not jobs:
            reason = f"{d}: no manifest.json or .hydra/ in it or below it; expected a graspal run or multirun dir"
            strays.append(Problem(d, "failed", reason))
    dirs = list(unique.values())
    sweep = load_sweep(dirs)
    problems = list(sweep.problems) + strays
    rep = _Report(_root(dirs + [p.path for p in strays]), measured)
    names = {r.job.motivator for r in sweep.query}
    order = paper_order(names)
    if measured is not None:
        measured.check(order)
    episodes = {n: [r if measured is None else measured.apply(r) for r in sweep.query if r.job.motivator == n]
                for n in order}

    jobs = [r.job for r in (*sweep.query, *sweep.train)]
    tasks, tags = sorted({j.task_name for j in jobs if j.task_name}), sorted({t for j in jobs for t in j.tags})
    title = TITLE if measured is None else CT_TITLE
    rep.add(Heading(title, 1))
    if episodes:
        rep.add(Paragraph(_ct_line(measured, order)))
    rep.add(Paragraph(
        f"Written from the recorded runs alone: {len(dirs)} job dir(s), {len(sweep.query)} complete "
        f"episode(s) of {len(order)} motivator(s), {len(sweep.train)} training run(s), "
        f"{len(problems)} problem(s) listed under Runs." + (f" Task: {', '.join(tasks)}." if tasks else "")
        + (f" Tags: {', '.join(tags)}." if tags else "")
        + _recorded("Torch threads", [j.torch_threads or None for j in jobs], "results depend on the count")
        + _recorded("Torch kernels", [j.torch_kernels or None for j in jobs], "results depend on them")
        + _recorded("CPU", [j.cpu or None for j in jobs], "times depend on it")))
    _runs_section(rep, episodes, sweep.budget, problems)
    if episodes:
        _query_sections(rep, episodes, chosen, test)
    if sweep.train:
        _train_sections(rep, sweep.train)
    rep.add(Heading("Files"), Bullets(tuple(sorted([*rep.files, MARKDOWN, HTML]))))

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rep.files[MARKDOWN] = to_markdown(rep.blocks).encode("utf-8")
    rep.files[HTML] = to_html(rep.blocks, title).encode("utf-8")
    for file, data in rep.files.items():
        atomic.write_bytes(out_dir / file, data)  # a full disk leaves the old file or none, never a cut one
    return out_dir / MARKDOWN
