"""Per-query selection time of every motivator, reference against fast, at 000's sizes (§IV-D).

ConvNet conv3 with dropout on 120×160 depth, |U_s| = 200, N = 30, N_ε = 30, |U_e| = 64, B = 128,
Adam at 1e-4 with M_G = 1 (each size an option). Rows are named as the report names motivator options
(``me``, ``ee lookahead=head``); ``--motivators`` picks them. Each scorer runs on a fresh copy of the
same context (the same generator seed), once to warm up and then ``--repeats`` times, reference, fast and fast ME in alternation; the
table gives medians of wall time, the reference's time over the fast one's (also in CPU time, which
other processes on a shared machine disturb less), the fast time over fast ME's of the same
alternation (a shared machine's speed drifts between rows), and whether both chose the same x* (with
the largest score difference). Other processes only ever slow a repeat down, hence medians and
alternation; the load average is printed with the table. Below it: the floor of
lookahead=full, 2·|U_s| forwards of U_e through the network without grad, which no implementation of
000's full look-ahead can go under.

``--csv FILE`` also writes each row's median wall seconds, reference and fast, with the sizes, the CPU and
the thread count (graspal.app.report.ct): ``graspal report --ct FILE`` puts the reference's on the Q_t axes
and in Table II, as the literal implementations of 000's equations cost.

    python benchmarks/bench_motivators.py [--threads 2] [--repeats 5] [--slow-repeats 3] [--motivators me …]
        [--csv FILE]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).parent))
from bench_query import cpu, query_sizes  # noqa: E402  (the query benchmark's CPU line and sizes)

from graspal.app.report.ct import write_ct  # noqa: E402
from graspal.core import machine  # noqa: E402
from graspal.core.pool import Candidates  # noqa: E402
from graspal.motivators import fast, fast_lookahead, reference  # noqa: E402
from graspal.motivators.base import QueryContext, UpdateRule  # noqa: E402
from graspal.networks.conv import ConvNet  # noqa: E402

Scorer = Callable[[ConvNet, QueryContext], torch.Tensor]

RADIUS = [0.03] * 7  # r_i
NAMES = {"me": "ME", "medo": "MEDO", "mein": "MEIN", "ee": "EE", "hybrid": "Hybrid", "ee lookahead=head":
         "EE, lookahead=head", "hybrid lookahead=head": "Hybrid, lookahead=head", "random": "Random"}  # the table's
SLOW = {"ee", "hybrid", "ee lookahead=head", "hybrid lookahead=head"}  # references of seconds per query


def motivators(passes: int, samples: int) -> dict[str, tuple[Scorer, Scorer]]:
    """Each motivator option, as the report names it: (reference, fast), MEDO at N = ``passes``, MEIN at
    N_ε = ``samples``."""
    return {
        "me": (reference.max_entropy, fast.max_entropy),
        "medo": (partial(reference.mc_dropout, passes=passes), partial(fast.mc_dropout, passes=passes)),
        "mein": (partial(reference.input_noise, samples=samples, radius=RADIUS),
                 partial(fast.input_noise, samples=samples, radius=RADIUS)),
        "ee": (reference.expected_error, fast_lookahead.expected_error),
        "hybrid": (reference.hybrid, fast_lookahead.hybrid),
        "ee lookahead=head": (partial(reference.expected_error, lookahead="head"),
                              partial(fast_lookahead.expected_error, lookahead="head")),
        "hybrid lookahead=head": (partial(reference.hybrid, lookahead="head"),
                                  partial(fast_lookahead.hybrid, lookahead="head")),
        "random": (reference.uniform, fast.uniform),
    }


def context_factory(net: ConvNet, subset: int, evaluation: int, batch: int, seed: int) -> Callable[[], QueryContext]:
    """A function returning the same query context (fresh generator) at every call."""
    gen = torch.Generator().manual_seed(seed)
    n = subset + evaluation
    z = 0.5 + 2.0 * torch.rand(n, *net.input_size, generator=gen)
    z[torch.rand(z.shape, generator=gen) < 0.02] = float("nan")
    g = torch.tensor(net.config.goal_offset).expand(n, 7) + 0.05 * torch.randn(n, 7, generator=gen)
    s = 0.3 * torch.rand(n, 1, generator=gen)
    order = torch.randperm(n, generator=gen)
    u_s, u_e = Candidates(z, g, s, order[:subset]), Candidates(z, g, s, order[subset:])
    rule = UpdateRule(optimizer="adam", lr=1e-4, steps=1)
    return lambda: QueryContext(u_s, u_e, rule, batch, torch.Generator().manual_seed(seed + 1))


def timed(scorer: Scorer, net: ConvNet, make: Callable[[], QueryContext]) -> tuple[float, float]:
    """(wall, CPU) seconds of one call on a fresh context."""
    context = make()
    wall, cpu = time.perf_counter(), time.process_time()
    scorer(net, context)
    return time.perf_counter() - wall, time.process_time() - cpu


def side_by_side(ref: Scorer, quick: Scorer, net: ConvNet, make: Callable[[], QueryContext], ref_repeats: int,
                 repeats: int) -> tuple[list[tuple[float, float]], torch.Tensor, torch.Tensor]:
    """Median (wall, CPU) seconds of the reference, the fast scorer and fast ME, timed in alternation after
    a warm-up each, and the scores of the reference and the fast scorer."""
    s_ref, s_fast = ref(net, make()), quick(net, make())
    baseline = fast.max_entropy
    baseline(net, make())
    times: list[list[tuple[float, float]]] = [[], [], []]
    for k in range(max(ref_repeats, repeats)):
        for scorer, into, count in ((ref, times[0], ref_repeats), (quick, times[1], repeats),
                                    (baseline, times[2], repeats)):
            if k < count:
                into.append(timed(scorer, net, make))
    return [tuple(statistics.median(column) for column in zip(*t)) for t in times], s_ref, s_fast


def full_floor(net: ConvNet, context: QueryContext) -> float:
    """Seconds of the forwards that 000's full look-ahead cannot avoid: U_e through each of the 2·|U_s|
    updated networks (here all through the one network, eval mode, no grad)."""
    z, g, s = context.evaluation.batch(torch.arange(len(context.evaluation)))
    with torch.no_grad():
        net.eval()
        net(z, g, s)
        start = time.perf_counter()
        for _ in range(2 * len(context.candidates)):
            net(z, g, s)
    return time.perf_counter() - start


def arguments() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2, help="torch intra-op threads")
    parser.add_argument("--repeats", type=int, default=5, help="timed calls per fast scorer and per fast reference")
    parser.add_argument("--slow-repeats", type=int, default=3, help="timed calls per EE/Hybrid reference")
    parser.add_argument("--dropout", type=float, default=0.5, help="p of ConvNet's dropout layer")
    parser.add_argument("--motivators", nargs="+", default=list(NAMES), choices=list(NAMES), metavar="OPTION",
                        help=f"motivator options to measure, as the report names them ({', '.join(NAMES)})")
    query_sizes(parser)
    parser.add_argument("--passes", type=int, default=30, help="N, MEDO's dropout passes")
    parser.add_argument("--samples", type=int, default=30, help="N_ε, MEIN's noise draws")
    parser.add_argument("--csv", type=Path, metavar="FILE",
                        help="also write each row's median seconds, reference and fast, for graspal report --ct FILE")
    args = parser.parse_args()
    if args.csv is not None and not args.csv.absolute().parent.is_dir():
        parser.error(f"--csv {args.csv}: no directory {args.csv.absolute().parent} to write it in")
    return args


def csv_rows(args: argparse.Namespace, rows: list[tuple]) -> list[dict[str, object]]:
    """The --csv file's rows (graspal.app.report.ct.COLUMNS): median wall seconds and what they were measured at."""
    measured_at = {"subset": args.subset, "evaluation": args.evaluation, "batch": args.batch, "passes": args.passes,
                   "samples": args.samples, "height": args.height, "width": args.width, "dropout": args.dropout,
                   "threads": torch.get_num_threads(), "cpu": machine.cpu(), "torch": torch.__version__}
    return [{"motivator": name, "reference_s": t_ref[0], "fast_s": t_fast[0],
             "reference_repeats": args.slow_repeats if name in SLOW else args.repeats, "fast_repeats": args.repeats,
             **measured_at} for name, t_ref, t_fast, *_ in rows]


