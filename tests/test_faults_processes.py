"""Fault suite, real processes and signals: two processes on one run directory, a killed or interrupted
2-worker collect (no worker left behind, a rerun gives the uninterrupted trials number for number), a killed
query resuming to the uninterrupted curve, a report telling a running job from a stopped one, a full disk and a
read-only directory."""

from __future__ import annotations

import json
import signal
import subprocess
import time
from pathlib import Path

import pytest
from conftest import SMALL_QUERY, compose_run
from fault_helpers import (
    ENV,
    GRASPAL,
    SMALL_IMAGES,
    alive,
    descendants,
    finish,
    kill,
    one_line,
    refused,
    said,
    start,
    started_run,
    wait_for,
)
from test_pybullet_backend import fingerprint

from graspal.app.cli import STAGES
from graspal.app.orchestrator import run_pipeline
from graspal.app.report.runs import load_sweep
from graspal.app.rundir import LOCK
from graspal.core import artifacts
from graspal.query.state import STATE, read_state
from graspal.recording import read_trials, scan

ALONE = pytest.mark.alone  # a refusal timed to the second, workers given 5 s to end
COLLECT = ["+backend=pybullet", "stages=[collect]", "collect.trials=4", "collect.workers=2", *SMALL_IMAGES]
QUERY = ["stages=[query]", *SMALL_QUERY, "query.budget=30"]  # long enough to be met by a second process


def holds_lock(run: Path, proc: subprocess.Popen) -> bool:
    lock = run / LOCK
    assert proc.poll() is None, proc.communicate()[1][-3000:]
    return lock.is_file() and lock.read_text().strip() == str(proc.pid)


def shards(run: Path) -> dict[str, list[tuple]]:
    """Every recorded number of every trial, per shard (not the bytes: log times are the wall clock's)."""
    return {p.name: [fingerprint(t) for t in read_trials(p)] for p in sorted((run / "collect").glob("shard-*.mcap"))}


