"""The query's clock leaves out the time its process was stopped (SIGSTOP, Ctrl-Z's SIGTSTP), and nothing else:
real processes, really stopped.

Run as a script (``python tests/test_clock.py DIR``) it is the episode the stop test stops: its motivator computes
for SCORING seconds of CPU at every query and says so first.
"""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import torch
from episode_process import launch

from graspal.core.artifacts import read_curve
from graspal.core.clock import GAP, TICK
from graspal.motivators.base import QueryContext

pytestmark = pytest.mark.alone  # each test times a child to a tick
STOP = 2.0  # seconds each test holds its process stopped
SCORING = 0.3  # CPU seconds of the stopped episode's motivator at each query
CHILD = textwrap.dedent("""
    import os, sys, time
    import torch
    from graspal.core.clock import CLOCK

    def compute(seconds):  # a torch loop on every thread it has, until its CPU time has passed
        end, x = time.process_time() + seconds, torch.randn(128, 128)
        while time.process_time() < end:
            x = (x @ x).tanh()

    clock, wall = CLOCK.now(), time.perf_counter()
    print("ready", flush=True)
    {work}
    print(CLOCK.now() - clock, time.perf_counter() - wall, CLOCK.stopped, flush=True)
""")


def timed(work: str, stop: signal.Signals | None, threads: int = 1) -> tuple[float, float, float, float]:
    """Run ``work`` in a child, stopped with ``stop`` for STOP seconds 0.3 s into it: the child's clock and wall
    seconds and stops seen, and the seconds the parent held it stopped."""
    env = {**os.environ, "OMP_NUM_THREADS": str(threads)}
    # a process group of its own: the kernel discards SIGTSTP sent to an orphaned group (as pytest's may be, run
    # from a script), where a shell's Ctrl-Z reaches its foreground group
    child = subprocess.Popen([sys.executable, "-c", CHILD.format(work=work)], stdout=subprocess.PIPE, text=True,
                             env=env, process_group=0)
    assert child.stdout is not None and child.stdout.readline().strip() == "ready"
    held = 0.0
    if stop is not None:
        time.sleep(0.3)
        child.send_signal(stop)
        start = time.perf_counter()
        time.sleep(STOP)
        held = time.perf_counter() - start
        child.send_signal(signal.SIGCONT)
    out, _ = child.communicate(timeout=120)
    assert child.returncode == 0
    clock, wall, stopped = map(float, out.split())
    return clock, wall, stopped, held


@pytest.mark.parametrize(("stop", "threads"), [(signal.SIGSTOP, 1), (signal.SIGTSTP, 2)],
                         ids=["SIGSTOP-1-thread", "SIGTSTP-2-threads"])
def test_a_stop_in_the_midst_of_computing_is_left_out(stop: signal.Signals, threads: int) -> None:
    clock, wall, stopped, held = timed(f"compute({threads})", stop, threads)  # a second of wall time or more
    assert wall > held + 0.3  # the child was stopped while it computed
    assert abs((wall - clock) - held) < TICK + 0.05, (clock, wall, held)
    assert stopped == pytest.approx(wall - clock, abs=1e-3)


def test_a_stop_while_asleep_is_left_out_and_sleep_is_not() -> None:
    clock, wall, stopped, held = timed("time.sleep(1.0); compute(0.2); time.sleep(1.0)", signal.SIGSTOP)
    assert abs((wall - clock) - held) < TICK + 0.05, (clock, wall, held)
    # what it slept counts, as a wait on a robot or a device does: at least the sleep after the stop (a sleep's end
    # is a moment on the wall clock, so the stop used up the rest of the first one)
    assert clock > 1.0 + 0.2


@pytest.mark.parametrize("work", ["compute(1.5)", "time.sleep(1.5)", "compute(0.5); time.sleep(0.5); compute(0.5)"],
                         ids=["computing", "asleep", "both"])
def test_a_process_never_stopped_reads_the_wall_clock(work: str) -> None:
    clock, wall, stopped, _ = timed(work, None, threads=2)
    assert stopped == 0.0 and clock == pytest.approx(wall, abs=0.01)


def test_a_forked_child_starts_a_heartbeat_of_its_own_and_keeps_the_stops_seen() -> None:
    clock, wall, stopped, held = timed(textwrap.dedent("""
        compute(1.0)  # stopped in here
        seen = CLOCK.stopped
        pid = os.fork()
        if pid == 0:  # the child: no heartbeat inherited, its own CPU time, the parent's stops kept
            import threading
            start = CLOCK.now()
            beats = [t for t in threading.enumerate() if t.name == "graspal-clock"]
            compute(0.2)
            os._exit(0 if len(beats) == 1 and CLOCK.stopped == seen and CLOCK.now() - start > 0.15 else 1)
        assert os.waitpid(pid, 0)[1] == 0
    """), signal.SIGSTOP)
    assert stopped > 0 and abs((wall - clock) - held) < TICK + 0.05, (clock, wall, held)


def test_gaps_are_told_apart_from_ticks() -> None:
    assert GAP > 5 * TICK  # a heartbeat late by a few ticks is not a stop


class Slow:
    """A motivator that computes for SCORING seconds of CPU, saying so first, and then picks U_s's first row."""

    subset = True

    def scores(self, network: torch.nn.Module, context: QueryContext) -> torch.Tensor:
        print("scoring", flush=True)
        end, x = time.process_time() + SCORING, torch.randn(64, 64)
        while time.process_time() < end:
            x = (x @ x).tanh()
        return -torch.arange(len(context.candidates.index), dtype=torch.float32)


def test_a_query_stopped_as_its_motivator_scores_records_only_the_scoring(tmp_path: Path) -> None:
    """The query loop's CT (selection_s, 000 Table II) and the update's time beside it, with a stop in a query."""
    proc = launch(__file__, tmp_path)
    assert proc.stdout is not None
    scorings = (line for line in proc.stdout if line.startswith("scoring"))
    next(scorings), next(scorings)  # stopped in the second query, as its motivator computes
    time.sleep(SCORING / 3)
    proc.send_signal(signal.SIGSTOP)
    time.sleep(STOP)
    proc.send_signal(signal.SIGCONT)
    proc.communicate(timeout=120)
    assert proc.returncode == 0
    rows = read_curve(tmp_path)[1:]
    assert len(rows) == 6
    scoring = [r.selection_s for r in rows]  # SCORING of CPU each, more on a busy machine: the stopped one too
    assert min(scoring) >= SCORING - TICK - 0.03 and max(scoring) - min(scoring) < STOP / 4, scoring
    assert all(r.update_s < 1.0 and r.robot_s < 1.0 for r in rows)


def episode(directory: Path) -> None:
    from test_motivators import TinyNetwork
    from test_query import SMALL, TEST, TRAIN

    from graspal.query.loop import run_episode

    run_episode(TinyNetwork(seed=1), Slow(), TRAIN, TEST, dataclasses.replace(SMALL, budget=16), 3, directory)


if __name__ == "__main__":
    episode(Path(sys.argv[1]))
