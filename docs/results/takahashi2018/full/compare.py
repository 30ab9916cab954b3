#!/usr/bin/env python3
"""graspal's Tables I and II of the whole sweep beside Takahashi et al. 2018's, point by point: report/comparison.md.

    python docs/results/takahashi2018/full/compare.py

Reads only what ``sweep.py`` writes under ``report/`` (each report's ``table1.csv`` and ``table2.csv``) and
``data/train/summary.json``; 000's numbers are transcribed below from its Tables I and II and §V. ``sweep.py``
runs it after every report it rebuilds, so the comparison counts the episodes that are in.
"""

from __future__ import annotations

import csv
import json
from itertools import combinations
from pathlib import Path

from matplotlib import style
from matplotlib.figure import Figure

from graspal.app.report.figures import png

HERE = Path(__file__).resolve().parent
REPORT = HERE / "report"
SETTINGS = ("Q_A", "Q_30", "Q_1")
ORDER = ("me", "medo", "mein", "ee", "hybrid", "random")  # 000's motivators, in its tables' order
LABEL = {"me": "ME", "medo": "MEDO", "mein": "MEIN", "ee": "EE", "hybrid": "H", "random": "R"}
# 000 Table II: mean (± sd) ALC over ten episodes in each setting, and CT in seconds a query.
PAPER_ALC = {"me": ((0.811, 0.02), (0.761, 0.02), (0.760, 0.02)),
             "medo": ((0.815, 0.01), (0.766, 0.01), (0.741, 0.01)),
             "mein": ((0.806, 0.02), (0.760, 0.01), (0.733, 0.02)),
             "ee": ((0.804, 0.03), (0.741, 0.02), (0.624, 0.02)),
             "hybrid": ((0.808, 0.02), (0.748, 0.02), (0.641, 0.03)),
             "random": ((0.755, 0.03), (0.708, 0.03), (0.708, 0.03))}
PAPER_CT = {"me": 0.02, "medo": 0.61, "mein": 0.62, "ee": 5.24, "hybrid": 5.15, "random": 8.14e-5}
# 000 Table I: (row, column) -> the settings in which the row is significantly better (randomization test, p < 0.05).
PAPER_BETTER = {("me", "medo"): {"Q_1"}, ("me", "mein"): {"Q_1"}, ("me", "ee"): {"Q_1", "Q_30"},
                ("me", "hybrid"): {"Q_1"}, ("me", "random"): {"Q_1", "Q_30", "Q_A"},
                ("medo", "ee"): {"Q_1", "Q_30"}, ("medo", "hybrid"): {"Q_1", "Q_30"},
                ("medo", "random"): {"Q_1", "Q_30", "Q_A"}, ("mein", "ee"): {"Q_1", "Q_30"},
                ("mein", "hybrid"): {"Q_1"}, ("mein", "random"): {"Q_1", "Q_30", "Q_A"},
                ("ee", "random"): {"Q_30", "Q_A"}, ("hybrid", "random"): {"Q_30", "Q_A"},
                ("random", "ee"): {"Q_1"}, ("random", "hybrid"): {"Q_1"}}
PAPER_ASYMPTOTE = 0.856  # 000 §V: the whole training set as L
# The reports sweep.py writes, and which CT and test each stands for.
REPORTS = {"unpaired": "graspal's CT, unpaired test (000's)", "paired": "graspal's CT, paired test",
           "reference_ct": "reference implementations' CT, unpaired test"}


def rows(report: str, table: str) -> list[dict[str, str]]:
    with (REPORT / report / table).open(newline="") as f:
        return list(csv.DictReader(f))


def base(option: str) -> str:
    """The paper's motivator a graspal option runs: "ee lookahead=head" → "ee"."""
    return option.split(" ")[0]


def table2(report: str) -> dict[str, dict[str, str]]:
    """A report's Table II rows of 000's six motivators, keyed by 000's name (the option graspal ran is kept)."""
    return {base(r["motivator"]): r for r in rows(report, "table2.csv") if base(r["motivator"]) in LABEL}


def order(means: dict[str, float]) -> list[str]:
    return sorted(means, key=lambda n: (-means[n], ORDER.index(n)))


