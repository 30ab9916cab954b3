"""Fault suite, runs kept apart: a ``_target_`` is checked before it is built, every path a run writes lies in
its run (or sweep) directory, Hydra's record is what the run did, one sweep at a time holds a sweep
directory, a damaged manifest is read as damage, a deleted stage is made again, and a signal at either
edge of the command gives its documented exit."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
from pathlib import Path

import pytest
from conftest import SMALL_QUERY, SMALL_TRAIN, compose_run, run_graspal
from fault_helpers import ENV, GRASPAL, SMALL_IMAGES, finish, one_line, refused, said, start, started_run, wait_for

from graspal.app.cli import STAGES
from graspal.app.orchestrator import run_pipeline
from graspal.app.report.runs import expand_multirun
from graspal.app.rundir import MANIFEST, RunDir

COLLECT = ["+backend=pybullet", "stages=[collect]", "collect.trials=2", "collect.workers=1", *SMALL_IMAGES]
WRITE_TEXT = "pathlib.Path.write_text"


def run_cli(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    return run_graspal(*args, cwd=tmp_path, env={"OMP_NUM_THREADS": "1"})


# --- a _target_ is checked against its group's type before anything is called ---------------------------------

INJECTIONS = {  # name -> (overrides, what the line names)
    "a function as a callback": ([f"+callbacks.x._target_={WRITE_TEXT}", "+callbacks.x._args_=[written]"],
                                 ["callbacks.x._target_", "not a class", "lightning.pytorch.Callback"]),
    "os.system as a callback": (["+callbacks.x._target_=os.system", "+callbacks.x._args_=[true]"],
                                ["callbacks.x._target_='os.system'", "not a class"]),
    "a class that is no callback": (["+callbacks.x._target_=pathlib.Path", "+callbacks.x._args_=[written]"],
                                    ["callbacks.x._target_='pathlib.Path'", "lightning.pytorch.Callback"]),
    "a module that does not import": (["+callbacks.x._target_=no_such_module.Callback"],
                                      ["callbacks.x._target_", "cannot import it"]),
    "os.system as a logger": (["logger.csv._target_=os.system"], ["logger.csv._target_='os.system'", "not a class"]),
    "a class that is no logger": (["logger.csv._target_=pathlib.Path"],
                                  ["logger.csv._target_", "lightning.pytorch.loggers.Logger"]),
    "a function as the trainer": ([f"trainer._target_={WRITE_TEXT}"], ["trainer._target_", "lightning.pytorch.Trainer"]),
}


@pytest.mark.parametrize("case", list(INJECTIONS))
def test_an_injected_target_is_refused_before_it_is_called(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                          case: str) -> None:
    overrides, names = INJECTIONS[case]
    cfg = compose_run(["+backend=pybullet", "stages=[collect,label,train]", "collect.trials=2", *overrides])
    monkeypatch.chdir(tmp_path)
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), *names)
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # nothing called, no run directory left


# --- every path a run writes lies in its run directory ---------------------------------------------------------

ESCAPES = {  # name -> (overrides, what the line names)
    "a logger's save_dir above the run": (["logger.csv.save_dir=../../../escaped"], ["logger.csv.save_dir", "outside"]),
    "a logger's absolute save_dir": (["logger.csv.save_dir=/tmp/graspal-escaped"], ["logger.csv.save_dir", "outside"]),
    "a callback's dirpath": (["+callbacks.ck._target_=lightning.pytorch.callbacks.ModelCheckpoint",
                              "+callbacks.ck.dirpath=../../escaped"], ["callbacks.ck.dirpath", "outside"]),
}


@pytest.mark.parametrize("case", list(ESCAPES))
def test_a_path_out_of_the_run_is_refused_before_any_work(tmp_path: Path, case: str) -> None:
    overrides, names = ESCAPES[case]
    cfg = compose_run([*COLLECT, *overrides])
    refused(lambda: run_pipeline(cfg, tmp_path / "a" / "b" / "run", STAGES), *names)
    assert not (tmp_path / "a").exists() and not (tmp_path / "escaped").exists()


def test_a_link_out_of_the_run_is_outside_it(tmp_path: Path) -> None:
    (started_run(tmp_path / "run") / "logs").symlink_to(tmp_path / "elsewhere")
    cfg = compose_run(COLLECT)
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), "logger.csv.save_dir", "outside")


HYDRA_ESCAPES = {  # name -> (arguments, what the line names)
    "a sweep subdir above the sweep": (["-m", "hydra.sweep.dir=sweep", "hydra.sweep.subdir=../../escape_${hydra.job.num}",
                                        "seed=0,1"], ["hydra.sweep.subdir", "inside the sweep directory"]),
    "an absolute sweep subdir": (["-m", "hydra.sweep.dir=sweep", "hydra.sweep.subdir=/tmp/escape", "seed=0"],
                                 ["hydra.sweep.subdir"]),
    "an empty run dir": (["hydra.run.dir="], ["hydra.run.dir"]),
    "a job name that is a path": (["hydra.job.name=../../escape"], ["hydra.job.name"]),
    "Hydra's own record moved": (["hydra.output_subdir=../escape"], ["hydra.output_subdir", "set by graspal"]),
}


@pytest.mark.parametrize("case", list(HYDRA_ESCAPES))
def test_a_hydra_path_out_of_the_run_is_refused_before_hydra_makes_it(tmp_path: Path, case: str) -> None:
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    args, names = HYDRA_ESCAPES[case]
    one_line(run_cli(work, *args, *COLLECT), 2, *names)  # -m before the overrides
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["a", "b"]  # nothing made, anywhere


def test_a_directory_of_another_program_is_refused_untouched(tmp_path: Path) -> None:
    (tmp_path / ".hydra").mkdir()
    (tmp_path / ".hydra" / "config.yaml").write_text("theirs: 1\n")
    (tmp_path / "notes.txt").write_text("mine\n")
    refused(lambda: run_pipeline(compose_run(COLLECT), tmp_path, STAGES), str(tmp_path), ".hydra", "neither empty")
    assert (tmp_path / ".hydra" / "config.yaml").read_text() == "theirs: 1\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == [".hydra", "notes.txt"]


def test_the_current_directory_as_the_run_is_refused_when_it_holds_other_files(tmp_path: Path) -> None:
    (tmp_path / "paper.tex").write_text("\\begin{document}")
    one_line(run_cli(tmp_path, *COLLECT, "hydra.run.dir=."), 2, "paper.tex", "neither empty nor a graspal run")
    assert sorted(p.name for p in tmp_path.iterdir() if p.suffix != ".log") == ["paper.tex"]


# --- Hydra's record is what the run did ------------------------------------------------------------------------

def test_hydra_s_record_is_the_accepted_run_s_not_a_refused_command_s(tmp_path: Path) -> None:
    run = tmp_path / "run"
    done = run_cli(tmp_path, *COLLECT, f"hydra.run.dir={run}")
    assert done.returncode == 0, done.stderr[-2000:]
    record = {p.name: p.read_text() for p in (run / ".hydra").iterdir()}
    assert sorted(record) == ["config.yaml", "hydra.yaml", "overrides.yaml"]
    assert "collect.trials=2" in record["overrides.yaml"] and "trials: 2" in record["config.yaml"]
    one_line(run_cli(tmp_path, *COLLECT, "collect.trials=3", f"hydra.run.dir={run}"), 2, "made with another config")
    holder = subprocess.Popen(["python3", "-c", "import fcntl, os, sys, time; fd = os.open(sys.argv[1], os.O_RDWR);"
                               " fcntl.flock(fd, fcntl.LOCK_EX); print('held', flush=True); time.sleep(60)",
                               str(run / ".graspal.lock")], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        one_line(run_cli(tmp_path, *COLLECT, "collect.trials=4", f"hydra.run.dir={run}"), 2, "in use by process")
    finally:
        holder.kill()
        holder.wait()
    assert {p.name: p.read_text() for p in (run / ".hydra").iterdir()} == record


# --- one sweep at a time in a sweep directory ------------------------------------------------------------------

def test_a_second_sweep_on_a_live_sweep_directory_is_refused_in_one_line(tmp_path: Path) -> None:
    sweep = tmp_path / "sweep"
    first = start("-m", *COLLECT, f"hydra.sweep.dir={sweep}", "seed=0,1", cwd=tmp_path)
    try:
        wait_for(lambda: (sweep / ".graspal.lock").is_file(), 120, "the first sweep to hold its directory")
        first.send_signal(signal.SIGSTOP)  # held, lock and all, while the second is tried: it meets a live sweep
        try:
            second = run_cli(tmp_path, "-m", *COLLECT, f"hydra.sweep.dir={sweep}", "seed=5")
        finally:
            first.send_signal(signal.SIGCONT)
        one_line(second, 2, str(sweep), "in use by process")
    finally:
        code, err = finish(first)
    assert code == 0, err[-2000:]
    assert sorted(p.name for p in sweep.iterdir() if p.is_dir()) == ["0", "1"]
    for job, seed in (("0", 0), ("1", 1)):
        assert RunDir(sweep / job).done("collect").config["seed"] == seed


# --- the manifest read as what it is ----------------------------------------------------------------------------

DAMAGED_RECORDS = {  # name -> (field, value, what the line names)
    "overrides a number": ("overrides", 5, "overrides=5"),
    "config a string": ("config", "x", "config='x'"),
    "metrics a list": ("metrics", [1, 2], "metrics=[1, 2]"),
    "fingerprint null": ("fingerprint", None, "fingerprint=None"),
    "seconds a string": ("seconds", "fast", "seconds='fast'"),
    "an unknown status": ("status", "finished", "status='finished'"),
    "threads a bool": ("torch_threads", True, "torch_threads=True"),
    "kernels a number": ("torch_kernels", 2, "torch_kernels=2"),
    "cpu a list": ("cpu", ["AMD EPYC"], "cpu=['AMD EPYC']"),
}


@pytest.fixture(scope="module")
def collected_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("runs") / "run"
    run_pipeline(compose_run(COLLECT), root, STAGES)
    return root


@pytest.mark.parametrize("case", list(DAMAGED_RECORDS))
def test_a_manifest_field_of_the_wrong_type_is_named_in_one_line(tmp_path: Path, collected_run: Path,
                                                                 case: str) -> None:
    key, value, shown = DAMAGED_RECORDS[case]
    run = Path(shutil.copytree(collected_run, tmp_path / "run", ignore=shutil.ignore_patterns(".graspal.lock")))
    data = json.loads((run / MANIFEST).read_text())
    data["stages"]["collect"][key] = value
    (run / MANIFEST).write_text(json.dumps(data))
    before = sorted(p.relative_to(run) for p in run.rglob("*"))
    refused(lambda: run_pipeline(compose_run(COLLECT), run, STAGES), str(run / MANIFEST), "'collect'", shown)
    assert sorted(p.relative_to(run) for p in run.rglob("*") if p.name != ".graspal.lock") == before


def test_a_deleted_stage_is_made_again_not_skipped_as_done(tmp_path: Path, collected_run: Path) -> None:
    run = Path(shutil.copytree(collected_run, tmp_path / "run", ignore=shutil.ignore_patterns(".graspal.lock")))
    shards = sorted(p.name for p in (run / "collect").iterdir())
    shutil.rmtree(run / "collect")
    assert RunDir(run).done("collect") is None
    run_pipeline(compose_run(COLLECT), run, STAGES)
    assert sorted(p.name for p in (run / "collect").iterdir()) == shards
    assert RunDir(run).done("collect") is not None


def test_a_stage_directory_linked_out_of_the_run_is_refused_and_nothing_written_there(
        tmp_path: Path, collected_run: Path) -> None:
    run = Path(shutil.copytree(collected_run, tmp_path / "run", ignore=shutil.ignore_patterns(".graspal.lock")))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (run / "label").symlink_to(elsewhere)
    cfg = compose_run([*COLLECT, "stages=[collect,label]"])
    refused(lambda: run_pipeline(cfg, run, STAGES), str(run / "label"), f"a link to {elsewhere}",
            "outside the run directory")
    assert not any(elsewhere.iterdir())


def test_an_input_deleted_from_the_earlier_run_is_missing_not_done(tmp_path: Path, collected_run: Path) -> None:
    earlier = Path(shutil.copytree(collected_run, tmp_path / "earlier", ignore=shutil.ignore_patterns(".graspal.lock")))
    shutil.rmtree(earlier / "collect")
    cfg = compose_run(["+backend=pybullet", "stages=[label]", f"from_run={earlier}"])
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), "needs the artifacts of stage 'collect'")


# --- the report of a run is of that run ------------------------------------------------------------------------

def test_a_run_s_report_holds_its_own_query_not_from_run_s(tmp_path: Path, collected: Path) -> None:
    trained = Path(shutil.copytree(collected, tmp_path / "trained", ignore=shutil.ignore_patterns(".graspal.lock")))
    run_pipeline(compose_run(["+backend=pybullet", "stages=[collect,label,train,query]", "collect.trials=40",
                              "collect.workers=1", "label.train_frames=6", *SMALL_TRAIN, *SMALL_QUERY]), trained, STAGES)
    mine = tmp_path / "mine"
    run_pipeline(compose_run(["stages=[query,report]", f"from_run={trained}", "seed=7", *SMALL_QUERY]),
                 mine, STAGES)
    rows = (mine / "report" / "episodes.csv").read_text().splitlines()[1:]
    assert len(rows) == 1 and rows[0].split(",")[2] == "7", rows  # this run's seed-7 episode alone


# --- a sweep directory's links are not followed into loops ------------------------------------------------------

def test_links_in_a_sweep_directory_count_no_job_twice_and_end(tmp_path: Path) -> None:
    for job in ("0", "1"):
        started_run(tmp_path / job)
    (tmp_path / "loop").symlink_to(tmp_path)
    (tmp_path / "here").symlink_to(".")
    (tmp_path / "0" / "back").symlink_to("..")
    assert expand_multirun(tmp_path) == [tmp_path / "0", tmp_path / "1"]


# --- signals at the edges of the command ------------------------------------------------------------------------

def catches(pid: int, signum: int) -> bool:
    """Whether process ``pid`` has a handler of its own for ``signum`` (/proc's SigCgt mask)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    mask = next((int(line.split()[1], 16) for line in status.splitlines() if line.startswith("SigCgt:")), 0)
    return bool(mask >> (signum - 1) & 1)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_while_the_command_starts_gives_its_exit_and_one_line(tmp_path: Path, signum: int) -> None:
    """Once graspal's first module has run (the interpreter's own start-up is Python's), while hydra, torch
    and the plugins are still loading."""
    proc = subprocess.Popen([GRASPAL, *COLLECT], cwd=tmp_path, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    wait_for(lambda: catches(proc.pid, signal.SIGTERM), 60, "graspal's signal handlers")
    os.kill(proc.pid, signum)
    code, err = finish(proc)
    assert code == 128 + signum, err[-2000:]
    assert said(err) == [f"graspal: interrupted by {signal.Signals(signum).name}"]


def test_a_signal_as_the_command_shuts_down_gives_its_exit_without_a_traceback(tmp_path: Path) -> None:
    """SIGTERM once the last stage has ended: the exit code is SIGTERM's and nothing is "ignored" on stderr."""
    run = tmp_path / "run"
    proc = start(*COLLECT, f"hydra.run.dir={run}", cwd=tmp_path)
    line = ""
    while "graspal: results in" not in line:
        line = proc.stdout.readline()
        assert line or proc.poll() is None, proc.stderr.read()[-2000:]
    os.kill(proc.pid, signal.SIGTERM)
    code, err = finish(proc)
    assert code in (0, 128 + signal.SIGTERM), err[-2000:]
    assert "Exception ignored" not in err and "Traceback" not in err
    assert RunDir(run).done("collect") is not None


@pytest.mark.parametrize("link", ["dangling", "loop"])
def test_a_broken_link_as_the_run_directory_is_refused_in_one_line(tmp_path: Path, link: str) -> None:
    target = tmp_path / "nowhere" if link == "dangling" else tmp_path / "run"
    (tmp_path / "run").symlink_to(target)
    one_line(run_cli(tmp_path, *COLLECT, f"hydra.run.dir={tmp_path / 'run' / 'job'}"), 2, "hydra.run.dir",
             "a link to nothing, or a loop of links")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_a_run_directory_deleted_during_collect_is_one_line_and_a_rerun_collects_again(tmp_path: Path) -> None:
    run = tmp_path / "run"
    args = ["+backend=pybullet", "stages=[collect]", "collect.trials=5", "collect.workers=1", *SMALL_IMAGES,
            f"hydra.run.dir={run}"]
    proc = start(*args, cwd=tmp_path)
    wait_for(lambda: (run / "collect" / "shard-0.mcap").is_file(), 120, "the first shard")
    shutil.rmtree(run)
    one_line(finish(proc), 2, "collect: the shards in", "were they deleted while it ran")
    run_pipeline(compose_run(args[:-1]), run, STAGES)  # the rerun: in this process, to spare a start-up
    assert RunDir(run).done("collect").metrics["trials"] == 5
