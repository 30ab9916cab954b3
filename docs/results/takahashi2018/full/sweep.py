#!/usr/bin/env python3
"""000's whole sweep in parts: run the episodes not yet committed here, copy each in as it finishes, rebuild
the report from what is here.

    python docs/results/takahashi2018/full/sweep.py [--cores 1] [--max N] [--report-only]

Run from the repository root with the project installed (`make setup`). Each episode is one process pinned to
one core of ``--cores`` with one torch thread (DESIGN §12), run in ``outputs/takahashi2018/full/<name>/<seed>``
(a stopped episode resumes from its state.pt there). A finished episode's ``manifest.json``,
``query/curve.csv`` and ``query/summary.json`` are copied to ``episodes/<name>/<seed>/``, its manifest
marked with graspal's commit and the dataset's digest; no state, no dataset is committed.

The dataset is rebuilt if ``outputs/takahashi2018/data`` lacks it (deterministic, about 5 minutes), and its
digest (graspal.artifacts.samples_digest) must equal ``dataset.json``'s, which names the dataset every
committed episode ran on: where it differs the script stops and says so. ``data/train/summary.json`` here is
the whole-training-set network's summary (the asymptote the report draws).
Each committed manifest's ``provenance`` names the dataset's digest and graspal's commit (``+changes``: with
uncommitted changes to graspal/, conf/ or pyproject.toml) it ran with.
"""

from __future__ import annotations

import argparse
import json
import os
import queue
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

from graspal.artifacts import samples_digest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[3]
DATA = Path("outputs/takahashi2018/data")
RUNS = Path("outputs/takahashi2018/full")
EPISODES = HERE / "episodes"
DATASET = HERE / "dataset.json"
TRAIN = HERE / "data" / "train"
SEEDS = range(10)
# 000's six motivators (EE and Hybrid with the look-ahead on the head: DESIGN §9, this CPU), then ALBL at t = 1 s
# and t = 30 s; seed-major, so that every seed's episodes can be paired as soon as they are in.
MOTIVATORS = {
    "me": [], "medo": [], "mein": [], "ee": ["motivator.lookahead=head"], "hybrid": ["motivator.lookahead=head"],
    "random": [],
}
ALBL = {"albl_t1": ["motivator=albl", "motivator.query_time=1"],
        "albl_t30": ["motivator=albl", "motivator.query_time=30"]}
CORE = len(MOTIVATORS) * len(SEEDS)  # the 60 episodes of 000's Tables I and II


def episodes() -> list[tuple[str, int, list[str]]]:
    """(name, seed, overrides) of every episode of the sweep, in the order they run."""
    core = [(name, seed, [f"motivator={name}", *extra]) for seed in SEEDS for name, extra in MOTIVATORS.items()]
    return core + [(name, seed, extra) for seed in SEEDS for name, extra in ALBL.items()]


def committed(name: str, seed: int) -> bool:
    return (EPISODES / name / str(seed) / "query" / "curve.csv").is_file()


