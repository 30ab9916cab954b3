"""The ROS bridge's closed-loop speed: control rate achieved and depth-to-command latency, against the period.

A real roscore and the free-running driver (``graspal-ros-driver``, wall-clock stamps) at each
configured rate; in this process the bridge (``RosBackend``) runs GRASP trials, and a listener node
on the command topic records, for every command, its receipt time minus its stamp. The stamp is
that of the state (depth image, wrenches, joint states: one stamp per tick, taken right after the
physics step) the command was computed from, so the latency spans the driver's rendering and
publishing, the transport both ways and the bridge's control step. The achieved rate counts the
bridge's control steps over the robot time they spanned; a state the bridge was too slow for
shows as a skipped period. Ratios are against the configured period, measured in the same run.

    PYTHONPATH=plugins/graspal_ros python plugins/graspal_ros/benchmarks/bench_bridge.py [--rates 20 40 80] [--trials 4]
"""

from __future__ import annotations

import argparse
import os
import threading

import numpy as np


def measure(rate: int, every: int, trials: int, core_env: dict[str, str]) -> dict[str, float]:
    """``trials`` GRASP trials over ROS at ``rate`` Hz, depth every ``every`` periods: rate, skips, latencies."""
    from graspal_ros import ros
    from graspal_ros.config import JOINT_STATE
    from graspal_ros.launch import DriverProcess

    from graspal.control.programs import Grasp
    from graspal.app.schema import build

    latencies: list[int] = []  # command arrival − its stamp (the state's), ns
    turnarounds: list[int] = []  # command arrival − arrival of the joint states it answers, ns
    states: dict[int, int] = {}  # stamp → arrival of the joint states
    lock = threading.Lock()

    def heard_state(msg) -> None:
        arrived = ros.now_ns()
        with lock:
            states[msg.header.stamp.to_nsec()] = arrived

    def heard_command(msg) -> None:
        arrived, stamp = ros.now_ns(), msg.header.stamp.to_nsec()
        with lock:
            latencies.append(arrived - stamp)
            if stamp in states:
                turnarounds.append(arrived - states.pop(stamp))

    steps, span, skipped = 0, 0.0, 0
    with DriverProcess(core_env, [f"sim.control_hz={rate}", f"camera_every={every}"]):
        backend = build({"_target_": "graspal_ros.backend.RosBackend", "frame_hz": min(10.0, rate),
                         "robot": {"control_hz": float(rate)}}, "backend")
        backend.start(0)
        topics = backend.config.robot.topics
        listeners = [ros.subscriber(topics.joint_command, JOINT_STATE, heard_command),
                     ros.subscriber(topics.joint_states, JOINT_STATE, heard_state)]
        ros.wait_for(lambda: "" if all(x.get_num_connections() for x in listeners) else "listeners not connected", 5.0)
        try:
            for i in range(trials + 1):  # the first trial warms up (imports, caches) and is not counted
                backend.new_scene(1000 + i, "train")
                if i == 1:
                    with lock:
                        latencies.clear()
                        turnarounds.clear()
                trial = backend.execute(backend.sample_goal(np.random.default_rng(i)), Grasp(Grasp.Config()), i)
                if i == 0:
                    continue
                t = np.concatenate([trace.t for trace in trial.traces.values()])
                t = np.unique(t)  # the step that hands REACH over to COMPRESS is recorded by both
                steps += len(t) - 1
                span += float(t[-1] - t[0])
                skipped += int(np.sum(np.round(np.diff(t) * rate) - 1))
        finally:
            for listener in listeners:
                listener.unregister()
            backend.stop()
    lat, turn = np.asarray(latencies) * 1e-9, np.asarray(turnarounds) * 1e-9
    return {"achieved_hz": steps / span, "skipped": skipped / (steps + skipped), "median": float(np.median(lat)),
            "p95": float(np.percentile(lat, 95)), "turn_median": float(np.median(turn)),
            "turn_p95": float(np.percentile(turn, 95)), "commands": len(lat)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", nargs="+", default=["20:1", "40:1", "80:1", "80:4"],
                        help="RATE:EVERY pairs: control rate in Hz (divides 240), a depth image every EVERY periods")
    parser.add_argument("--trials", type=int, default=4, help="timed GRASP trials per rate")
    args = parser.parse_args()

    from graspal_ros import ros
    from graspal_ros.launch import Roscore

    with Roscore() as core:
        os.environ.update(core.env)
        ros.connect(core.uri, "graspal_bench", 5.0)
        runs = [tuple(int(v) for v in run.split(":")) for run in args.runs]
        results = {(rate, every): measure(rate, every, args.trials, core.env) for rate, every in runs}
    header = ("config", "period", "achieved", "achieved/", "skipped", "stamp→cmd", "median/", "stamp→cmd", "p95/",
              "state→cmd", "state→cmd", "commands")
    sub = ("Hz:every", "ms", "Hz", "configured", "periods", "median ms", "period", "p95 ms", "period", "median ms",
           "p95 ms", "")
    print("  ".join(f"{h:>10}" for h in header))
    print("  ".join(f"{h:>10}" for h in sub))
    for (rate, every), r in results.items():
        period = 1.0 / rate
        row = (f"{rate}:{every}", f"{1e3 * period:.1f}", f"{r['achieved_hz']:.2f}", f"{r['achieved_hz'] / rate:.3f}",
               f"{100 * r['skipped']:.1f}%", f"{1e3 * r['median']:.2f}", f"{r['median'] / period:.3f}",
               f"{1e3 * r['p95']:.2f}", f"{r['p95'] / period:.3f}", f"{1e3 * r['turn_median']:.2f}",
               f"{1e3 * r['turn_p95']:.2f}", f"{r['commands']}")
        print("  ".join(f"{v:>10}" for v in row))


if __name__ == "__main__":
    main()
