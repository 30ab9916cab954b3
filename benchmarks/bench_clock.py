"""What the query's clock costs (graspal.core.clock): each part of one query at 000's sizes (bench_query.py's
Query) with the clock's heartbeat beating, against the same part with it stopped, timed in alternation in one
process; and the heartbeat's own CPU time while the process sleeps.

The heartbeat wakes every TICK seconds to read the wall clock and the process's CPU time; its cost is that
reading, the thread switch, and Python's GIL handed to it from a main thread running Python code (torch's
kernels run without the GIL). Target: every ratio 1.00 within the run's noise.

    python benchmarks/bench_clock.py [--threads 1] [--repeats 5] [bench_query.py's sizes]
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).parent))
from bench_query import Query, arguments, cpu, median_times  # noqa: E402  (one query's parts, at the same sizes)

from graspal.core.clock import CLOCK, TICK  # noqa: E402

ASLEEP = 2.0  # seconds the process sleeps while its heartbeat's CPU time is measured


def beating(work: Callable[[], object]) -> Callable[[], object]:
    """``work`` with the heartbeat beating (started before the timer does)."""
    def timed() -> object:
        CLOCK.now()
        return work()
    return timed


def stopped(work: Callable[[], object]) -> Callable[[], object]:
    """``work`` with the heartbeat stopped."""
    def timed() -> object:
        CLOCK.halt()
        return work()
    return timed


def heartbeat_cpu() -> float:
    """CPU seconds a second that the heartbeat takes while the process sleeps."""
    CLOCK.halt()
    start = time.process_time()
    time.sleep(ASLEEP)
    idle = time.process_time() - start
    CLOCK.now()
    start = time.process_time()
    time.sleep(ASLEEP)
    return (time.process_time() - start - idle) / ASLEEP


def main() -> None:
    args = arguments(__doc__.splitlines()[0]).parse_args()
    torch.set_num_threads(args.threads)
    q = Query(args, dropout=0.5)
    parts = {"update": q.run_update, "test accuracy": lambda: q.run_accuracy(args.batch), "selection (ME)": q.select}
    works = [variant(work) for work in parts.values() for variant in (stopped, beating)]
    times = median_times(works, args.repeats)
    print(f"torch {torch.__version__}, {args.threads} thread(s), load average {os.getloadavg()[0]:.2f}; {cpu()}")
    print(f"One query's parts, median of {args.repeats} calls each, the heartbeat (every {1e3 * TICK:.0f} ms) stopped"
          " and beating in alternation")
    print("| part | ms, heartbeat stopped | ms, beating | beating / stopped |")
    print("|---|---:|---:|---:|")
    for k, name in enumerate(parts):
        off, on = times[2 * k], times[2 * k + 1]
        print(f"| {name} | {1e3 * off:.1f} | {1e3 * on:.1f} | {on / off:.3f} |")
    print(f"\nThe heartbeat's own CPU while the process sleeps: {1e3 * heartbeat_cpu():.2f} ms a second")


if __name__ == "__main__":
    main()
