"""Per-query cost of 000's protocol (§IV-D) at its sizes, each part of a query beside its FLOP floor.

One query of the query stage: the update (``TorchUpdate``: ``--steps`` steps, each on 128 of L once
|L| > 128), the novel-object test accuracy (``accuracy`` over ``--test`` samples, B at a time, as the
query loop scores it) and ME's selection over |U_s| = 200. conv3 with dropout 0.5 on 120×160 depth.
The floor of a part is the FLOPs of its passes (``ConvNet.flops`` per sample forward, a training
sample 3×: the forward and the backward's two products) at the float32 matmul rate measured in this
run at the same thread count; ratio = measured / floor (1.0 = as fast as a large matmul). Times are medians of ``--repeats``
calls, each variant timed in alternation with its baseline, so a shared machine's drift hits both.

Then episodes in lockstep (graspal.query.lockstep): the update and the test pass per episode-query for
E = ``--episodes`` stacked networks, beside one episode alone, and whether the stacked update leaves each
network's weights bitwise as its update alone does. Below the tables, what helps: the test set in one pass against B at a time; the update's anatomy
(as the loop runs it; the minibatch gathered once, not from the pool each step; a network without
dropout, as ``bench_networks.py`` measures it; denormals flushed to zero); 1 thread against 2; bf16
autocast where the CPU has AMX or AVX512-BF16 (x* and accuracy compared with float32), else a line saying why not.

    python benchmarks/bench_query.py [--threads 2] [--repeats 5]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Callable
from contextlib import AbstractContextManager, nullcontext
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).parent))
from bench_networks import matmul_gflops  # noqa: E402  (the same matmul rate as the network benchmark)

from graspal.core import machine  # noqa: E402
from graspal.core.pool import Pool  # noqa: E402
from graspal.motivators.base import QueryContext, UpdateRule  # noqa: E402
from graspal.motivators.entropy import MaxEntropy  # noqa: E402
from graspal.networks.conv import ConvNet  # noqa: E402
from graspal.query.config import QueryConfig  # noqa: E402
from graspal.query.lockstep import Lockstep  # noqa: E402
from graspal.motivators.base import x_star  # noqa: E402
from graspal.query.update import TorchUpdate  # noqa: E402
from graspal.training.predict import accuracy, probabilities  # noqa: E402
from graspal.training.step import train_step  # noqa: E402


def pool_of(n: int, size: tuple[int, int], seed: int) -> Pool:
    """``n`` samples with depth in 0.5–2.5 m (2 % missing), goals near 000's ranges, labels γ at random."""
    gen = torch.Generator().manual_seed(seed)
    z = 0.5 + 2.0 * torch.rand(n, *size, generator=gen)
    z[torch.rand(z.shape, generator=gen) < 0.02] = float("nan")
    g = torch.tensor([0.34, 0.30, 0.30, 0.34, -0.30, 0.30, 0.0]) + 0.05 * torch.randn(n, 7, generator=gen)
    return Pool(z=z, g=g, s=0.3 * torch.rand(n, 1, generator=gen), y=torch.randint(0, 2, (n,), generator=gen))


def median_times(works: list[Callable[[], object]], repeats: int) -> list[float]:
    """Median wall seconds of each of ``works``, called in alternation after one warm-up call each."""
    for work in works:
        work()
    times: list[list[float]] = [[] for _ in works]
    for _ in range(repeats):
        for work, into in zip(works, times):
            start = time.perf_counter()
            work()
            into.append(time.perf_counter() - start)
    return [statistics.median(t) for t in times]


