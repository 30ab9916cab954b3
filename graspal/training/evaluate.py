"""Novel-object evaluation as 001's Table I, with accuracy per class and error against the base rate, and
the plain-words warning when a network has learned nothing (issue 12)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np

from graspal.core.artifacts import OBJECT_TABLES, TOTAL, ObjectRow, write_object_table, write_text
from graspal.core.trial import SPLIT_NAMES
from graspal.evaluation.significance import wilson
from graspal.training.predict import TrialPredictions


@dataclass(frozen=True)
class Scores:
    """Accuracy of predictions ``predicted`` against labels ``y``, overall and per γ."""

    n: int  # number of predictions
    accuracy: float  # fraction correct
    accuracy_gamma1: float  # fraction correct among γ = 1 (NaN when there are none)
    accuracy_gamma0: float  # fraction correct among γ = 0 (NaN when there are none)
    base_rate: float  # p = fraction of γ = 1
    majority_accuracy: float  # max(p, 1 − p): the accuracy of always predicting the more frequent γ
    predicted_gamma1: float  # fraction of predictions that are γ = 1 (0 or 1: one class for everything)
    normalised_error: float  # (1 − accuracy) / min(p, 1 − p): 1 = no better than always guessing the majority
    accuracy_95: tuple[float, float]  # Wilson's 95% interval for the accuracy

    @classmethod
    def of(cls, y: np.ndarray, predicted: np.ndarray) -> "Scores":
        y, predicted = np.asarray(y), np.asarray(predicted)
        if y.shape != predicted.shape or y.size == 0:
            raise ValueError(f"scores: need equal, non-empty label and prediction arrays, got {y.shape}, {predicted.shape}")
        correct = y == predicted

        def rate(mask: np.ndarray) -> float:
            return float(correct[mask].mean()) if mask.any() else float("nan")

        p = float((y == 1).mean())
        error = 1.0 - float(correct.mean())
        floor = min(p, 1.0 - p)
        return cls(
            n=int(y.size),
            accuracy=1.0 - error,
            accuracy_gamma1=rate(y == 1),
            accuracy_gamma0=rate(y == 0),
            base_rate=p,
            majority_accuracy=max(p, 1.0 - p),
            predicted_gamma1=float((predicted == 1).mean()),
            normalised_error=error / floor if floor > 0 else float("nan"),
            accuracy_95=wilson(int(correct.sum()), int(y.size)),
        )


NO_BETTER = 0.9  # normalised error from which a network counts as no better than the base rate


def learned_nothing(what: str, scores: Scores) -> str | None:
    """A plain-words warning when ``scores`` show no learning: one class predicted for everything, or a
    normalised error ≥ NO_BETTER; None otherwise. ``what`` names the data, e.g. "novel objects, per trial"."""
    unit = "trial" if "trial" in what else "sample"
    if scores.predicted_gamma1 in (0.0, 1.0):
        return (f"{what}: the network predicts γ = {int(scores.predicted_gamma1)} for every {unit}, so it has "
                f"learned nothing (accuracy {scores.accuracy:.3f}; the majority class alone scores "
                f"{scores.majority_accuracy:.3f})")
    if scores.normalised_error >= NO_BETTER:
        return (f"{what}: accuracy {scores.accuracy:.3f} is no better than the majority class's "
                f"{scores.majority_accuracy:.3f} (normalised error {scores.normalised_error:.2f} ≥ {NO_BETTER})")
    return None


def object_table(trials: TrialPredictions, expected: Mapping[str, str] | None = None) -> list[ObjectRow]:
    """Rows per target object (sorted by name) and a last ``Total`` row, as 001 Table I; ``expected``
    gives each object's expected outcome where the backend states it (collect's objects.json)."""

    def row(name: str, mask: np.ndarray) -> ObjectRow:
        y, ok = trials.y[mask], trials.y[mask] == trials.predicted[mask]
        return ObjectRow(name, int(ok[y == 1].sum()), int((y == 1).sum()), int(ok[y == 0].sum()), int((y == 0).sum()),
                         (expected or {}).get(name, ""))

    names = sorted({str(t) for t in trials.target})
    return [row(n, trials.target == n) for n in names] + [row(TOTAL, np.ones(len(trials.y), dtype=bool))]


def novel_objects_markdown(rows: list[ObjectRow], scores: Scores, split: str = "test") -> str:
    """001 Table I of ``split``'s objects as Markdown, then the overall, per-class and base-rate-normalised scores."""
    lines = [f"Trials on the {SPLIT_NAMES[split]} (split `{split}`).", "",
             "| Target | Expected | γ = 1 | γ = 0 | Accuracy |", "|---|---|---|---|---|"]
    for r in rows:
        name = f"**{r.target}**" if r.target == TOTAL else r.target
        converged, quiescent = r.cells
        lines.append(f"| {name} | {r.expected} | {converged} | {quiescent} | {100 * r.accuracy:.2f}% |")
    lines += [
        "",
        "Each fraction: trials predicted correctly / trials that ended in that terminal state γ "
        "(decided from the sum of the predictions on its K pre-grasp frames, Wong et al. 2016, §III); -: no such "
        "trials. Expected: "
        "what the object set's designer expects, and why an object is not graspable (the label always comes from physics).",
        "",
        f"- trials: {scores.n}",
        f"- accuracy: {scores.accuracy:.4f} (95% {scores.accuracy_95[0]:.4f}–{scores.accuracy_95[1]:.4f}, Wilson)",
        f"- accuracy on γ = 1: {scores.accuracy_gamma1:.4f}; on γ = 0: {scores.accuracy_gamma0:.4f}",
        f"- base rate p(γ = 1): {scores.base_rate:.4f}; always predicting the majority class: "
        f"{scores.majority_accuracy:.4f}; normalised error (1 − accuracy) / min(p, 1 − p), 1 for no better than "
        f"the majority class: {scores.normalised_error:.4f}",
    ]
    warning = learned_nothing(f"{SPLIT_NAMES[split]}, per trial", scores)
    if warning:
        lines += ["", f"**Warning:** {warning}."]
    return "\n".join(lines) + "\n"


def write_object_tables(trials: TrialPredictions, out_dir: Path, expected: Mapping[str, str] | None = None,
                        split: str = "test") -> Scores:
    """Write the table of ``split``'s objects (``novel_objects.md`` for the sealed test objects, else
    ``<split>_objects.md``) and its CSV into ``out_dir``; return the trial-level scores."""
    rows, scores = object_table(trials, expected), Scores.of(trials.y, trials.predicted)
    write_text(OBJECT_TABLES[split].at(out_dir).with_suffix(".md"), novel_objects_markdown(rows, scores, split))
    write_object_table(out_dir, rows, split)
    return scores
