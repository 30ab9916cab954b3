"""The report's sections on Wong et al. 2016's training runs: validation accuracy per epoch (Fig. 9), each
network's accuracies beside the majority class's, and Table I on the sealed test objects and the near twins."""

from __future__ import annotations

from collections.abc import Sequence
from functools import reduce

import numpy as np

from graspal.app.report.document import Bullets, Heading, Table
from graspal.app.report.page import Report
from graspal.app.report.runs import TrainRun
from graspal.app.report.tables import TABLE1_COLUMNS, Csv, novel_objects
from graspal.core.artifacts import SCORE_NAMES, TRAIN_SCORES
from graspal.core.order import natural
from graspal.training.plot import validation_accuracy


def _accuracy_table(rep: Report, networks: Sequence[str], train: Sequence[TrainRun]) -> None:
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


def train_sections(rep: Report, train: Sequence[TrainRun]) -> None:
    """Every section on the training runs, a network's runs taken together."""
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
    figure = validation_accuracy(series, "validation on held-out training-object trials (mean over runs of each "
                                         "network)")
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