@pytest.fixture(scope="module")
def contended(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """A 2-worker collect (seed 0) while a seed-1 collect is tried on its directory, in process and by command."""
    tmp = tmp_path_factory.mktemp("contended")
    run = tmp / "run"
    first = start(*COLLECT, f"hydra.run.dir={run}", cwd=tmp)
    wait_for(lambda: holds_lock(run, first), 120, "the first collect to take the lock")
    first.send_signal(signal.SIGSTOP)  # held, lock and all, until both tries are made: they meet it working
    try:
        cfg = compose_run([*COLLECT, "seed=1"])
        began = time.perf_counter()
        with pytest.raises(Exception) as caught:
            run_pipeline(cfg, run, STAGES)
        seconds = time.perf_counter() - began
        second = subprocess.run([GRASPAL, *COLLECT, "seed=1", f"hydra.run.dir={run}"], cwd=tmp, env=ENV,
                                capture_output=True, text=True, timeout=120)
    finally:
        first.send_signal(signal.SIGCONT)
    result = {"run": run, "pid": first.pid, "error": caught.value, "seconds": seconds, "command": second}
    result["first"] = finish(first)
    return result


@ALONE
def test_a_second_process_is_refused_in_under_a_second_naming_the_holder(contended: dict) -> None:
    refused(lambda: (_ for _ in ()).throw(contended["error"]), str(contended["run"]),
            f"in use by process {contended['pid']}")
    assert contended["seconds"] < 1.0


@ALONE
def test_a_second_command_is_refused_in_one_line(contended: dict) -> None:
    one_line(contended["command"], 2, str(contended["run"]), f"in use by process {contended['pid']}")


@ALONE
def test_the_first_collect_finishes_with_its_data_intact(contended: dict) -> None:
    rc, stderr = contended["first"]
    assert rc == 0 and not said(stderr), stderr[-3000:]
    run = contended["run"]
    manifest = json.loads((run / "manifest.json").read_text())["stages"]["collect"]
    assert manifest["status"] == "done" and manifest["config"]["seed"] == 0 and manifest["metrics"]["trials"] == 4
    for worker, ids in ((0, (0, 2)), (1, (1, 3))):
        info = scan(run / "collect" / f"shard-{worker}.mcap")
        assert info.trial_ids == ids and info.complete and "seed: 0" in info.header.config
    assert not list(run.rglob("*.tmp"))  # no temporary file left behind
    cfg = compose_run([*COLLECT, "seed=1"])  # and a later seed-1 run is still refused, with the difference
    refused(lambda: run_pipeline(cfg, run, STAGES), "seed: 0 -> 1")


def running_workers(pid: int) -> list[int]:
    """collect's worker processes below ``pid`` that have loaded pybullet (past their start-up)."""
    found = []
    for child in descendants(pid):
        try:
            if b"spawn_main" in Path(f"/proc/{child}/cmdline").read_bytes() and \
                    "pybullet" in Path(f"/proc/{child}/maps").read_text():
                found.append(child)
        except OSError:
            continue
    return found


KILLED = ["+backend=pybullet", "stages=[collect]", "collect.trials=12", "collect.workers=2", *SMALL_IMAGES]  # 3 runs' work


def start_collect(run: Path, cwd: Path) -> subprocess.Popen:
    """A 2-worker collect, once both workers run (a worker killed while still importing ends when it gets to
    its initializer, which sees its parent gone)."""
    proc = start(*KILLED, f"hydra.run.dir={run}", cwd=cwd)
    wait_for(lambda: holds_lock(run, proc) and len(running_workers(proc.pid)) == 2, 180, "collect's workers")
    return proc


@ALONE
def test_killed_and_interrupted_collects_leave_no_worker_and_resume_to_the_same_trials(tmp_path: Path) -> None:
    reference, run = tmp_path / "reference", tmp_path / "run"
    run_pipeline(compose_run(KILLED), reference, STAGES)  # the uninterrupted run, in this process
    proc = start_collect(run, tmp_path)
    workers = descendants(proc.pid)
    kill(proc, signal.SIGKILL)
    proc.wait()
    wait_for(lambda: not any(alive(p) for p in workers), 5, f"the workers {sorted(workers)} to end")
    for signum, code in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
        proc = start_collect(run, tmp_path)
        workers = descendants(proc.pid)
        kill(proc, signum)
        line = one_line(finish(proc), code, f"interrupted by {signum.name}", str(run), "rerun the same command")
        assert line.startswith("graspal: ")
        wait_for(lambda: not any(alive(p) for p in workers), 5, "the workers to end")
    run_pipeline(compose_run(KILLED), run, STAGES)  # the rerun: in this process, to spare a start-up
    assert shards(run) == shards(reference)  # the uninterrupted run's trials, number for number
    assert json.loads((run / "manifest.json").read_text())["stages"]["collect"]["metrics"]["trials"] == 12


def curve_of(run: Path) -> list[tuple]:
    return [(r.query, r.labelled, r.accuracy, r.index, r.label) for r in artifacts.read_curve(run / "query")]


@ALONE
def test_two_queries_on_one_directory_and_a_killed_query_resumes(tmp_path: Path, collected: Path, capsys) -> None:
    reference = tmp_path / "reference"
    run_pipeline(compose_run([*QUERY, f"from_run={collected}"]), reference, STAGES)
    run = tmp_path / "run"
    first = start(*QUERY, f"from_run={collected}", f"hydra.run.dir={run}", cwd=tmp_path)
    wait_for(lambda: holds_lock(run, first), 120, "the query to take the lock")
    cfg = compose_run([*QUERY, f"from_run={collected}", "seed=1"])
    began = time.perf_counter()
    refused(lambda: run_pipeline(cfg, run, STAGES), str(run), f"in use by process {first.pid}")
    assert time.perf_counter() - began < 1.0
    wait_for(lambda: (run / "query" / "state.pt").is_file(), 120, "the first query's state")
    kill(first, signal.SIGKILL)  # killed mid-episode (or just after it): the rerun resumes to the same curve
    first.wait()
    # the state is what a resume restores: curve.csv, written just after it, is a row short after a kill between them
    done, queries = len(read_state(run / "query" / STATE)["curve"]) - 1, len(curve_of(reference)) - 1
    capsys.readouterr()
    run_pipeline(compose_run([*QUERY, f"from_run={collected}"]), run, STAGES)
    assert curve_of(run) == curve_of(reference)
    bar = next(line for line in capsys.readouterr().err.replace("\r", "\n").splitlines() if "query (" in line)
    assert f"| {done}/{queries} [" in bar  # the bar starts past the queries the resume restored


def test_a_report_tells_a_running_job_from_a_stopped_one(tmp_path: Path, collected: Path) -> None:
    """A sweep's report while one job's query works (held by SIGSTOP, lock and all), then once it was killed."""
    done, job = tmp_path / "0", tmp_path / "1"
    run_pipeline(compose_run([*QUERY, f"from_run={collected}"]), done, STAGES)
    proc = start(*QUERY, f"from_run={collected}", f"hydra.run.dir={job}", cwd=tmp_path)
    try:
        wait_for(lambda: (job / "query" / "state.pt").is_file(), 120, "the query's first state")
        proc.send_signal(signal.SIGSTOP)
        running = load_sweep([done, job])
        assert [(p.path, p.status) for p in running.problems] == [(job, "running")]
        assert f"process {proc.pid} is working in it" in running.problems[0].reason
        assert [r.job.path for r in running.query] == [done]
    finally:
        kill(proc, signal.SIGKILL)
        proc.wait()
    (stopped,) = load_sweep([done, job]).problems
    assert (stopped.path, stopped.status) == (job, "stopped")
    assert "stage query began and did not end" in stopped.reason and "rerun its command" in stopped.reason


def in_namespace(script: str, cwd: Path) -> tuple[int, str]:
    """Run ``script`` (sh) in a user and mount namespace where it may mount a small or read-only file system."""
    out = subprocess.run(["unshare", "--user", "--map-root-user", "--mount", "sh", "-c", script], cwd=cwd, env=ENV,
                         capture_output=True, text=True, timeout=240)
    return out.returncode, out.stderr


def test_a_full_disk_gives_one_line_naming_the_file(tmp_path: Path, collected: Path) -> None:
    disk = tmp_path / "disk"
    disk.mkdir()
    out = in_namespace(f"mount -t tmpfs -o size=256k tmpfs {disk} && exec {GRASPAL} stages=[label]"
                       f" label.train_frames=6 from_run={collected} hydra.run.dir={disk}/run",
                       tmp_path)
    one_line(out, 2, f"{disk}/run/label/", "No space left on device")


def test_a_read_only_run_directory_is_refused_before_any_work(tmp_path: Path) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    out = in_namespace(f"mount --bind {ro} {ro} && mount -o remount,bind,ro {ro} && exec {GRASPAL} {' '.join(COLLECT)}"
                       f" hydra.run.dir={ro}/run", tmp_path)
    one_line(out, 2, f"hydra.run.dir='{ro}/run'", "not writable")


def test_a_read_only_stage_directory_gives_one_line_naming_the_file(tmp_path: Path, collected: Path) -> None:
    run = started_run(tmp_path / "run")
    (run / "label").mkdir(parents=True)
    out = in_namespace(f"mount --bind {run}/label {run}/label && mount -o remount,bind,ro {run}/label && exec"
                       f" {GRASPAL} stages=[label] label.train_frames=6 from_run={collected}"
                       f" hydra.run.dir={run}", tmp_path)
    one_line(out, 2, f"{run}/label/", "Read-only file system")
    assert json.loads((run / "manifest.json").read_text())["stages"]["label"]["status"] == "failed"