def commit_of_graspal() -> str:
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=True)
    dirty = subprocess.run(["git", "status", "--porcelain", "--", "graspal", "conf", "pyproject.toml"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.strip()
    return head.stdout.strip() + ("+changes" if dirty else "")


def dataset() -> str:
    """Build the dataset unless it is there; its digest, checked against the committed episodes'."""
    if not (DATA / "label" / "train.npz").is_file() or not (DATA / "train" / "summary.json").is_file():
        print(f"sweep: building the dataset in {DATA} (about 5 minutes)", flush=True)
        subprocess.run(["graspal", "+backend=pybullet", "+experiment=takahashi2018", "stages=[collect,label,train]",
                        "collect.workers=0", f"hydra.run.dir={DATA}"], env=one_thread(), check=True)
    digest = samples_digest(DATA / "label")
    if DATASET.is_file():
        want = json.loads(DATASET.read_text())["digest"]
        if want != digest:
            sys.exit(f"sweep: {DATA}/label has digest {digest[:16]}…, the committed episodes ran on {want[:16]}… "
                     f"({DATASET}); the dataset changed: rebuild it at the commit they name, or start a new sweep")
    else:
        DATASET.write_text(json.dumps({"digest": digest, "built_by": "graspal +backend=pybullet "
                                       "+experiment=takahashi2018 stages=[collect,label,train] collect.workers=0",
                                       "recorded_at_commit": commit_of_graspal()}, indent=1) + "\n")
    TRAIN.mkdir(parents=True, exist_ok=True)
    shutil.copy(DATA / "train" / "summary.json", TRAIN / "summary.json")
    return digest


def one_thread() -> dict[str, str]:
    return {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def run(name: str, seed: int, overrides: list[str], core: int, digest: str, commit: str) -> None:
    """Run (or resume) one episode on ``core``, then copy what the report reads into episodes/."""
    out = RUNS / name / str(seed)
    command = ["taskset", "-c", str(core), "graspal", "+experiment=takahashi2018", "stages=[query]",
               f"from_run={DATA}", f"seed={seed}", *overrides, f"hydra.run.dir={out}"]
    with (RUNS / f"{name}-{seed}.log").open("a") as log:
        done = subprocess.run(command, env=one_thread(), stdout=log, stderr=subprocess.STDOUT)
    if done.returncode != 0:
        print(f"sweep: {name} seed {seed} failed ({done.returncode}); see {RUNS}/{name}-{seed}.log", flush=True)
        return
    target = EPISODES / name / str(seed)
    (target / "query").mkdir(parents=True, exist_ok=True)
    for part in ("query/curve.csv", "query/summary.json"):
        shutil.copy(out / part, target / part)
    manifest = json.loads((out / "manifest.json").read_text())
    record = manifest["stages"]["query"]
    record["inputs"] = {"train": str(TRAIN.relative_to(ROOT))}  # the committed asymptote, not outputs/
    manifest["provenance"] = {"dataset_digest": digest, "graspal_commit": commit}
    (target / "manifest.json").write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")


def report() -> None:
    """The reports over every committed episode (000's unpaired test, and the paired one), each opening with
    the count of 000's 60 episodes that are in."""
    done = [(n, s) for n, s, _ in episodes() if committed(n, s)]
    if not done:
        return
    core = sum(n in MOTIVATORS for n, _ in done)
    count = (f"{core} of {CORE} episodes (and {len(done) - core} of {len(episodes()) - CORE} ALBL episodes) of 000's"
             " whole sweep are in.\n\n")
    for test in ("unpaired", "paired"):
        out = HERE / "report" / test
        subprocess.run(["graspal", "report", str(EPISODES.relative_to(ROOT)), "--out", str(out.relative_to(ROOT)),
                        "--test", test], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        path = out / "report.md"
        path.write_text(count + path.read_text())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cores", default="1", help="cores to run on, one episode each at a time (e.g. 1 or 0,1)")
    parser.add_argument("--max", type=int, default=None, help="run at most this many episodes, then stop")
    parser.add_argument("--report-only", action="store_true", help="only rebuild the report from episodes/")
    args = parser.parse_args()
    os.chdir(ROOT)
    if args.report_only:
        return report()
    digest, commit = dataset(), commit_of_graspal()
    missing = [e for e in episodes() if not committed(e[0], e[1])]
    todo = missing[: args.max]
    print(f"sweep: {len(episodes()) - len(missing)} of {len(episodes())} episodes committed, {len(todo)} to run on "
          f"cores {args.cores}", flush=True)
    RUNS.mkdir(parents=True, exist_ok=True)
    work: queue.Queue = queue.Queue()
    for episode in todo:
        work.put(episode)
    lock, start, finished = threading.Lock(), time.monotonic(), [0]

    def worker(core: int) -> None:
        while True:
            try:
                name, seed, overrides = work.get_nowait()
            except queue.Empty:
                return
            run(name, seed, overrides, core, digest, commit)
            with lock:
                finished[0] += 1
                hours = (time.monotonic() - start) / 3600
                print(f"sweep: {name} seed {seed} done; {finished[0]} of {len(todo)} in {hours:.2f} h "
                      f"({finished[0] / hours:.2f} episodes an hour)", flush=True)
                report()

    threads = [threading.Thread(target=worker, args=(int(c),)) for c in args.cores.split(",")]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()


if __name__ == "__main__":
    main()