class Query:
    """The parts of one query at the given sizes, on one network and one pool."""

    def __init__(self, args: argparse.Namespace, dropout: float) -> None:
        self.args = args
        self.net = ConvNet(ConvNet.Config(conv_layers=3, dropout=dropout, input_height=args.height,
                                          input_width=args.width))
        size = self.net.input_size
        self.pool = pool_of(args.labelled + args.subset + args.evaluation, size, seed=1)
        self.test = pool_of(args.test, size, seed=2)
        self.labelled = np.arange(args.labelled)
        self.update = TorchUpdate(self.net, "adam", 1e-4, args.minibatch)
        self.generator = torch.Generator().manual_seed(3)
        u_s = np.arange(args.labelled, args.labelled + args.subset)
        u_e = np.arange(args.labelled + args.subset, len(self.pool))
        self.context = QueryContext(self.pool.candidates(u_s), self.pool.candidates(u_e),
                                    UpdateRule("adam", 1e-4, 1), args.batch, torch.Generator().manual_seed(4))
        self.me = MaxEntropy(MaxEntropy.Config())

    @property
    def samples_per_step(self) -> int:
        return min(self.args.minibatch, self.args.labelled)

    def flops(self) -> dict[str, float]:
        """FLOPs of each part's passes: training samples 3× a forward."""
        f = self.net.flops()
        return {"update": 3 * f * self.args.steps * self.samples_per_step, "test accuracy": f * self.args.test,
                "selection (ME)": f * self.args.subset}

    def run_update(self) -> None:
        self.update(self.net, self.pool, self.labelled, self.args.steps, self.generator)

    def run_update_gathered(self) -> None:
        """The same steps on one minibatch gathered once (no pool.z[batch] copy per step)."""
        rows = torch.as_tensor(self.labelled[: self.samples_per_step])
        x, y = self.pool[rows][:3], self.pool.y[rows]
        for _ in range(self.args.steps):
            train_step(self.net, self.update.optimizer, x, y, self.generator)

    def run_accuracy(self, batch: int) -> float:
        return accuracy(self.net, self.test, batch_size=batch)

    def select(self) -> int:
        return x_star(self.me.scores(self.net, self.context), self.args.subset, "ME")


def bf16_support() -> str | None:
    """Why bf16 autocast is not measured here (None: the CPU computes bf16 natively, AMX or AVX512-BF16)."""
    if {"amx_bf16", "avx512_bf16"} & machine.cpuinfo()[1]:
        return None
    capability = torch.backends.cpu.get_cpu_capability()
    return (f"skipped: this CPU has neither AMX nor AVX512-BF16 (torch reports {capability}), so bf16 runs in "
            "emulation and is slower than float32; float32 stays the default")


def cpu() -> str:
    """The header's CPU line: its model, the flags that decide float32 and bf16 speed, and its cores."""
    return f"CPU {machine.cpu()}, {os.cpu_count()} cores"


def row(name: str, seconds: float, flops: float | None, gflops: float) -> str:
    if flops is None:
        return f"| {name} | {1e3 * seconds:.1f} | | |"
    floor = flops / (gflops * 1e9)
    return f"| {name} | {1e3 * seconds:.1f} | {1e3 * floor:.1f} | {seconds / floor:.1f} |"


def table(title: str, rows: list[str]) -> None:
    print(f"\n{title}\n\n| part | ms per query | floor ms | ratio |\n|---|---:|---:|---:|")
    print("\n".join(rows))


def measure(args: argparse.Namespace, gflops: float, threads: int) -> None:
    torch.set_num_threads(threads)
    q = Query(args, dropout=0.5)
    flops = q.flops()
    update, test, select = median_times([q.run_update, lambda: q.run_accuracy(args.batch), q.select], args.repeats)
    table(f"One query, {threads} thread(s): |L| = {args.labelled}, {args.steps} steps of {q.samples_per_step}, "
          f"{args.test} test samples (B = {args.batch}), |U_s| = {args.subset}",
          [row("update", update, flops["update"], gflops), row("test accuracy", test, flops["test accuracy"], gflops),
           row("selection (ME)", select, flops["selection (ME)"], gflops),
           row("sum", update + test + select, sum(flops.values()), gflops)])


