"""A CSV of the runs of commands.sh that match a pattern under DIR: each network's held-out accuracy, its own 75
novel-object trials and the 399 of the larger collection (`graspal evaluate`), and each column's mean per network.

    python table.py DIR [PATTERN]    (PATTERN default: probes-*/s*-t*)
"""

import csv
import json
import sys
from pathlib import Path

import numpy as np

COLUMNS = ("network", "scenes_seed", "train_seed", "heldout_accuracy", "own_novel_accuracy", "own_base_rate",
           "own_normalised_error", "large_novel_accuracy", "large_base_rate", "large_normalised_error",
           "large_normalised_error_95_low", "large_normalised_error_95_high")


def row(run: Path) -> dict:
    train = json.loads((run / "train" / "summary.json").read_text())
    scored = json.loads((run / "evaluate" / "evaluate.json").read_text())
    own, large = train["novel_objects_per_trial"], scored["novel_objects_per_trial"]
    low, high = scored["per_trial_normalised_error_95"]
    network = json.loads((run / "train" / "checkpoint.json").read_text())["network"]["signature"]["architecture"]
    values = (network, int(run.name.split("-")[0][1:]), int(run.name.split("-t")[1]),
              train["heldout_training_objects"]["accuracy"], own["accuracy"], own["base_rate"],
              own["normalised_error"], large["accuracy"], large["base_rate"], large["normalised_error"], low, high)
    return dict(zip(COLUMNS, (round(v, 4) if isinstance(v, float) else v for v in values)))


rows = [row(run) for run in sorted(Path(sys.argv[1]).glob(sys.argv[2] if len(sys.argv) > 2 else "probes-*/s*-t*"))]
out = csv.DictWriter(sys.stdout, fieldnames=COLUMNS, lineterminator="\n")
out.writeheader()
out.writerows(rows)
for network in sorted({r["network"] for r in rows}):
    mine = [r for r in rows if r["network"] == network]
    means = {k: round(float(np.mean([r[k] for r in mine])), 4) for k in COLUMNS[3:]}
    out.writerow({"network": f"mean {network}", "scenes_seed": "", "train_seed": "", **means})