def agreement(ours: dict[str, float], theirs: dict[str, float]) -> str:
    """How many of the motivators' pairs the two rankings order alike (Kendall's concordant pairs)."""
    pairs = list(combinations(ORDER, 2))
    same = sum((ours[a] - ours[b]) * (theirs[a] - theirs[b]) > 0 for a, b in pairs)
    return f"{same} of {len(pairs)}"


def ranking(means: dict[str, float]) -> str:
    return " > ".join(f"{LABEL[n]} {means[n]:.3f}" for n in order(means))


def relative(table: dict[str, dict[str, str]], name: str) -> float:
    """A motivator's mean CT in ME's."""
    return float(table[name]["ct_mean_s"]) / float(table["me"]["ct_mean_s"])


def table2_section(own: dict[str, dict[str, str]], reference: dict[str, dict[str, str]]) -> list[str]:
    lines = ["## Table II: ALC and CT", "",
             "| motivator | graspal option | episodes | ALC(Q_A) 000 | graspal | ALC(Q_30) 000 | graspal | graspal, ref. CT "
             "| ALC(Q_1) 000 | graspal | graspal, ref. CT | CT 000 (s) | graspal | ref. |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for n in ORDER:
        o, r = own[n], reference[n]
        cells = [LABEL[n], o["motivator"], o["episodes"]]
        for i, s in enumerate(SETTINGS):
            mean, sd = PAPER_ALC[n][i]
            cells += [f"{mean:.3f} ± {sd:.2f}", f"{float(o[f'alc_{s}_mean']):.3f} ± {float(o[f'alc_{s}_std']):.3f}"]
            if s != "Q_A":
                cells.append(f"{float(r[f'alc_{s}_mean']):.3f}")
        cells += [f"{PAPER_CT[n]:.3g}", f"{float(o['ct_mean_s']):.3g}", f"{float(r['ct_mean_s']):.3g}"]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "*Mean ± sample sd over episodes (000: ten each). graspal's ALCs are on its sealed test objects; "
              "'ref. CT': the same curves with every query's CT the reference implementation's median "
              "(report/reference_ct). Q_A does not depend on CT.*", "",
              "CT relative to ME's: " + "; ".join(
                  f"{LABEL[n]} 000 {PAPER_CT[n] / PAPER_CT['me']:.3g}×, graspal {relative(own, n):.3g}×, "
                  f"ref. {relative(reference, n):.3g}×" for n in ORDER if n != "me") + ".", ""]
    return lines


def rankings_section(own: dict[str, dict[str, str]], reference: dict[str, dict[str, str]]) -> list[str]:
    lines = ["## Rankings by mean ALC", "", "| setting | CT | ranking, best to worst | pairs ordered as 000 |",
             "|---|---|---|---|"]
    for i, s in enumerate(SETTINGS):
        theirs = {n: PAPER_ALC[n][i][0] for n in ORDER}
        lines.append(f"| {s} | 000 | {ranking(theirs)} | |")
        for name, table in (("graspal's", own), ("reference", reference))[: 1 if s == "Q_A" else 2]:
            ours = {n: float(table[n][f"alc_{s}_mean"]) for n in ORDER}
            lines.append(f"| {s} | {name} | {ranking(ours)} | {agreement(ours, theirs)} |")
    return lines + ["", "*'pairs ordered as 000': of the 15 pairs of motivators, how many the two means order alike "
                        "(ties in neither).*", ""]


def verdict(tests: dict[tuple[str, str, str], dict[str, str]], row: str, column: str, setting: str) -> str:
    """One comparison of a report's Table I: significant, which way, with its mean difference and two-sided p."""
    found = tests[row, column, setting]
    p, difference = float(found["p_two_sided"]), float(found["difference"])
    if found["row_better"] == "1":
        return f"yes (Δ {difference:+.3f}, p {p:.3g})"
    if tests[column, row, setting]["row_better"] == "1":
        return f"**the other way** (Δ {difference:+.3f}, p {p:.3g})"
    return f"no (Δ {difference:+.3f}, p {p:.3g})"


