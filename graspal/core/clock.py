"""The clock of a query's measured times (000 Table II: CT, and the update beside it; ALBL's arm costs c_j):
wall-clock seconds less the time this process spent stopped (SIGSTOP, or Ctrl-Z in a shell), in which no
motivator computed anything.

A heartbeat thread reads the wall clock and the process's CPU time every ``TICK`` seconds. A gap of more than
``GAP`` between two readings in which the process used under a quarter of the gap in CPU time is a stop:
while a process is stopped none of its threads runs, so no CPU time passes. (A process that computes while
its heartbeat is late uses CPU time all the while; one that sleeps or waits on a device keeps beating.) The
gap, less one tick, is taken off every later reading, so a timed interval with a stop in it reads within about a
tick of the time it ran (the heartbeat's last reading before the stop, and its first after, are that far off).
Time the whole machine spends suspended is not counted by ``time.perf_counter`` (Linux: CLOCK_MONOTONIC)
in the first place. What would read as a stop is a call that waits for over ``GAP`` holding Python's GIL (so no
heartbeat) and using no CPU: CUDA's default wait for a device spins (using CPU), recent torch releases the GIL
in ``torch.cuda.synchronize``, and Python releases it in its sleeps and its reads.
"""

from __future__ import annotations

import os
import threading
import time

import torch

TICK = 0.02  # seconds between heartbeats
GAP = 0.25  # a longer gap between readings, with the process all but idle in CPU time, is a stop


class Clock:
    """Seconds that pass while this process runs (or waits), not while it is stopped."""

    def __init__(self) -> None:
        self.stopped = 0.0  # seconds of stops seen so far
        self.forked()

    def forked(self) -> None:
        """No heartbeat yet: as the clock is made, and in a forked child, which has no heartbeat thread, CPU time
        of its own and perhaps a lock that was held as it forked (the stops seen so far stand)."""
        self._lock = threading.Lock()
        self._wall, self._cpu = time.perf_counter(), time.process_time()
        self._halt, self._beating = threading.Event(), False

    def now(self) -> float:
        """time.perf_counter less every stop seen so far (the heartbeat starts with the first reading)."""
        if not self._beating:
            with self._lock:
                start, self._beating = not self._beating, True
                if start:  # no heartbeat saw the time since the last reading: it is not a gap
                    self._wall, self._cpu = time.perf_counter(), time.process_time()
                    threading.Thread(target=self._beat, args=(self._halt,), name="graspal-clock", daemon=True).start()
        return self._read()

    def halt(self) -> None:
        """Stop the heartbeat; the next reading starts another (benchmarks/bench_clock.py: what it costs)."""
        with self._lock:
            self._halt.set()
            self._halt, self._beating = threading.Event(), False

    def _read(self) -> float:
        with self._lock:
            wall, cpu = time.perf_counter(), time.process_time()
            gap = wall - self._wall
            if gap > GAP and cpu - self._cpu < gap / 4:
                self.stopped += gap - TICK
            self._wall, self._cpu = wall, cpu
            return wall - self.stopped

    def _beat(self, halt: threading.Event) -> None:
        while not halt.wait(TICK):
            self._read()


CLOCK = Clock()
os.register_at_fork(after_in_child=CLOCK.forked)


def device_clock(device: torch.device) -> float:
    """:data:`CLOCK`'s seconds once the device's queued work is done (CUDA runs asynchronously)."""
    if device.type == "cuda":
        torch.cuda.synchronize(device)
    return CLOCK.now()
