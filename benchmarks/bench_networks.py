"""Training and inference speed of the conv1/conv3/conv5 grasp networks against their FLOP floor.

conv3+probes is the main job's network: conv3 with the goal probes (graspal.networks.probes), whose
sampling is not among the FLOPs counted, so its ratio shows what the probes cost.

For each network: forward FLOPs per sample from its layer shapes (``ConvNet.flops``), a training step
taken as 3× the forward (forward + the backward's two products), and the machine's float32 matmul
rate measured in this run. The floor is the time those FLOPs need at the matmul rate; the table gives
samples/s measured, samples/s at the floor, and their ratio (1.0 = as fast as a large matmul).
Training steps are the query stage's per-query updates (``TorchUpdate``, one step on a minibatch).

    python benchmarks/bench_networks.py [--seconds 2] [--threads N]
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable

import numpy as np
import torch

from graspal.core.pool import Pool
from graspal.networks.config import ProbeConfig
from graspal.networks.conv import ConvNet
from graspal.query.update import TorchUpdate

BATCH = 128  # B of 000 §IV-D, for inference and for training steps


def rate(work: Callable[[], None], seconds: float, windows: int = 10) -> float:
    """Calls of ``work`` per second: the best of ``windows`` timing windows sharing ``seconds``.

    The best window, not the mean, because other processes on a shared machine only ever slow a window.
    """
    work()
    best = 0.0
    for _ in range(windows):
        calls, start = 0, time.perf_counter()
        while (elapsed := time.perf_counter() - start) < seconds / windows or calls < 2:
            work()
            calls += 1
        best = max(best, calls / elapsed)
    return best


def matmul_gflops(seconds: float, n: int = 1024) -> float:
    gen = torch.Generator().manual_seed(0)
    a, b = torch.rand(n, n, generator=gen), torch.rand(n, n, generator=gen)
    return 2 * n**3 * rate(lambda: torch.mm(a, b), seconds) / 1e9


def batch(net: ConvNet, size: int) -> tuple[torch.Tensor, ...]:
    gen = torch.Generator().manual_seed(1)
    z = 0.5 + 2.0 * torch.rand(size, *net.input_size, generator=gen)
    g = torch.tensor([0.34, 0.30, 0.30, 0.34, -0.30, 0.30, 0.0]).expand(size, 7).clone()
    return z, g, 0.3 * torch.rand(size, 1, generator=gen), torch.randint(0, 2, (size,), generator=gen)


def train_rate(net: ConvNet, seconds: float, windows: int = 10) -> float:
    """Training samples/s of ``net``: the query stage's TorchUpdate steps (Adam, α = 1e-4) on one batch, the best
    of ``windows`` windows (each of two steps at least)."""
    z, g, s, y = batch(net, BATCH)
    update = TorchUpdate(net, "adam", 1e-4, BATCH)
    pool, rows, generator = Pool(z=z, g=g, s=s, y=y), np.arange(BATCH), torch.Generator().manual_seed(0)
    return BATCH * rate(lambda: update(net, pool, rows, 1, generator), seconds, windows)


NETWORKS = {"conv1": ConvNet.Config(conv_layers=1), "conv3": ConvNet.Config(conv_layers=3),
            "conv3+probes": ConvNet.Config(conv_layers=3, probes=ProbeConfig(enabled=True)),
            "conv5": ConvNet.Config(conv_layers=5)}


def measure(config: ConvNet.Config, seconds: float) -> dict:
    net = ConvNet(config)
    z, g, s, _ = batch(net, BATCH)
    net.eval()

    def infer() -> None:
        with torch.no_grad():
            net(z, g, s)

    return {"flops": net.flops(), "infer": BATCH * rate(infer, seconds), "train": train_rate(net, seconds)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="time per measurement (10 windows)")
    parser.add_argument("--threads", type=int, default=torch.get_num_threads(), help="torch intra-op threads")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    gflops = matmul_gflops(args.seconds)
    rows = [measure(config, args.seconds) for config in NETWORKS.values()]
    gflops = max(gflops, matmul_gflops(args.seconds))  # measured before and after the networks
    print(f"torch {torch.__version__}, {args.threads} threads, load average {os.getloadavg()[0]:.2f}; "
          f"float32 matmul 1024×1024: {gflops:.1f} GFLOP/s")
    print(f"batch {BATCH}, input 120×160, training = the query stage's TorchUpdate steps (Adam)\n")
    header = ("network", "MFLOP/fwd", "infer/s", "floor/s", "ratio", "train/s", "floor/s", "ratio", "step ms")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for name, m in zip(NETWORKS, rows):
        infer_floor = gflops * 1e9 / m["flops"]
        train_floor = infer_floor / 3
        cells = (name, f"{m['flops'] / 1e6:.2f}", f"{m['infer']:.0f}", f"{infer_floor:.0f}",
                 f"{m['infer'] / infer_floor:.2f}", f"{m['train']:.0f}", f"{train_floor:.0f}",
                 f"{m['train'] / train_floor:.2f}", f"{1e3 * BATCH / m['train']:.0f}")
        print("| " + " | ".join(cells) + " |")
    print("\nfloor/s: samples/s if every FLOP ran at the matmul rate (training: 3× forward FLOPs);"
          f" step ms: one optimiser step on {BATCH} samples (a query-stage update with M_G = 1).")


if __name__ == "__main__":
    main()
