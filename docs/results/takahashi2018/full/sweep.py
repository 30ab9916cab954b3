#!/usr/bin/env python3
"""Takahashi et al. 2018's whole sweep in parts: run the episodes not yet committed here, copy each in as it
finishes, rebuild the reports from what is here (with the reference implementations' CT beside, where
``ct_reference.csv`` is here).

    python docs/results/takahashi2018/full/sweep.py [--cores 1] [--max N] [--report-only]

Run from the repository root with the project installed (`make setup`). Each episode is one process pinned to
one core of ``--cores`` with one torch thread (DESIGN §12) on the kernels ``KERNELS`` says, run in
``outputs/takahashi2018/full/<name>/<seed>`` (a stopped episode resumes from its state.pt there). A finished
episode's ``manifest.json``, ``query/curve.csv`` and ``query/summary.json`` are copied to
``episodes/<name>/<seed>/``, its manifest marked with graspal's commit and the dataset's digest; no state, no dataset
is committed. The committed episodes ``RETIME`` names are rerun in ``outputs/takahashi2018/full/retime/`` (from
scratch, or resumed from an interrupted rerun's own state) and replace their committed
files only where the curve repeats the committed one to the last bit (all but its times).

The dataset is rebuilt if ``outputs/takahashi2018/data`` lacks it (deterministic on one kind of CPU, about 7
minutes), and must be the one ``dataset.json`` names, which every committed episode ran on: bitwise, or, on
another kind of CPU, with the same labels and float moments (graspal.core.dataset_identity); where it differs the
script stops and says so. ``data/train/summary.json`` here is the whole-training-set network's summary (the
asymptote the report draws), from the last machine that rebuilt the dataset.
Each committed manifest's ``provenance`` names the exact digest of the dataset it ran on, the CPU (model and
SIMD flags), its kernels (``kernels``; not recorded before 2026-12-24, when every one's was AVX2), graspal's
commit that finished it and every commit it ran under (``graspal_commits``, kept beside its run dir in
``<seed>.commits``: each start of an episode takes the tree's commit then, and a stopped episode resumes at the next
start's; ``+changes``: with uncommitted changes to graspal/, conf/ or pyproject.toml).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import queue
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path
from statistics import mean

from graspal.core.dataset_identity import difference, identity
from graspal.core.machine import cpu

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[3]
DATA = Path("outputs/takahashi2018/data")
RUNS = Path("outputs/takahashi2018/full")
EPISODES = HERE / "episodes"
DATASET = HERE / "dataset.json"
TRAIN = HERE / "data" / "train"
CT_REFERENCE = HERE / "ct_reference.csv"  # benchmarks/bench_motivators.py --csv: the reference implementations' CT
SEEDS = range(10)
# Takahashi et al.'s six motivators (EE and Hybrid with the look-ahead on the head: DESIGN §9, this CPU), then ALBL at t = 1 s
# and t = 30 s; seed-major, so that every seed's episodes can be paired as soon as they are in.
MOTIVATORS = {
    "me": [], "medo": [], "mein": [], "ee": ["motivator.lookahead=head"], "hybrid": ["motivator.lookahead=head"],
    "random": [],
}
ALBL = {"albl_t1": ["motivator=albl", "motivator.query_time=1"],
        "albl_t30": ["motivator=albl", "motivator.query_time=30"]}
CORE = len(MOTIVATORS) * len(SEEDS)  # the 60 episodes of Takahashi et al.'s Tables I and II
# Committed episodes whose measured times include a stop of their process (SIGSTOP, to time other work quietly)
# from before graspal.core.clock left stops out, or a core shared with other work: each is rerun in retime/,
# and replaces the committed one only where its curve is the same to the last bit but for the times. A stop in
# CT moves ALC(Q_t): rerun first; one in the update changes only Table II's update column (as does a shared core's
# few seconds of CT): rerun last, after ALBL's episodes, since a rerun must run on its episode's kernels (AVX2, which
# every CPU has) while a new episode takes the widest kernels of the machine at hand (3-4x faster on AVX-512).
RETIME = {("ee", 2): (True, "query 745's CT holds a 295 s stop"),
          **{(name, seed): (False, "its update times hold stops (1,281 to 5,051 s an episode)")
             for name, seed in [("me", 2), ("me", 3), ("medo", 2), ("medo", 3), ("mein", 2), ("random", 1)]},
          ("mein", 3): (False, "queries 464-587 ran on a core shared with tests (their times about 2x), query 351's"
                               " update holds a 10 s stop")}
SAME = ("query", "labelled", "accuracy", "index", "label")  # the columns a rerun must repeat exactly


def episodes() -> list[tuple[str, int, list[str]]]:
    """(name, seed, overrides) of every episode of the sweep, in the order they run."""
    core = [(name, seed, [f"motivator={name}", *extra]) for seed in SEEDS for name, extra in MOTIVATORS.items()]
    return core + [(name, seed, extra) for seed in SEEDS for name, extra in ALBL.items()]


def committed(name: str, seed: int) -> bool:
    return (EPISODES / name / str(seed) / "query" / "curve.csv").is_file()


def retimed(name: str, seed: int) -> bool:
    return "retimed" in json.loads((EPISODES / name / str(seed) / "manifest.json").read_text())["provenance"]


def queue_of_work() -> list[tuple[str, int, list[str]]]:
    """The episodes not committed and the reruns RETIME asks for, in the order they run."""
    every = episodes()
    missing = [e for e in every if not committed(e[0], e[1])]
    rerun = [e for e in every if e[:2] in RETIME and committed(e[0], e[1]) and not retimed(e[0], e[1])]
    first = [e for e in rerun if RETIME[e[:2]][0]]
    core = [e for e in missing if e[0] in MOTIVATORS]
    return first + core + [e for e in missing if e not in core] + [e for e in rerun if e not in first]


def commit_of_graspal() -> str:
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=True)
    dirty = subprocess.run(["git", "status", "--porcelain", "--", "graspal", "conf", "pyproject.toml"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.strip()
    return head.stdout.strip() + ("+changes" if dirty else "")


BUILD = ["graspal", "+backend=pybullet", "+experiment=takahashi2018", "stages=[collect,label,train]",
         "collect.workers=0"]
# The kernels an episode's torch, oneDNN and MKL run, narrowest first, by torch's names for them
# (torch.backends.cpu.get_cpu_capability()), each with the environment that holds all three to it. Kernels round
# differently, and an episode is another from its first queries on where they do (ME seed 0 chose another x* at
# query 1 on AVX-512 than on AVX2). So a new episode runs on the widest its machine has and records them
# (``provenance.kernels``), and a rerun on the committed episode's, so that it can repeat it to the last bit: on an
# AVX-512 EPYC held to AVX2, ME, MEIN and EE seed 0 repeated their committed curves over their first 105, 74 and 67
# queries, and the whole-training-set network its summary.
KERNELS = {
    "AVX2": {"ATEN_CPU_CAPABILITY": "avx2", "ONEDNN_MAX_CPU_ISA": "AVX2", "MKL_ENABLE_INSTRUCTIONS": "AVX2"},
    "AVX512": {"ATEN_CPU_CAPABILITY": "avx512", "ONEDNN_MAX_CPU_ISA": "AVX512_CORE",
               "MKL_ENABLE_INSTRUCTIONS": "AVX512"},
}
FIRST = "AVX2"  # the kernels of every episode committed before they were recorded (2026-12-24), and of the dataset


def dataset() -> str:
    """Build the dataset unless it is there; check it is the one the committed episodes ran on; its digest."""
    if not (DATA / "label" / "train.npz").is_file() or not (DATA / "train" / "summary.json").is_file():
        print(f"sweep: building the dataset in {DATA} (about 7 minutes)", flush=True)
        subprocess.run([*BUILD, f"hydra.run.dir={DATA}"], env=episode_env(FIRST), check=True)  # the committed network
    built = identity(DATA / "label")
    if DATASET.is_file():
        recorded = json.loads(DATASET.read_text())
        why = difference(recorded, built)
        if why is not None:
            sys.exit(f"sweep: {DATA}/label is another dataset than the committed episodes ran on ({DATASET}):"
                     f" {why}; rebuild it at the commit they name, or start a new sweep")
        if recorded["digest"] != built["digest"]:
            print(f"sweep: the dataset's labels and moments are the recorded ones, its bits not (a {cpu()}; it was"
                  f" recorded on a {recorded.get('cpu', 'CPU not recorded')}): the same dataset up to float"
                  " rounding", flush=True)
    else:
        DATASET.write_text(json.dumps({**built, "cpu": cpu(), "built_by": " ".join(BUILD),
                                       "recorded_at_commit": commit_of_graspal()}, indent=1) + "\n")
    TRAIN.mkdir(parents=True, exist_ok=True)
    shutil.copy(DATA / "train" / "summary.json", TRAIN / "summary.json")
    return built["digest"]


def episode_env(kernels: str | None) -> dict[str, str]:
    """The environment of every process the sweep starts: one torch thread (DESIGN §12) and, unless None, the
    ``kernels`` of KERNELS."""
    return {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", **KERNELS.get(kernels or "", {})}


def dispatched(kernels: str | None) -> str:
    """The kernels torch dispatches to in ``episode_env(kernels)``: with None, the widest this CPU has."""
    probe = [sys.executable, "-c", "import torch; print(torch.backends.cpu.get_cpu_capability())"]
    return subprocess.run(probe, env=episode_env(kernels), capture_output=True, text=True, check=True).stdout.strip()


def kernels_of(provenance: dict) -> str:
    """The kernels a committed episode ran on: those its provenance names, or FIRST, before they were recorded."""
    return provenance.get("kernels", FIRST)


def kernels_for(name: str, seed: int, widest: str) -> str:
    """The kernels an episode runs on: a rerun on the committed episode's, a new one on ``widest``."""
    if not committed(name, seed):
        return widest
    return kernels_of(json.loads((EPISODES / name / str(seed) / "manifest.json").read_text())["provenance"])


