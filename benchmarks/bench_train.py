"""Train-stage throughput against the raw training step: how much of ``fit``'s time is training.

For conv1, conv3 and the main job's conv3+probes (bench_networks.NETWORKS): the raw train-step samples/s of ``bench_networks.py`` (the query stage's Adam
steps on one 128-sample batch, best of ``--windows`` windows), and the samples/s of the train stage's ``fit``
(epochs × training samples / wall time of the call: Lightning, validation on the held-out samples
every epoch, checkpoints, metrics, logs, the plot) on synthetic Samples of 120×160 depth held in
memory, with the same optimiser and batch size. On a shared machine others only ever slow a
measurement, so both rates are bests: the raw rate the best window of its measurements before and
after each fit, the fit rate the fastest of ``--repeats`` fits.

    python benchmarks/bench_train.py [--epochs 20] [--trials 68] [--frames 10] [--repeats 3] [--seconds 2]
                                     [--windows 10]
"""

from __future__ import annotations

import argparse
import functools
import os
import tempfile
import time

import lightning as L
import numpy as np
import torch
from bench_networks import NETWORKS, batch, train_rate

from graspal.core.samples import Samples
from graspal.networks.conv import ConvNet
from graspal.training.config import OptimizerConfig, TrainConfig
from graspal.training.fit import fit

BATCH = 128  # bench_networks' batch, and the train stage's default batch_size


def samples(net: ConvNet, trials: int, frames: int, first_trial: int) -> Samples:
    """``trials`` × ``frames`` synthetic samples with bench_networks' inputs, labels drawn at random."""
    z, g, s, y = batch(net, trials * frames)
    return Samples(z=z.numpy(), g=g.numpy(), s=s.numpy(), y=y.numpy(),
                   trial=np.repeat(np.arange(first_trial, first_trial + trials), frames),
                   target=np.full(trials * frames, "box"), t=np.tile(0.1 * np.arange(frames, dtype=np.float32), trials))


def measure(config: ConvNet.Config, epochs: int, trials: int, frames: int, repeats: int, seconds: float,
            windows: int) -> dict:
    """Raw train-step samples/s and fit's samples/s for the network of ``config``, each the best of its measurements."""
    train = samples(ConvNet(config), trials, frames, 0)
    val = samples(ConvNet(config), max(1, trials // 4), frames, trials)
    settings = TrainConfig(batch_size=BATCH, optimizer=OptimizerConfig(name="adam", lr=1e-4))
    trainer = functools.partial(L.Trainer, max_epochs=epochs, accelerator="cpu", enable_model_summary=False)
    raw, wall = train_rate(ConvNet(config), seconds, windows), float("inf")
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            fit(ConvNet(config), train, val, settings, out, seed=0, trainer=trainer)
            wall = min(wall, time.perf_counter() - start)
        raw = max(raw, train_rate(ConvNet(config), seconds, windows))
    return {"raw": raw, "fit": epochs * len(train) / wall, "wall": wall, "train": len(train), "val": len(val)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--epochs", type=int, default=20, help="epochs of each fit")
    parser.add_argument("--trials", type=int, default=68, help="training trials (a quarter as many held out)")
    parser.add_argument("--frames", type=int, default=10, help="frames per trial")
    parser.add_argument("--repeats", type=int, default=3, help="fits per network; the fastest counts")
    parser.add_argument("--seconds", type=float, default=2.0, help="time per raw measurement, over its windows")
    parser.add_argument("--windows", type=int, default=10,
                        help="timing windows per raw measurement (two steps each at least)")
    parser.add_argument("--threads", type=int, default=torch.get_num_threads(), help="torch intra-op threads")
    parser.add_argument("--only", nargs="+", choices=list(NETWORKS), default=["conv1", "conv3", "conv3+probes"],
                        help="the networks")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    rows = [(name, measure(NETWORKS[name], args.epochs, args.trials, args.frames, args.repeats, args.seconds,
                           args.windows))
            for name in args.only]
    print(f"torch {torch.__version__}, {args.threads} threads, load average {os.getloadavg()[0]:.2f}; "
          f"batch {BATCH}, Adam α = 1e-4, input 120×160, {args.epochs} epochs\n")
    header = ("network", "train samples", "held-out samples", "raw step samples/s", "fit samples/s", "fit s", "ratio")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for name, m in rows:
        cells = (name, str(m["train"]), str(m["val"]), f"{m['raw']:.0f}", f"{m['fit']:.0f}",
                 f"{m['wall']:.2f}", f"{m['fit'] / m['raw']:.2f}")
        print("| " + " | ".join(cells) + " |")
    print(f"\nraw: bench_networks' train rate (best window around the fits); fit: epochs × train samples / "
          f"wall time of graspal.training.fit.fit (fastest of {args.repeats}); ratio: fit / raw (issue 12: ≥ 0.5).")


if __name__ == "__main__":
    main()
