"""`graspal evaluate TRAINED NOVEL`: a trained network on another run's novel-object trials (Wong et al. 2016,
Table I), each trial decided from its K pre-grasp frames; --split picks the set (the sealed test objects by
default).

A run's own novel-object test is small (the main job's: 75 trials, of which 15–30 converge), so its
normalised error (the share of trials it gets wrong over the share that always answering the commoner label
gets wrong: 0 is perfect, 1 no better than that guess) moves by about 0.06 with each trial it gets wrong.
This scores the network a run trained on the novel-object trials of another collection, as large as one
likes, with the same K-frame decision (Wong et al. 2016 §III), and states a 95% interval for the accuracy
per trial (Wilson's score interval).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from graspal.core import artifacts
from graspal.core.errors import InputError
from graspal.core.trial import NOVEL_SPLITS, SPLIT_NAMES

CHECKPOINT = "best.ckpt"  # the train stage's best epoch, as its own novel-object test uses


def checkpoint_of(trained: Path) -> Path:
    """The checkpoint ``trained`` names: a .ckpt file, a train/ directory or a run directory."""
    for path in (trained, trained / CHECKPOINT, trained / "train" / CHECKPOINT):
        if path.is_file():
            return path
    raise InputError(f"{trained}: no {CHECKPOINT}; expected a run directory with a finished train stage, its "
                     "train/ directory or a checkpoint file")


def label_dir_of(novel: Path, split: str) -> Path:
    """The label stage's directory of ``novel`` holding ``split``'s samples: the directory itself or a run's label/."""
    for path in (novel, novel / "label"):
        if artifacts.SAMPLES[split].at(path).is_file():
            return path
    raise InputError(f"{novel}: no {artifacts.SAMPLES[split].name}; expected a run directory with a finished label "
                     f"stage that collected split {split!r}, or its label/")


def parser() -> argparse.ArgumentParser:
    """The command's arguments, each with its default."""
    parser = argparse.ArgumentParser(prog="graspal evaluate", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("trained", type=Path, help="a run with a finished train stage (or its best.ckpt)")
    parser.add_argument("novel", type=Path, help="a run with a finished label stage: its novel-object trials")
    parser.add_argument("-k", type=int, default=5, help="pre-grasp frames whose summed predictions decide a trial"
                        " (default: %(default)s, as Wong et al. 2016)")
    parser.add_argument("--split", choices=NOVEL_SPLITS, default="test", help="the novel objects to score: test"
                        " (sealed), val (validation) or near (near twins) (default: %(default)s)")
    parser.add_argument("--out", type=Path, help="where to write (default: TRAINED/evaluate)")
    return parser


def main(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    if args.k < 1:
        raise InputError(f"-k={args.k}: expected a positive number of frames")
    from graspal.training.checkpoint import network_from_checkpoint  # torch: loaded once the arguments hold
    from graspal.training.evaluate import Scores, write_object_tables
    from graspal.training.inputs import probe_check
    from graspal.training.predict import predict_trials, probabilities

    checkpoint, label = checkpoint_of(args.trained), label_dir_of(args.novel, args.split)
    network = network_from_checkpoint(checkpoint)
    probe_check(network, label)
    test = artifacts.read_samples(label, args.split)
    out = args.out or (args.trained if args.trained.is_dir() else args.trained.parent) / "evaluate"
    out.mkdir(parents=True, exist_ok=True)
    per_sample = Scores.of(test.y, probabilities(network, test).argmax(1).numpy())
    per_trial = write_object_tables(predict_trials(network, test, args.k), out, artifacts.read_objects(label), args.split)
    low, high = per_trial.accuracy_95
    floor = min(per_trial.base_rate, 1 - per_trial.base_rate)
    summary = {"checkpoint": str(checkpoint), "novel": str(label), "split": args.split, "predictions_per_trial": args.k,
               "novel_objects_per_sample": dataclasses.asdict(per_sample),
               "novel_objects_per_trial": dataclasses.asdict(per_trial),
               "per_trial_accuracy_95": [low, high],
               "per_trial_normalised_error_95": [(1 - high) / floor, (1 - low) / floor] if floor else None}
    artifacts.write_json(out / "evaluate.json", summary)
    print(f"{checkpoint} on the {SPLIT_NAMES[args.split]} of {label}:")
    print(f"  per sample: accuracy {per_sample.accuracy:.3f} over {per_sample.n} frames "
          f"(always the majority: {per_sample.majority_accuracy:.3f})")
    print(f"  per trial (K = {args.k}): accuracy {per_trial.accuracy:.3f}, 95% [{low:.3f}, {high:.3f}], over "
          f"{per_trial.n} trials, p(γ = 1) = {per_trial.base_rate:.3f}; normalised error "
          f"{per_trial.normalised_error:.2f}" + (f", 95% [{(1 - high) / floor:.2f}, {(1 - low) / floor:.2f}]"
                                                if floor else ""))
    print(f"  table: {artifacts.OBJECT_TABLES[args.split].at(out).with_suffix('.md')}; numbers: {out / 'evaluate.json'}")
    return 0