def columns(curve: Path) -> list[tuple[str, ...]]:
    with curve.open() as f:
        return [tuple(row[c] for c in SAME) for row in csv.DictReader(f)]


def commits_file(out: Path) -> Path:
    return out.with_name(f"{out.name}.commits")


def ran_under(out: Path, commit: str) -> list[str]:
    """Every graspal commit the episode in ``out`` has run under, in order, ``commit`` (this start) last: a stopped
    episode resumes at whatever commit the tree is at when it next starts, and its manifest names them all."""
    record = commits_file(out)
    seen = record.read_text().split() if record.is_file() else []
    if seen[-1:] != [commit]:
        seen.append(commit)
        record.parent.mkdir(parents=True, exist_ok=True)
        record.write_text("\n".join(seen) + "\n")
    return seen


def usable(widest: str) -> list[str]:
    """The kernels of KERNELS a CPU whose widest are ``widest`` can run."""
    return list(KERNELS)[: list(KERNELS).index(widest) + 1] if widest in KERNELS else []


def plan(widest: str) -> list[tuple[str, int, list[str], str]]:
    """What queue_of_work() asks for, each with the kernels it runs on, on a CPU whose widest are ``widest``; less
    the reruns of episodes whose kernels that CPU lacks (each said)."""
    queued = [(*e, kernels_for(*e[:2], widest)) for e in queue_of_work()]
    for name, seed, _, kernels in queued:
        if kernels not in usable(widest):
            print(f"sweep: {name} seed {seed} ran on {kernels} kernels, which this CPU lacks: its rerun waits for"
                  " one that has them", flush=True)
    return [e for e in queued if e[3] in usable(widest)]


