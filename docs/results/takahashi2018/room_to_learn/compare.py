"""Recipes of the query's update side by side, one measurement folder each (``python compare.py lr``,
``python compare.py steps``, ``python compare.py steps30``): ALC(Q_A) over their common horizon, where each peaks, how each ends (the folder's
table.md), and the curves with a mean filter over 5 queries (its curves.png). Validation objects only."""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from graspal.evaluation.alc import alc
from graspal.evaluation.curves import mean_filter

HERE = Path(__file__).parent
DEFAULT = "lr/curve-lr1e-4.csv"  # the default recipe (α = 1e-4, 10 steps of 128 after each query), seed 0
MEASUREMENTS = {  # folder -> (the recipe's knob, {its value: curve}, the figure's title)
    "lr": ("α", {"1e-4": DEFAULT, "3e-5": "lr/curve-lr3e-5.csv"}, "the query's update at two learning rates"),
    "steps": ("steps", {"10": DEFAULT, "3": "steps/curve-steps3.csv", "1": "steps/curve-steps1.csv"},
              "the query's update at three numbers of steps after each query"),
    "steps30": ("steps", {"10": "earlier_build/curve-seed0.csv", "30": "steps30/curve-seed0.csv"},
                "30 steps after each query, on the dataset's earlier build"),
}


def curve(path: str) -> tuple[np.ndarray, np.ndarray]:
    rows = list(csv.DictReader((HERE / path).open()))
    return np.array([float(r["query"]) for r in rows]), np.array([float(r["accuracy"]) for r in rows])


def main(folder: str) -> None:
    knob, paths, title = MEASUREMENTS[folder]
    curves = {value: curve(path) for value, path in paths.items()}
    n = min(len(q) for q, _ in curves.values())
    lines = [f"| {knob} | queries | ALC(Q_A) | accuracy at query 0 | best (query) | mean of queries 1–100 |"
             " mean of the last 100 |", "|---|---|---|---|---|---|---|"]
    for value, (q, a) in curves.items():
        q, a = q[:n], a[:n]
        lines.append(f"| {value} | {n - 1} | {alc(q, a, float(q[-1])):.4f} | {a[0]:.3f} | {a.max():.3f} ({int(q[a.argmax()])})"
                     f" | {a[1:101].mean():.3f} | {a[-100:].mean():.3f} |")
        plt.plot(q, mean_filter(a), label=f"{knob} = {value}")
    (HERE / folder / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    plt.xlabel("queries")
    plt.ylabel("accuracy on the validation objects (mean filter over 5)")
    plt.title(f"Random, seed 0: {title}")
    plt.legend()
    plt.savefig(HERE / folder / "curves.png", dpi=120, bbox_inches="tight")


if __name__ == "__main__":
    main(sys.argv[1])