def main() -> None:
    args = arguments()
    torch.set_num_threads(args.threads)
    scorers = motivators(args.passes, args.samples)
    net = ConvNet(ConvNet.Config(conv_layers=3, dropout=args.dropout, input_height=args.height,
                                 input_width=args.width), seed=0)
    make = context_factory(net, subset=args.subset, evaluation=args.evaluation, batch=args.batch, seed=1)
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads; conv3 (dropout {args.dropout}) on "
          f"{args.height}×{args.width}, |U_s| = {args.subset}, N = {args.passes}, N_ε = {args.samples}, "
          f"|U_e| = {args.evaluation}, B = {args.batch}, Adam 1e-4, M_G = 1")
    print(cpu())
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    rows = []
    for name in args.motivators:
        ref, quick = scorers[name]
        (t_ref, t_fast, t_me), s_ref, s_fast = side_by_side(ref, quick, net, make,
                                                            args.slow_repeats if name in SLOW else args.repeats,
                                                            args.repeats)
        same = int(torch.argmax(s_ref)) == int(torch.argmax(s_fast))
        rows.append((name, t_ref, t_fast, t_me, same, float((s_ref - s_fast).abs().max())))
        print(f"measured {NAMES[name]}: reference {t_ref[0]:.4f} s, fast {t_fast[0]:.4f} s per query "
              f"({len(rows)}/{len(args.motivators)})", file=sys.stderr, flush=True)
    print("\n| motivator | reference s/query | fast s/query | reference / fast | fast / ME (fast) | "
          "reference / fast, CPU time | same x* | max |Δscore| |")
    print("|---|---:|---:|---:|---:|---:|:---:|---:|")
    for name, t_ref, t_fast, t_me, same, diff in rows:
        one = scorers[name][0] is scorers[name][1]  # Random: one draw, one scorer for both
        ratio, cpu_ratio = ("same scorer",) * 2 if one else (f"{t_ref[0] / t_fast[0]:.1f}×",
                                                              f"{t_ref[1] / t_fast[1]:.1f}×")
        print(f"| {NAMES[name]} | {t_ref[0]:.4f} | {t_fast[0]:.4f} | {ratio} | {t_fast[0] / t_me[0]:.2f} | "
              f"{cpu_ratio} | {'yes' if same else 'NO'} | {diff:.1e} |")
    full = next((t[0] for name, _, t, _, _, _ in rows if name == "ee"), None)
    if full is not None:
        floor = full_floor(net, make())
        print(f"\nfloor of lookahead=full (2·|U_s| = {2 * args.subset} no-grad forwards of U_e): {floor:.3f} s; "
              f"fast EE, lookahead=full: {full:.3f} s = {full / floor:.2f}× the floor")
    print(f"\nload average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    if args.csv is not None:
        print(f"CT per motivator: {write_ct(args.csv, csv_rows(args, rows))}")


if __name__ == "__main__":
    main()