def helps(args: argparse.Namespace, gflops: float) -> None:
    torch.set_num_threads(args.threads)
    q = Query(args, dropout=0.5)
    flops = q.flops()
    batched, default, one = median_times([lambda: q.run_accuracy(args.batch), lambda: q.run_accuracy(256),
                                          lambda: q.run_accuracy(args.test)], args.repeats)
    same = bool(torch.equal(probabilities(q.net, q.test, args.batch).argmax(1),
                            probabilities(q.net, q.test, args.test).argmax(1)))
    table("Test accuracy: B at a time against one pass", [
        row(f"B = {args.batch} (the query loop)", batched, flops["test accuracy"], gflops),
        row("B = 256 (predict's default)", default, flops["test accuracy"], gflops),
        row(f"one pass of {args.test}", one, flops["test accuracy"], gflops)])
    print(f"\none pass and B = {args.batch} predict the same γ on every test sample: {'yes' if same else 'NO'}")

    plain = Query(args, dropout=0.0)
    works: list[Callable[[], object]] = [q.run_update, q.run_update_gathered, plain.run_update]

    def flushed() -> None:
        torch.set_flush_denormal(True)
        try:
            q.run_update()
        finally:
            torch.set_flush_denormal(False)

    works.append(flushed)
    loop, gathered, no_dropout, flush = median_times(works, args.repeats)
    table("The update's anatomy (same steps, same sizes)", [
        row("as the query loop runs it", loop, flops["update"], gflops),
        row("minibatch gathered once", gathered, flops["update"], gflops),
        row("no dropout (bench_networks.py's net)", no_dropout, flops["update"], gflops),
        row("denormals flushed to zero", flush, flops["update"], gflops)])

    reason = bf16_support()
    if reason is not None:
        print(f"\nbf16 autocast: {reason}.")
        return
    autocast: Callable[[], AbstractContextManager] = lambda: torch.autocast("cpu", dtype=torch.bfloat16)
    results = {}
    for name, context in (("float32", nullcontext), ("bf16 autocast", autocast)):
        with context():
            results[name] = (median_times([q.run_update, lambda: q.run_accuracy(args.batch), q.select], args.repeats),
                             q.select(), q.run_accuracy(args.batch))
    table("bf16 autocast against float32", [
        row(f"{part}, {name}", t, flops[part], gflops)
        for name, (times, _, _) in results.items() for part, t in zip(flops, times)])
    (_, x32, a32), (_, x16, a16) = results.values()
    print(f"\nbf16 drift: x* {'the same' if x32 == x16 else f'differs ({x32} vs {x16})'}, "
          f"test accuracy {a32:.4f} (float32) vs {a16:.4f} (bf16)")


def lockstep(args: argparse.Namespace, gflops: float, threads: int) -> None:
    """Per episode-query update and test pass of E episodes in lockstep (graspal.query.lockstep) beside one
    episode alone, and whether one stacked update leaves every network's weights as its update alone does."""
    torch.set_num_threads(threads)
    alone = Query(args, dropout=0.5)
    flops = alone.flops()
    config = QueryConfig(minibatch=args.minibatch, batch_size=args.batch)
    rows = [row("alone: update", *median_times([alone.run_update], args.repeats), flops["update"], gflops),
            row("alone: test accuracy", *median_times([lambda: alone.run_accuracy(args.batch)], args.repeats),
                flops["test accuracy"], gflops)]
    equal = []
    for e in args.episodes:
        networks = [ConvNet(alone.net.config, seed=k) for k in range(e)]
        learner = Lockstep(networks, config)
        pools, labelled = [alone.pool] * e, [alone.labelled] * e
        gens = [torch.Generator().manual_seed(k) for k in range(e)]
        update, test = median_times([lambda: learner.update(pools, labelled, args.steps, gens),
                                     lambda: learner.score([alone.test])], args.repeats)
        rows += [row(f"E = {e}: update, per episode", update / e, flops["update"], gflops),
                 row(f"E = {e}: test accuracy, per episode", test / e, flops["test accuracy"], gflops)]
        fresh = [ConvNet(alone.net.config, seed=k) for k in range(e)]
        Lockstep(fresh, config).update(pools, labelled, args.steps, [torch.Generator().manual_seed(k) for k in range(e)])
        single = ConvNet(alone.net.config, seed=e - 1)
        TorchUpdate(single, "adam", config.lr, args.minibatch)(single, alone.pool, alone.labelled, args.steps,
                                                               torch.Generator().manual_seed(e - 1))
        equal.append(f"E = {e}: {'yes' if all(torch.equal(a, b) for a, b in zip(single.state_dict().values(), fresh[-1].state_dict().values())) else 'NO'}")
    table(f"Episodes in lockstep, {threads} thread(s): per episode-query, the same sizes", rows)
    print(f"\nafter {args.steps} update steps, the last episode's weights equal its update alone to the last bit: "
          + ", ".join(equal))


