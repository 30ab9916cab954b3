"""The two recipes' curves side by side: ALC(Q_A) over their common horizon, where each peaks, how each ends
(table.md), and the curves with a mean filter over 5 queries (curves.png). Validation objects only."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from graspal.evaluation.alc import alc
from graspal.evaluation.curves import mean_filter

HERE = Path(__file__).parent
RATES = ("1e-4", "3e-5")


def curve(rate: str) -> tuple[np.ndarray, np.ndarray]:
    rows = list(csv.DictReader((HERE / f"curve-lr{rate}.csv").open()))
    return np.array([float(r["query"]) for r in rows]), np.array([float(r["accuracy"]) for r in rows])


def main() -> None:
    curves = {rate: curve(rate) for rate in RATES}
    n = min(len(q) for q, _ in curves.values())
    lines = ["| α | queries | ALC(Q_A) | accuracy at query 0 | best (query) | mean of queries 1–100 | mean of the last 100 |",
             "|---|---|---|---|---|---|---|"]
    for rate, (q, a) in curves.items():
        q, a = q[:n], a[:n]
        lines.append(f"| {rate} | {n - 1} | {alc(q, a, float(q[-1])):.4f} | {a[0]:.3f} | {a.max():.3f} ({int(q[a.argmax()])})"
                     f" | {a[1:101].mean():.3f} | {a[-100:].mean():.3f} |")
        plt.plot(q, mean_filter(a), label=f"α = {rate}")
    (HERE / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    plt.xlabel("queries")
    plt.ylabel("accuracy on the validation objects (mean filter over 5)")
    plt.title("Random, seed 0: the query's update at two learning rates")
    plt.legend()
    plt.savefig(HERE / "curves.png", dpi=120, bbox_inches="tight")


if __name__ == "__main__":
    main()
