"""Each benchmark runs and prints its table: a script nobody runs stops working unnoticed."""

from __future__ import annotations

import csv
import re
import subprocess
import sys
from pathlib import Path

from conftest import REPO
from graspal.app.report.ct import read_ct
from graspal.core import machine


def test_the_motivator_benchmark_prints_its_table() -> None:
    out = subprocess.run([sys.executable, str(REPO / "benchmarks" / "bench_motivators.py"), "--motivators", "me",
                          "medo", "random", "--repeats", "1", "--threads", "1"],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    rows = [line for line in out.splitlines() if line.startswith("| ") and not line.startswith("| motivator")]
    assert [row.split(" | ")[0] for row in rows] == ["| ME", "| MEDO", "| Random"]
    assert all(row.split(" | ")[6] == "yes" for row in rows)  # the same x* as the reference
    assert rows[2].split(" | ")[3] == "same scorer"


def test_the_motivator_benchmark_writes_the_ct_file_the_report_reads(tmp_path: Path) -> None:
    """At tiny sizes: one row per motivator option, named as the report names it, each with its sizes and CPU."""
    path = tmp_path / "ct.csv"
    out = subprocess.run([sys.executable, str(REPO / "benchmarks" / "bench_motivators.py"), "--motivators", "me",
                          "ee lookahead=head", "random", "--repeats", "1", "--slow-repeats", "1", "--threads", "1",
                          "--subset", "4", "--evaluation", "2", "--batch", "4", "--passes", "2", "--samples", "2",
                          "--height", "60", "--width", "80", "--csv", str(path)],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    rows = [line.split(" | ") for line in out.splitlines() if line.startswith("| ") and "reference" not in line]
    assert [row[0] for row in rows] == ["| ME", "| EE, lookahead=head", "| Random"]  # the table as before
    with path.open(newline="") as f:
        written = list(csv.DictReader(f))
    assert [r["motivator"] for r in written] == ["me", "ee lookahead=head", "random"]
    cpu = machine.cpu()
    assert f"CPU {cpu}, " in out  # the header's CPU, as the file records it
    assert {(r["subset"], r["evaluation"], r["batch"], r["passes"], r["samples"], r["height"], r["width"],
             r["threads"], r["cpu"]) for r in written} == {("4", "2", "4", "2", "2", "60", "80", "1", cpu)}
    for row, r in zip(rows, written):  # the table's medians, at full precision
        assert f"{float(r['reference_s']):.4f}" == row[1] and f"{float(r['fast_s']):.4f}" == row[2]
    ct = read_ct(path)
    assert ct.seconds == {r["motivator"]: float(r["reference_s"]) for r in written}
    assert ct.seconds["ee lookahead=head"] > ct.seconds["me"] > 0
    assert ct.measured_on == f"{cpu}, 1 torch thread(s), |U_s| = 4, |U_e| = 2, B = 4, N = 2, N_ε = 2, 60×80 depth"


def test_the_query_benchmark_prints_each_part_beside_its_floor() -> None:
    out = subprocess.run([sys.executable, str(REPO / "benchmarks" / "bench_query.py"), "--threads", "1",
                          "--repeats", "1", "--labelled", "20", "--minibatch", "16", "--steps", "2", "--test", "40", "--subset", "16",
                          "--evaluation", "4", "--batch", "16", "--height", "60", "--width", "80", "--seconds", "0.1",
                          "--episodes", "1", "3"],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    rows = [line.split(" | ") for line in out.splitlines() if line.startswith("| ") and not line.startswith("| part")]
    assert [r[0] for r in rows[:4]] == ["| update", "| test accuracy", "| selection (ME)", "| sum"]
    assert all(float(r[1]) > 0 and float(r[2]) > 0 and float(r[3].rstrip(" |")) > 0 for r in rows)
    assert "| denormals flushed to zero" in out and "| one pass of 40" in out
    assert "predict the same γ on every test sample: yes" in out
    assert "bf16 autocast: skipped: this CPU has neither AMX nor AVX512-BF16" in out or "bf16 drift: x*" in out
    assert "CPU " in out.splitlines()[1]  # the CPU model and its flags in the header
    names = [r[0] for r in rows]
    for e in (1, 3):  # episodes in lockstep, per episode-query, beside one alone
        assert f"| E = {e}: update, per episode" in names and f"| E = {e}: test accuracy, per episode" in names
    assert "| alone: update" in names
    assert "equal its update alone to the last bit: E = 1: yes, E = 3: yes" in out  # one thread: bitwise


def test_the_clock_benchmark_prints_each_part_with_the_heartbeat_stopped_and_beating() -> None:
    out = subprocess.run([sys.executable, str(REPO / "benchmarks" / "bench_clock.py"), "--threads", "1",
                          "--repeats", "1", "--labelled", "20", "--minibatch", "16", "--steps", "2", "--test", "40",
                          "--subset", "16", "--evaluation", "4", "--batch", "16", "--height", "60", "--width", "80"],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    rows = [line.split(" | ") for line in out.splitlines() if line.startswith("| ") and not line.startswith("| part")]
    assert [r[0] for r in rows] == ["| update", "| test accuracy", "| selection (ME)"]
    for r in rows:
        off, on, ratio = float(r[1]), float(r[2]), float(r[3].rstrip(" |"))
        assert off > 0 and on > 0  # the ratio is of the times before they were rounded to 0.05 ms either way
        assert abs(ratio - on / off) <= 0.0005 + 0.05 * (1 / off + on / off**2)
    assert re.search(r"The heartbeat's own CPU while the process sleeps: \d+\.\d\d ms a second", out)


def test_the_train_benchmark_prints_the_fit_to_step_ratio() -> None:
    out = subprocess.run([sys.executable, str(REPO / "benchmarks" / "bench_train.py"), "--epochs", "1", "--trials", "4",
                          "--frames", "4", "--repeats", "1", "--seconds", "0.2", "--windows", "1", "--threads", "1"],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    rows = [line.split(" | ") for line in out.splitlines() if line.startswith("| conv")]
    assert [row[0] for row in rows] == ["| conv1", "| conv3", "| conv3+probes"]
    assert all(row[1] == "16" and row[2] == "4" and float(row[6].rstrip(" |")) > 0 for row in rows)


def test_the_help_benchmark_prints_each_help_beside_its_floors() -> None:
    out = subprocess.run([sys.executable, str(REPO / "benchmarks" / "bench_help.py"), "--repeats", "1"],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    rows = [line.split(" | ") for line in out.splitlines() if line.startswith("| ") and not line.startswith("| command")]
    assert [r[0] for r in rows] == ["| python -c pass", "| Hydra compose, one key", "| graspal --help",
                                    "| graspal report --help", "| graspal evaluate --help",
                                    "| graspal learnability --help"]
    assert all(float(r[1]) > 0 and r[4].rstrip(" |") in {"yes", "NO"} for r in rows)
    assert rows[0][2] == "1.0" and rows[1][3] == "1.00"  # each floor against itself
