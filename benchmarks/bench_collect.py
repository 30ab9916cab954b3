"""Collection speed of the pybullet backend: trials per hour per core against its physics floor.

One trial is what the collect stage does per trial: ``new_scene`` (a reset world, objects, settling,
snapshot, the observation's depth), ``sample_goal`` and ``execute`` of GRASP closed-loop (the control
law, depth frames at 10 Hz plus state changes, traces, contacts). The physics floor is the wall time
spent inside those same trials' ``stepSimulation`` calls, timed around each call in the same run:
what the trials would cost with no control, rendering or recording. Then the same loop in 1 and in 2
worker processes (multiprocessing, spawn, one BulletClient per process), started together behind a
barrier; the ratio says how well collection scales over the machine's cores.

    python benchmarks/bench_collect.py [--trials 60] [--workers 2]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import time

import numpy as np

HOUR = 3600.0


def run(worker: int, trials: int, barrier=None) -> tuple[int, float, float]:
    """``trials`` collect trials in this process: (trials, loop seconds, seconds inside stepSimulation)."""
    from graspal.backends.pybullet.backend import PybulletBackend
    from graspal.control.programs import Grasp

    backend = PybulletBackend(PybulletBackend.Config())
    backend.start(worker)
    grasp = Grasp(Grasp.Config())
    rng = np.random.default_rng(worker)
    backend.new_scene(10**6 + worker, "train")  # warm the mesh cache outside the timing
    backend.execute(backend.sample_goal(rng), grasp, 0)
    if barrier is not None:
        barrier.wait()
    physics0, start = backend.physics_seconds, time.perf_counter()
    for i in range(trials):
        backend.new_scene(worker * 10**5 + i, "train")
        backend.execute(backend.sample_goal(rng), grasp, i)
    elapsed = time.perf_counter() - start
    physics = backend.physics_seconds - physics0
    backend.stop()
    return trials, elapsed, physics


def _child(worker: int, trials: int, barrier, results) -> None:
    results.put((worker, run(worker, trials, barrier)))


def parallel(workers: int, trials: int) -> tuple[float, float, float]:
    """Trials/hour of ``workers`` processes together, and the summed loop and physics seconds."""
    ctx = mp.get_context("spawn")
    barrier, results = ctx.Barrier(workers), ctx.Queue()
    procs = [ctx.Process(target=_child, args=(w, trials, barrier, results)) for w in range(workers)]
    for proc in procs:
        proc.start()
    out = [results.get() for _ in procs]
    for proc in procs:
        proc.join()
    done = sum(r[1][0] for r in out)
    wall = max(r[1][1] for r in out)
    return HOUR * done / wall, sum(r[1][1] for r in out), sum(r[1][2] for r in out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=60, help="trials per worker")
    parser.add_argument("--workers", type=int, default=2, help="worker processes of the scaling row")
    args = parser.parse_args()

    one, loop, physics = parallel(1, args.trials)
    floor = HOUR * args.trials / physics
    many, _, _ = parallel(args.workers, args.trials)
    rows = [
        ("full loop, 1 worker (trials/h/core)", f"{one:,.0f}", ""),
        ("physics floor, same trials (trials/h/core)", f"{floor:,.0f}", ""),
        ("full / floor", f"{one / floor:.2f}", f"{1e3 * loop / args.trials:.0f} ms a trial, "
                                              f"{1e3 * physics / args.trials:.0f} ms of it physics"),
        (f"{args.workers} workers (trials/h)", f"{many:,.0f}", ""),
        (f"{args.workers} workers / 1 worker", f"{many / one:.2f}", f"ideal {args.workers:.2f}"),
    ]
    width = max(len(r[0]) for r in rows)
    print(f"{'measure':<{width}}  {'value':>10}  note")
    for name, value, note in rows:
        print(f"{name:<{width}}  {value:>10}  {note}")


if __name__ == "__main__":
    main()
