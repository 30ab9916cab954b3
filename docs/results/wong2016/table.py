"""Per training run of a wong2016 sweep: the sealed test objects' per-trial accuracy with its 95% interval, the
validation and near-twin sets beside it (from each job's train/summary.json). Usage: python table.py SWEEP_DIR"""

import json
import sys
from pathlib import Path


def cell(block: dict) -> str:
    low, high = block["accuracy_95"]
    return f"{100 * block['accuracy']:.1f}% ({100 * low:.1f}–{100 * high:.1f}), NE {block['normalised_error']:.2f}"


rows = ["| network | seed | best epoch | held out (per sample) | validation objects | **sealed test objects** "
        "| near twins |", "|---|---|---|---|---|---|---|"]
for summary in sorted(Path(sys.argv[1]).glob("*/train/summary.json"), key=lambda p: int(p.parts[-3])):
    s = json.loads(summary.read_text())
    seed = json.loads((summary.parents[1] / "manifest.json").read_text())["stages"]["train"]["config"]["seed"]
    rows.append(f"| {s['network']} | {seed} | {s['best_epoch']} | {100 * s['heldout_training_objects']['accuracy']:.1f}% "
                f"| {cell(s['validation_objects_per_trial'])} | **{cell(s['novel_objects_per_trial'])}** "
                f"| {cell(s['near_objects_per_trial'])} |")
print("Per trial (K = 5 pre-grasp frames), 95% Wilson interval, NE = normalised error.\n")
print("\n".join(rows))