def table1_section() -> list[str]:
    tests = {name: {(base(r["row"]), base(r["column"]), r["setting"]): r for r in rows(name, "table1.csv")}
             for name in REPORTS}
    floors = {name: min(float(r["smallest_p"]) for r in t.values()) for name, t in tests.items()}
    lines = ["## Table I: significant differences, point by point", "",
             "Each of 000's significant results (row better than column, p < 0.05), and what graspal's episodes say "
             "of it in each report: whether the row is significantly better, the mean difference Δ of its ALC over "
             "the column's, and the two-sided p. The smallest p these episode counts allow: "
             + "; ".join(f"{REPORTS[t]} {p:.3g}" for t, p in floors.items()) + ".", "",
             "| row | column | setting | " + " | ".join(REPORTS.values()) + " |",
             "|---|---|---|" + "---|" * len(REPORTS)]
    for (a, b), settings in PAPER_BETTER.items():
        for s in sorted(settings, key=SETTINGS.index):
            lines.append(f"| {LABEL[a]} | {LABEL[b]} | {s} | " + " | ".join(verdict(tests[t], a, b, s) for t in REPORTS)
                         + " |")
    extra = [(a, b, s, t) for t in REPORTS for (a, b, s), r in tests[t].items()  # of 000's six (ALBL is not in it)
             if a in LABEL and b in LABEL and r["row_better"] == "1" and s not in PAPER_BETTER.get((a, b), set())]
    lines += ["", "graspal's significant results that 000 does not have: " + (
        "; ".join(f"{LABEL[a]} over {LABEL[b]} at {s} ({REPORTS[t]}, p {float(tests[t][a, b, s]['p_two_sided']):.3g})"
                  for a, b, s, t in extra) if extra else "none") + ".", ""]
    return lines


def asymptote_section(own: dict[str, dict[str, str]]) -> list[str]:
    ratio = {n: (PAPER_ALC[n][1][0] / PAPER_ALC[n][0][0],
                 float(own[n]["alc_Q_30_mean"]) / float(own[n]["alc_Q_A_mean"])) for n in ORDER}
    summary = json.loads((HERE / "data" / "train" / "summary.json").read_text())
    ours, majority = summary["asymptote"], summary["novel_objects_per_sample"]["majority_accuracy"]
    start = [float(r["mean_accuracy"]) for r in rows("unpaired", "curves.csv")
             if r["setting"] == "Q_A" and float(r["x"]) == 0.0 and base(r["motivator"]) in LABEL]
    scored = "–".join(dict.fromkeys(f"{a:.3f}" for a in (min(start), max(start))))  # one figure where all agree
    return ["## The asymptote, the base rate, and Q_30 against Q_A", "",
            f"Test accuracy with the whole training set as L: 000 {PAPER_ASYMPTOTE:.3f}, graspal {ours:.3f} (its "
            f"sealed test objects, per sample). graspal's base rate there (always the majority class) is {majority:.3f}, and "
            f"the networks trained on the ten initial labels (query 0) score {scored} (the mean over each "
            f"motivator's episodes): each motivator's mean curve starts just above the base rate, with "
            f"{ours - max(start):.3f} to climb. 000 gives neither its base rate nor its query-0 accuracy; its Random "
            f"ALC(Q_A) lies {PAPER_ASYMPTOTE - PAPER_ALC['random'][0][0]:.3f} below its asymptote, graspal's "
            f"{ours - float(own['random']['alc_Q_A_mean']):.3f}.", "",
            "ALC(Q_30) / ALC(Q_A), 000 and graspal: " + "; ".join(
                f"{LABEL[n]} {t:.3f} and {o:.3f}" for n, (t, o) in ratio.items()) + ". Under 000's definition of "
            "Q_t (x = t · queries + CT), a motivator whose CT is a small part of t has nearly the same curve on "
            "both axes, only scaled, so its ALC barely moves: graspal's move by at most "
            f"{100 * max(abs(o - 1) for _, o in ratio.values()):.2g}%. 000's ME and R (CT 0.02 s and 8e-5 s) lose about 6% "
            "from Q_A to Q_30 all the same, and have the same ALC at Q_30 as at Q_1 (0.761 and 0.760; 0.708 and "
            "0.708). No linear time axis gives both; one on which every t gives the same normalised area, a "
            "logarithmic one (as Guyon et al.'s active learning challenge scores ALC), would. 000 does not say; "
            "graspal keeps the linear axis its definition states.", ""]


