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


def test_the_train_benchmark_prints_the_fit_to_step_ratio() -> None:
    out = subprocess.run([sys.executable, str(REPO / "benchmarks" / "bench_train.py"), "--epochs", "1", "--trials", "4",
                          "--frames", "4", "--repeats", "1", "--seconds", "0.2", "--threads", "1"],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    rows = [line.split(" | ") for line in out.splitlines() if line.startswith("| conv")]
    assert [row[0] for row in rows] == ["| conv1", "| conv3", "| conv3+probes"]
    assert all(row[1] == "16" and row[2] == "4" and float(row[6].rstrip(" |")) > 0 for row in rows)
