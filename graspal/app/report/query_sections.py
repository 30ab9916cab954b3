"""The report's sections on Takahashi et al. 2018's sweep: its runs, the method, the mean learning curves (Figs.
6–8), Table II, each episode's ALC, Table I, and ALBL's arms."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from graspal.app.report import figures
from graspal.app.report.document import Bullets, Heading, Paragraph, Table
from graspal.app.report.page import Report
from graspal.app.report.runs import Problem, QueryRun
from graspal.app.report.tables import Csv, number, per_episode, ranking, table1, table2
from graspal.core.artifacts import CURVE_SECONDS
from graspal.core.trial import SPLIT_NAMES
from graspal.evaluation.alc import ALC_RULE, HORIZON_RULE
from graspal.evaluation.curves import Setting, mean_filter
from graspal.evaluation.significance import ALPHA, SIGNIFICANCE_RULES, RandomizationResult
from graspal.evaluation.sweep import SettingResult, evaluate_setting, mean_std, pairwise

# 000's motivators in its tables' order, with its abbreviations; other motivators follow, by name.
PAPER_LABELS = {"me": "ME", "medo": "MEDO", "mein": "MEIN", "ee": "EE", "hybrid": "H", "random": "R"}
Episodes = dict[str, list[QueryRun]]  # motivator option -> its complete episodes


def label(name: str) -> str:
    """000's abbreviation of a motivator option, its swept options kept: "ee lookahead=head" → "EE lookahead=head"."""
    base, *options = name.split(" ")
    return " ".join([PAPER_LABELS.get(base, base), *options])


def paper_order(names: set[str]) -> list[str]:
    """000's motivators in its order (each followed by its swept variants), then the others by name."""
    ranks = {n: i for i, n in enumerate(PAPER_LABELS)}
    return sorted(names, key=lambda n: (ranks.get(n.split(" ")[0], len(ranks)), n))


def runs_section(rep: Report, episodes: Episodes, budget: int | None, problems: list[Problem]) -> None:
    """The complete episodes used, per motivator, and every run left out with its reason (problems.csv)."""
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


def _method_section(rep: Report, results: list[SettingResult], episodes: Episodes, asymptote: float | None,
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


def _figures_section(rep: Report, results: list[SettingResult], asymptote: float | None, measured_on: str) -> None:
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


def _episodes_csv(rep: Report, results: list[SettingResult], episodes: Episodes) -> Csv:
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


def query_sections(rep: Report, episodes: Episodes, chosen: list[Setting], test: str) -> None:
    """Every section on the episodes, in the settings ``chosen`` (Q_A, Q_t), with Table I's ``test``."""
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


def _arms_section(rep: Report, episodes: Episodes) -> None:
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
