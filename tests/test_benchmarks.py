"""The motivator benchmark runs and prints its table: a script nobody runs stops working unnoticed."""

from __future__ import annotations

import subprocess
import sys

from conftest import REPO


def test_the_motivator_benchmark_prints_its_table() -> None:
    out = subprocess.run([sys.executable, str(REPO / "benchmarks" / "bench_motivators.py"), "--only", "ME", "MEDO",
                          "Random", "--repeats", "1", "--threads", "1"],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    rows = [line for line in out.splitlines() if line.startswith("| ") and not line.startswith("| motivator")]
    assert [row.split(" | ")[0] for row in rows] == ["| ME", "| MEDO", "| Random"]
    assert all(row.split(" | ")[6] == "yes" for row in rows)  # the same x* as the reference
    assert rows[2].split(" | ")[3] == "same scorer"