def set_aside(out: Path, why: str) -> Path:
    """Move the run in ``out`` (and its record of commits) aside, so that the next try starts afresh."""
    aside = out.with_name(f"{out.name}.{why}-{time.strftime('%Y%m%dT%H%M%S')}")
    out.rename(aside)
    if commits_file(out).is_file():
        commits_file(out).rename(commits_file(aside))
    return aside


def hold(out: Path, kernels: str) -> Path | None:
    """Record beside ``out`` that its run is on ``kernels``; where it had run on others, set it aside first (and say
    where), so that it starts afresh rather than resume on kernels that round otherwise."""
    record = out.with_name(f"{out.name}.kernels")
    aside = None
    if out.is_dir() and record.is_file() and record.read_text().strip() != kernels:
        aside = set_aside(out, "kernels")
    record.parent.mkdir(parents=True, exist_ok=True)
    record.write_text(kernels + "\n")
    return aside


def run(name: str, seed: int, overrides: list[str], core: int, digest: str, kernels: str) -> bool:
    """Run (or resume, on the same ``kernels``) one episode on ``core`` at the commit the tree is at as it starts,
    then copy what the report reads into episodes/ (a rerun of RETIME: only if its curve repeats the committed
    one); whether it was copied in."""
    target = EPISODES / name / str(seed)
    rerun = committed(name, seed)
    out = RUNS / "retime" / name / str(seed) if rerun else RUNS / name / str(seed)
    aside = hold(out, kernels)
    if aside is not None:
        print(f"sweep: {name} seed {seed} had run on other kernels than {kernels}: started afresh ({aside})", flush=True)
    command = ["taskset", "-c", str(core), "graspal", "+experiment=takahashi2018", "stages=[query]",
               f"from_run={DATA}", f"seed={seed}", *overrides, f"hydra.run.dir={out}"]
    commit = commit_of_graspal()  # the tree's, as this episode's process imports it
    commits = ran_under(out, commit)
    resumed = ", resumed" if (out / "query" / "state.pt").is_file() else ""
    print(f"sweep: {name} seed {seed}{' (rerun to retime)' if rerun else ''} on core {core}, {kernels}{resumed}; its"
          f" progress bar in {RUNS}/{name}-{seed}.log", flush=True)
    with (RUNS / f"{name}-{seed}.log").open("a") as log:
        done = subprocess.run(command, env=episode_env(kernels), stdout=log, stderr=subprocess.STDOUT)
    if done.returncode != 0:
        print(f"sweep: {name} seed {seed} failed ({done.returncode}); see {RUNS}/{name}-{seed}.log", flush=True)
        return False
    provenance = {"dataset_digest": digest, "cpu": cpu(), "kernels": kernels, "graspal_commit": commit,
                  "graspal_commits": commits}
    if rerun:
        if columns(out / "query" / "curve.csv") != columns(target / "query" / "curve.csv"):
            aside = set_aside(out, "differs")  # so that the next try starts afresh rather than resuming it
            print(f"sweep: {name} seed {seed} rerun is not the committed episode (its {', '.join(SAME)} differ;"
                  f" it is in {aside}): the committed one is kept; find out why before going on", flush=True)
            return False
        before = json.loads((target / "manifest.json").read_text())["provenance"]
        provenance["retimed"] = f"{RETIME[name, seed][1]} (run at {before['graspal_commit']}); the same curve rerun"
    (target / "query").mkdir(parents=True, exist_ok=True)
    for part in ("query/curve.csv", "query/summary.json"):
        shutil.copy(out / part, target / part)
    manifest = json.loads((out / "manifest.json").read_text())
    record = manifest["stages"]["query"]
    record["inputs"] = {"train": str(TRAIN.relative_to(ROOT))}  # the committed asymptote, not outputs/
    manifest["provenance"] = provenance
    (target / "manifest.json").write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    return True


