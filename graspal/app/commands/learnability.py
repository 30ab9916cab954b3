"""`graspal learnability RUN [options]`: how learnable a collected run's labels are (a printed table).

Reads the run's recorded trials (RUN/collect), prints and writes learnability.md and learnability.json: the
geometry baseline per training-set size (a classifier on the simulator's privileged geometry), the outcome
against the paddles' overlap with the target and, on a pybullet run, the label repeatability of replayed
trials.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import asdict
from itertools import chain, islice
from pathlib import Path

from graspal.core.errors import InputError, require


def _extents(name: str) -> tuple[float, float, float] | None:
    from graspal.backends.pybullet.catalog import CATALOG

    spec = CATALOG.get(name)
    return None if spec is None else tuple(float(v) for v in spec.upright_extents())


def _table(header: tuple[str, ...], rows: list[tuple]) -> list[str]:
    cells = [header, *[tuple(f"{v:.3f}" if isinstance(v, float) else str(v) for v in r) for r in rows]]
    return ["| " + " | ".join(c) + " |" for c in cells[:1]] + ["|" + "---|" * len(header)] + \
        ["| " + " | ".join(c) + " |" for c in cells[1:]]


def parser() -> argparse.ArgumentParser:
    """The command's arguments, each with its default."""
    parser = argparse.ArgumentParser(prog="graspal learnability", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", type=Path, help="a run directory with a finished collect stage")
    parser.add_argument("--sizes", type=int, nargs="*", default=[],
                        help="training-object trial counts for the geometry baseline (default: all of them)")
    parser.add_argument("--replays", type=int, default=3,
                        help="replays per trial; 0 skips the repeatability check (default: %(default)s)")
    parser.add_argument("--replay-trials", type=int, default=40,
                        help="how many recorded trials to replay (default: %(default)s)")
    parser.add_argument("--position-sd", type=float, default=0.003,
                        help="object position jitter per replay, in m (default: %(default)s)")
    parser.add_argument("--yaw-sd", type=float, default=0.03,
                        help="object yaw jitter per replay, in rad (default: %(default)s)")
    parser.add_argument("--out", type=Path, help="where to write (default: RUN/learnability)")
    return parser


def main(argv: list[str]) -> int:
    return _run(parser().parse_args(argv))


def _run(args: argparse.Namespace) -> int:
    from omegaconf import OmegaConf

    from graspal.app import schema
    from graspal.diagnostics.features import features
    from graspal.diagnostics.geometry_baseline import geometry_baseline
    from graspal.diagnostics.overlap import outcome_by_overlap, whole_paddle_by_target
    from graspal.diagnostics.repeatability import agreement, replay_trials
    from graspal.recording import read_header, read_trials
    from graspal.core.artifacts import read_sources

    for key in ("replays", "replay_trials"):
        require(getattr(args, key) >= 0, f"--{key.replace('_', '-')}", getattr(args, key), "≥ 0")
    require(args.position_sd >= 0 and args.yaw_sd >= 0, "--position-sd/--yaw-sd",
                   (args.position_sd, args.yaw_sd), "non-negative deviations")
    if not (args.run / "collect").is_dir():
        raise InputError(f"{args.run}: no collect/ directory: expected a run with a finished collect stage")
    shards = read_sources(args.run / "collect")
    data = features(chain.from_iterable(read_trials(s) for s in shards), _extents)
    out = args.out or args.run / "learnability"
    out.mkdir(parents=True, exist_ok=True)
    sizes = sorted(set(args.sizes)) or [int((data.split == "train").sum())]
    baselines = [geometry_baseline(data, n) for n in sizes]
    lines = ["# Learnability of the labels", "", f"Run: `{args.run}`", "",
             "## Geometry baseline (gradient boosting on the simulator's privileged geometry: the target, its pose"
             " and size, the goal relative to it; accuracy per trial)", "",
             "A reference for the depth networks, not a bound: a depth image shows shape these features lack.", ""]
    lines += _table(("training trials", "held-out (geometry + identity)", "held-out (geometry)", "base rate",
                     "validation objects (geometry)", "validation base rate"),
                    [(c.train_trials, c.held_out, c.held_out_geometry, c.held_out_base, c.novel, c.novel_base)
                     for c in baselines])
    bands = outcome_by_overlap(data)
    lines += ["", "## The outcome against the paddles' overlap with the target (training-object trials)", "",
              "The share of the paddles' length that faces the target's box at the goal. Where γ turns from "
              "0 to 1 over a narrow band, the labels are a matter of locating the object; where whole "
              "paddles against it leave γ open, also of its shape, yaw and contact.", ""]
    lines += _table(("paddle length against the target", "trials", "γ = 1"),
                    [(b.name, b.trials, b.converged) for b in bands if b.trials])
    whole = whole_paddle_by_target(data)
    lines += ["", "Per target, with whole paddles against it:", "",
              *_table(("target", "trials", "γ = 1"), whole)]
    report = {"run": str(args.run), "geometry_baseline": [asdict(c) for c in baselines],
              "overlap": [asdict(b) for b in bands],
              "whole_paddle": [{"target": t, "trials": n, "converged": r} for t, n, r in whole]}
    if args.replays:
        config = OmegaConf.create(read_header(shards[0]).config)
        if "PybulletBackend" not in str(OmegaConf.select(config, "backend._target_")):
            raise InputError(f"{shards[0]}: replays need a pybullet run, got backend "
                             f"{OmegaConf.select(config, 'backend._target_')!r}; use --replays 0")
        backend, controller = schema.build(config.backend, "backend"), schema.build(config.controller, "controller")
        backend.start(0)
        start = time.perf_counter()
        try:
            trials = islice(chain.from_iterable(read_trials(s) for s in shards), args.replay_trials)
            replays = replay_trials(backend, controller, trials, args.replays, args.position_sd, args.yaw_sd)
        finally:
            backend.stop()
        mean, unanimous = agreement(replays)
        lines += ["", f"## Repeatability ({len(replays)} trials × {args.replays} replays, objects jittered by "
                  f"σ = {args.position_sd * 1000:g} mm and {args.yaw_sd:g} rad, {time.perf_counter() - start:.0f} s)",
                  "", *_table(("replays agreeing with the recorded γ", "trials whose replays all agree"),
                              [(mean, unanimous)])]
        disagree = [r for r in replays if r.agreement < 1.0]
        if disagree:
            lines += ["", "Trials that did not repeat: " + ", ".join(
                f"{r.trial_id} ({r.target}, γ = {r.recorded}, replays {list(r.replayed)})" for r in disagree)]
        report["repeatability"] = {"agreement": mean, "unanimous": unanimous,
                                   "replays": [asdict(r) for r in replays],
                                   "position_sd": args.position_sd, "yaw_sd": args.yaw_sd}
    text = "\n".join(lines) + "\n"
    (out / "learnability.md").write_text(text)
    (out / "learnability.json").write_text(json.dumps(report, indent=2))
    print(text + f"\ngraspal learnability: {out / 'learnability.md'}")
    return 0
