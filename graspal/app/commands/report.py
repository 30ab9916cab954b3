"""`graspal report DIR [DIR …] [--out OUT] [--query-time T …] [--test paired] [--count-update] [--ct FILE]`: a
report over recorded runs."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from graspal.evaluation.significance import TESTS


def main(argv: list[str]) -> int:
    """Write the report of the given run or multirun directories; return the exit status."""
    parser = argparse.ArgumentParser(prog="graspal report", description=__doc__)
    parser.add_argument("dirs", nargs="+", type=Path, help="run directories or multirun directories")
    parser.add_argument("--out", type=Path, help="output directory (default: DIR/report for one DIR)")
    parser.add_argument("--query-time", type=float, action="append", dest="query_times",
                        help="t of Q_t in seconds, repeatable (default: 30 and 1, as Takahashi et al. 2018)")
    parser.add_argument("--test", choices=TESTS, default="unpaired",
                        help="Table I's test: Takahashi et al. 2018's unpaired randomization test (default) or "
                             "the paired sign-flip "
                             "test over episodes that share a seed")
    parser.add_argument("--count-update", action="store_true",
                        help="Q_t adds the network's update to CT (settings named Q_t+update; not Takahashi et "
                             "al. 2018's Q_t)")
    parser.add_argument("--ct", type=Path, metavar="FILE",
                        help="CT on the Q_t axes and in Table II: each motivator's reference implementation's, from "
                             "FILE (benchmarks/bench_motivators.py --csv), on every query in place of the CT each "
                             "episode measured (default: the measured)")
    args = parser.parse_args(argv)
    missing = [str(d) for d in args.dirs if not d.is_dir()]
    if missing:
        print(f"graspal report: not a directory: {', '.join(missing)}", file=sys.stderr)
        return 2
    if args.out is None and len(args.dirs) > 1:
        print("graspal report: several directories need --out OUT", file=sys.stderr)
        return 2
    out = args.out or args.dirs[0] / "report"
    times = args.query_times or [30.0, 1.0]
    bad = [t for t in times if not (math.isfinite(t) and t >= 0)]
    if bad:
        print(f"graspal report: --query-time {bad[0]}: expected finite non-negative seconds", file=sys.stderr)
        return 2
    from graspal.app.report.writer import write_report  # matplotlib: loaded once the arguments are checked

    path = write_report(args.dirs, out, times, test=args.test, count_update=args.count_update, ct=args.ct)
    print(f"graspal report: {path} (and {path.with_suffix('.html').name}, figures and CSVs beside it)")
    return 0