def machines(done: list[tuple[str, int]]) -> str:
    """The CPUs the episodes ``done`` ran on, with the kernels, and each motivator's episodes there with their mean CT
    and update."""
    runs: dict[tuple[str, str], dict[str, list[tuple[float, float]]]] = {}
    for name, seed in done:
        folder = EPISODES / name / str(seed)
        provenance = json.loads((folder / "manifest.json").read_text())["provenance"]
        summary = json.loads((folder / "query" / "summary.json").read_text())
        runs.setdefault((provenance["cpu"], kernels_of(provenance)), {}).setdefault(name, []).append(
            (summary["mean_computation_s"], summary["mean_update_s"]))
    names = [n for n in [*MOTIVATORS, *ALBL] if any(n in by for by in runs.values())]
    rows = [f"| {cpu} | {kernel} | " + " | ".join(
        f"{len(by[n])}: {mean(c for c, _ in by[n]):.3g} / {mean(u for _, u in by[n]):.3g} s" if n in by else "-"
        for n in names) + " |"
        for (cpu, kernel), by in runs.items()]
    return ("| CPU | kernels | " + " | ".join(names) + " |\n|---|---|" + "---|" * len(names) + "\n"
            + "\n".join(rows) + "\n\n*The CPUs the episodes ran on (their manifests' provenance), and each motivator's"
            " episodes there: how many, their mean CT / update per query. A curve is the same on every CPU with the"
            " same kernels, its seconds are the machine's.*\n\n")


def opening(done: list[tuple[str, int]], with_albl: bool) -> str:
    """A report's first lines: how many of the 60 episodes of the paper's Tables I and II are in, and of ALBL's
    where the report holds them (else that it leaves them out), then the CPUs its episodes ran on."""
    core = [(n, s) for n, s in done if n in MOTIVATORS]
    albl = len(done) - len(core)
    if with_albl:
        count = f"{len(core)} of {CORE} episodes (and {albl} of {len(episodes()) - CORE} ALBL episodes) of"
        return count + " Takahashi et al. 2018's whole sweep are in.\n\n" + machines(done)
    return (f"{len(core)} of {CORE} episodes of Takahashi et al. 2018's whole sweep are in; this report leaves ALBL's"
            f" {albl} out (ALBL has no reference implementation of its own).\n\n" + machines(core))


