"""How long each ``graspal [subcommand] --help`` takes, in CPU seconds, against the interpreter's start-up and
against composing a config with Hydra, both measured in the same run.

``graspal --help`` composes the whole config (Hydra) after loading every stage's and plugin's option
schemas; a subcommand's help loads neither Hydra nor torch. The target is under 1 s of CPU for each. Every
command runs as a fresh process ``--repeats`` times after one untimed warm-up run (which writes the
bytecode caches a fresh clone lacks); the table gives the median.

    python benchmarks/bench_help.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import resource
import statistics
import subprocess
import sys
import tempfile

from graspal.app.help import SUBCOMMANDS

TARGET = 1.0  # CPU seconds a help may take
# The floors: Python alone, and Hydra composing a one-key config (what any Hydra app pays before its own work).
INTERPRETER = ["-c", "pass"]
HYDRA = ["-c", "from hydra import compose, initialize_config_dir\nimport tempfile\n"
               "with initialize_config_dir(config_dir=tempfile.mkdtemp(), version_base='1.3'):\n"
               "    compose(overrides=['+x=1'])"]


def cpu_seconds(args: list[str], cwd: str) -> float:
    """CPU seconds (user + system) of one ``python args`` process, which must succeed."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sys.executable, *args], cwd=cwd, check=True, capture_output=True, timeout=120)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime


def median_seconds(args: list[str], repeats: int, cwd: str) -> float:
    """The median CPU seconds of ``repeats`` runs, after one untimed warm-up run."""
    cpu_seconds(args, cwd)
    return statistics.median(cpu_seconds(args, cwd) for _ in range(repeats))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="timed runs per command (default: 5)")
    args = parser.parse_args()

    cwd = tempfile.mkdtemp(prefix="bench_help_")  # a help writes nothing; an empty directory shows if it did
    python = median_seconds(INTERPRETER, args.repeats, cwd)
    hydra = median_seconds(HYDRA, args.repeats, cwd)
    rows = [("python -c pass", python), ("Hydra compose, one key", hydra)]
    rows += [(f"graspal {name} --help".replace("  ", " "),
              median_seconds(["-m", "graspal", *([name] if name else []), "--help"], args.repeats, cwd))
             for name in ["", *SUBCOMMANDS]]
    print(f"CPU seconds, median of {args.repeats} runs each; target under {TARGET:.1f} s")
    print("| command | CPU s | / python | / Hydra compose | under target |")
    print("|---|---|---|---|---|")
    for name, seconds in rows:
        print(f"| {name} | {seconds:.3f} | {seconds / python:.1f} | {seconds / hydra:.2f} | "
              f"{'yes' if seconds < TARGET else 'NO'} |")


if __name__ == "__main__":
    main()