def query_sizes(parser: argparse.ArgumentParser) -> None:
    """The sizes a motivator's selection runs at (000's by default): |U_s|, |U_e|, B and the depth image's."""
    parser.add_argument("--subset", type=int, default=200, help="|U_s|")
    parser.add_argument("--evaluation", type=int, default=64, help="|U_e|")
    parser.add_argument("--batch", type=int, default=128, help="B, forward batch size")
    parser.add_argument("--height", type=int, default=120, help="depth image height, px")
    parser.add_argument("--width", type=int, default=160, help="depth image width, px")


def arguments(description: str) -> argparse.ArgumentParser:
    """The sizes of one query (000's by default) and how to time it: this benchmark's options, and
    bench_clock.py's."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--threads", type=int, default=torch.get_num_threads(), help="torch intra-op threads")
    parser.add_argument("--repeats", type=int, default=5, help="timed calls per part (medians)")
    parser.add_argument("--labelled", type=int, default=200, help="|L| (past the minibatch: 128 of L per step)")
    parser.add_argument("--steps", type=int, default=10, help="update steps after each query")
    parser.add_argument("--minibatch", type=int, default=128, help="samples of L per update step")
    parser.add_argument("--test", type=int, default=1270, help="novel-object test samples")
    query_sizes(parser)
    parser.add_argument("--episodes", type=int, nargs="+", default=[1, 5, 10], help="E of the lockstep rows")
    parser.add_argument("--seconds", type=float, default=2.0, help="time for the matmul rate (10 windows)")
    return parser


def main() -> None:
    args = arguments(__doc__.splitlines()[0]).parse_args()
    rates = {}
    for threads in sorted({1, args.threads}):  # each thread count's floor at its own matmul rate
        torch.set_num_threads(threads)
        rates[threads] = max(matmul_gflops(args.seconds / 3) for _ in range(3))  # the peak: a shared VM dips
    torch.set_num_threads(args.threads)
    gflops = rates[args.threads]
    shown = ", ".join(f"{rate:.1f} GFLOP/s at {t} thread(s)" for t, rate in rates.items())
    print(f"torch {torch.__version__}, {args.threads} thread(s), load average {os.getloadavg()[0]:.2f}; "
          f"float32 matmul 1024×1024: {shown}; conv3 (dropout 0.5) on {args.height}×{args.width}, "
          f"{ConvNet(ConvNet.Config(input_height=args.height, input_width=args.width)).flops() / 1e6:.2f} "
          "MFLOP per forward")
    print(cpu())
    for threads, rate in rates.items():
        measure(args, rate, threads)
    for threads, rate in rates.items():
        lockstep(args, rate, threads)
    helps(args, gflops)
    print(f"\nfloor: FLOPs at the matmul rate of the same thread count (training samples 3× a forward); ratio = measured / floor. "
          f"Load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