def report() -> None:
    """The reports over every committed episode (Takahashi et al. 2018's unpaired test, and the paired one), and,
    where ``ct_reference.csv`` is here, over the six motivators' episodes with the reference implementations' CT;
    each opening with the count of the 60 episodes of the paper's Tables I and II that are in; then, once all six
    motivators have episodes, ``report/comparison.md`` (compare.py): the paper's tables beside them."""
    done = [(n, s) for n, s, _ in episodes() if committed(n, s)]
    if not done:
        return
    core = sum(n in MOTIVATORS for n, _ in done)
    motivators = [str((EPISODES / n).relative_to(ROOT)) for n in MOTIVATORS if (EPISODES / n).is_dir()]
    reports = {test: [str(EPISODES.relative_to(ROOT)), "--test", test] for test in ("unpaired", "paired")}
    if CT_REFERENCE.is_file():  # ALBL has no reference implementation of its own: its arms' CTs would be summed
        reports["reference_ct"] = [*motivators, "--ct", str(CT_REFERENCE.relative_to(ROOT))]
    for name, arguments in reports.items():
        out = HERE / "report" / name
        subprocess.run(["graspal", "report", *arguments, "--out", str(out.relative_to(ROOT))], cwd=ROOT, check=True,
                       stdout=subprocess.DEVNULL)
        path = out / "report.md"
        path.write_text(opening(done, with_albl=name != "reference_ct") + path.read_text())
    if core and all((EPISODES / n).is_dir() for n in MOTIVATORS) and CT_REFERENCE.is_file():
        subprocess.run([sys.executable, str(HERE / "compare.py")], cwd=ROOT, check=True)


def reported() -> bool:
    """Rebuild the report after an episode is copied in; a failure says so in one line and lets the episodes go on
    (a bug of the report's must not leave a core idle for hours: the episodes are in, and ``--report-only``
    rebuilds it once the bug is fixed)."""
    try:
        report()
    except subprocess.CalledProcessError as err:
        print(f"sweep: the report's rebuild failed ({Path(str(err.cmd[1])).name} exited {err.returncode}); the episodes"
              " go on: fix it, then run sweep.py --report-only", flush=True)
        return False
    return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cores", default="1", help="cores to run on, one episode each at a time (e.g. 1 or 0,1)")
    parser.add_argument("--max", type=int, default=None, help="run at most this many episodes, then stop")
    parser.add_argument("--report-only", action="store_true", help="only rebuild the report from episodes/")
    args = parser.parse_args()
    os.chdir(ROOT)
    if args.report_only:
        return report()
    widest = dispatched(None)
    for kernels in usable(widest):
        if dispatched(kernels) != kernels:
            sys.exit(f"sweep: torch runs {dispatched(kernels)} kernels in the environment that should hold it to"
                     f" {kernels} ({KERNELS[kernels]}): it would not repeat the committed episodes")
    if FIRST not in usable(widest):
        sys.exit(f"sweep: torch's kernels here are {widest}; the dataset's network and the first episodes ran on"
                 f" {FIRST}: run the sweep on an x86 CPU with AVX2 and FMA")
    digest = dataset()
    missing = sum(not committed(n, s) for n, s, _ in episodes())
    todo = plan(widest)[: args.max]
    print(f"sweep: {len(episodes()) - missing} of {len(episodes())} episodes committed; {len(todo)} to run on cores"
          f" {args.cores}, {sum(committed(n, s) for n, s, *_ in todo)} of them reruns to retime", flush=True)
    RUNS.mkdir(parents=True, exist_ok=True)
    work: queue.Queue = queue.Queue()
    for episode in todo:
        work.put(episode)
    lock, start, finished = threading.Lock(), time.monotonic(), [0]

    def worker(core: int) -> None:
        while True:
            try:
                name, seed, overrides, kernels = work.get_nowait()
            except queue.Empty:
                return
            if not run(name, seed, overrides, core, digest, kernels):  # a failure is likely every episode's
                print(f"sweep: core {core} stops; rerun the sweep once that is fixed", flush=True)
                return
            with lock:
                finished[0] += 1
                hours = (time.monotonic() - start) / 3600
                print(f"sweep: {name} seed {seed} done; {finished[0]} of {len(todo)} in {hours:.2f} h "
                      f"({finished[0] / hours:.2f} episodes an hour)", flush=True)
                reported()

    threads = [threading.Thread(target=worker, args=(int(c),)) for c in args.cores.split(",")]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()


if __name__ == "__main__":
    main()