FIGURE = "comparison_alc.png"


def alc_figure(own: dict[str, dict[str, str]], reference: dict[str, dict[str, str]]) -> bytes:
    """Each setting's mean ALC ± sd per motivator: 000's beside graspal's, with its CT and with the reference CT."""
    with style.context("default"):
        fig = Figure(figsize=(10.0, 3.6))
        axes = fig.subplots(1, len(SETTINGS), sharey=True)
        x = range(len(ORDER))
        for i, (ax, s) in enumerate(zip(axes, SETTINGS)):
            series = [("000", [PAPER_ALC[n][i] for n in ORDER], "s", "black", -0.2),
                      ("graspal", [(float(own[n][f"alc_{s}_mean"]), float(own[n][f"alc_{s}_std"])) for n in ORDER],
                       "o", "C0", 0.0)]
            if s != "Q_A":
                series.append(("graspal, reference CT", [(float(reference[n][f"alc_{s}_mean"]),
                                                          float(reference[n][f"alc_{s}_std"])) for n in ORDER],
                               "D", "C1", 0.2))
            for name, points, marker, colour, shift in series:
                ax.errorbar([k + shift for k in x], [m for m, _ in points], yerr=[sd for _, sd in points], fmt=marker,
                            color=colour, capsize=3, markersize=5, label=name)
            ax.set_xticks(list(x), [LABEL[n] for n in ORDER])
            ax.set_title(f"ALC({s})")
            ax.grid(True, axis="y", alpha=0.3)
        axes[0].set_ylabel("ALC, mean ± sd over episodes")
        fig.legend(*axes[-1].get_legend_handles_labels(), loc="lower center", ncol=3, fontsize="small")
        fig.tight_layout(rect=(0.0, 0.07, 1.0, 1.0))
        return png(fig)


def figures_section() -> list[str]:
    """Table II's ALCs drawn, and the reports' mean curves as 000's Figs. 6–8 (000's own are images only, so they
    cannot be drawn beside them)."""
    lines = ["## Figures", "", f"![ALC per motivator and setting, 000 beside graspal]({FIGURE})", "",
             "*Table II's ALCs: 000's (black squares) beside graspal's, with its own CT (circles) and the reference "
             "implementations' (diamonds); bars: ± one sample sd over episodes.*", "",
             "### Figs. 6–8: mean learning curves", ""]
    for figure, s in zip((6, 7, 8), SETTINGS):
        for report in ("unpaired", "reference_ct")[: 1 if s == "Q_A" else 2]:
            what = ("" if s == "Q_A" else ", graspal's CT" if report == "unpaired"
                    else ", the reference implementations' CT")
            lines += [f"![Fig. {figure}, {s}{what}]({report}/curves_{s}.png)", "",
                      f"*000's Fig. {figure} ({s}): graspal's episodes{what}.*", ""]
    return lines


def comparison() -> str:
    """comparison.md's text, from the reports under REPORT."""
    own, reference = table2("unpaired"), table2("reference_ct")
    missing = [LABEL[n] for n in ORDER if n not in own or n not in reference]
    if missing:
        raise SystemExit(f"{REPORT}: no episodes of {', '.join(missing)} in its reports; expected all six of 000's")
    counts = sorted({own[n]["episodes"] for n in ORDER}, key=int)
    head = ["# graspal's whole sweep beside Takahashi et al. 2018's Tables I and II", "",
            f"{sum(int(own[n]['episodes']) for n in ORDER)} of 60 episodes in "
            f"({'–'.join(dict.fromkeys((counts[0], counts[-1])))} a motivator; 000: ten). "
            "Written by compare.py from the reports beside it; every number of graspal's is in their CSVs.", ""]
    return "\n".join(head + table2_section(own, reference) + rankings_section(own, reference) + table1_section()
                     + asymptote_section(own) + figures_section())


def main() -> None:
    (REPORT / "comparison.md").write_text(comparison())
    (REPORT / FIGURE).write_bytes(alc_figure(table2("unpaired"), table2("reference_ct")))


if __name__ == "__main__":
    main()
