"""Fault suite, bad options and paths: each refused before any work in one line naming the key, nothing
created (neither the run directory nor a path given as an input)."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import compose_run, run_graspal
from fault_helpers import one_line, refused

from graspal.cli import STAGES
from graspal.orchestrator import run_pipeline

LONG = "a" * 5000
BAD_OPTIONS = [  # (overrides, what the line must name)
    (["seed=-1"], ["seed=-1", "[0, 4294967295]"]),
    (["seed=4294967296"], ["seed=4294967296"]),
    (["fabric.accelerator=tpu"], ["fabric.accelerator='tpu'", "auto, cpu"]),
    (["fabric.accelerator=quantum"], ["fabric.accelerator='quantum'"]),
    (["fabric.precision=7-bit"], ["fabric", "precision='7-bit'"]),
    (["stages=[]"], ["stages=[]", "at least one of"]),
    (["stages=[colect]"], ["unknown stage 'colect'"]),
    (["stages=[label]"], ["needs the artifacts of stage 'collect'"]),
    (["collect.trials=0"], ["collect.trials=0", "positive"]),
    (["collect.novel_fraction=1.0"], ["collect.novel_fraction=1.0"]),
    (["collect.workers=-1"], ["collect.workers=-1"]),
    (["label.train_frames=0"], ["label.train_frames=0"]),
    (["motivator=mein", "motivator.radius=-0.1"], ["motivator.radius=-0.1", "expected list[float]"]),
    (["motivator=mein", "motivator.radius=[1,2]"], ["motivator.radius=[1.0, 2.0]", "expected 7"]),
    (["motivator=mein", "motivator.samples=x"], ["motivator.samples='x'", "expected int"]),
    (["+motivator.nonsense=1"], ["motivator.nonsense: unknown key"]),
]


@pytest.mark.parametrize("overrides, names", BAD_OPTIONS, ids=[" ".join(o) for o, _ in BAD_OPTIONS])
def test_a_bad_option_is_refused_in_one_line_before_any_work(tmp_path: Path, overrides: list[str],
                                                             names: list[str]) -> None:
    cfg = compose_run(["+backend=pybullet", "stages=[collect,label]", "collect.trials=2", *overrides])
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), *names)
    assert not (tmp_path / "run").exists()


def _file(tmp_path: Path) -> str:
    (tmp_path / "a_file").write_text("not a run")
    return str(tmp_path / "a_file")


BAD_FROM_RUN = {  # name -> (path given, what the line must name)
    "missing": (lambda t: str(t / "nowhere" / "run"), ["no such directory"]),
    "a file": (_file, ["a file; expected a directory"]),
    "an empty directory": (lambda t: str(t), ["not a graspal run directory"]),
    "under /proc": (lambda t: "/proc/self/graspal-run", ["under /proc"]),
    "/sys": (lambda t: "/sys", ["under /sys"]),
    "5,000 characters": (lambda t: str(t / LONG), ["characters)': expected a path of at most 4095"]),
    "a 300-character part": (lambda t: str(t / ("b" * 300) / "run"), ["each part at most 255"]),
}


@pytest.mark.parametrize("case", list(BAD_FROM_RUN))
def test_from_run_is_checked_and_never_created(tmp_path: Path, case: str) -> None:
    make, names = BAD_FROM_RUN[case]
    given = make(tmp_path)
    cfg = compose_run(["+backend=pybullet", "stages=[label]", f"from_run={given}"])
    text = refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), "from_run=", *names)
    assert len(text) < 400  # a long path is shortened in the line
    assert not (tmp_path / "run").exists()
    if case == "missing":
        assert not (tmp_path / "nowhere").exists()


BAD_RUN_DIR = {
    "under /proc": (lambda t: Path("/proc/self/run"), ["under /proc"]),
    "a file": (lambda t: Path(_file(t)), ["a file"]),
    "5,000 characters": (lambda t: t / LONG, ["at most 4095"]),
}


@pytest.mark.parametrize("case", list(BAD_RUN_DIR))
def test_the_run_directory_is_checked_before_it_is_made(tmp_path: Path, case: str) -> None:
    make, names = BAD_RUN_DIR[case]
    cfg = compose_run(["+backend=pybullet", "stages=[collect]", "collect.trials=2"])
    refused(lambda: run_pipeline(cfg, make(tmp_path), STAGES), "run directory=", *names)


@pytest.mark.parametrize("value, names", [
    ("/proc/graspal-run", ["hydra.run.dir='/proc/graspal-run'", "under /proc"]),
    (LONG, ["hydra.run.dir=", "at most 4095"]),
], ids=["under /proc", "5,000 characters"])
def test_the_command_checks_hydra_run_dir_before_hydra_makes_it(tmp_path: Path, value: str,
                                                                names: list[str]) -> None:
    out = run_graspal("+backend=pybullet", "stages=[collect]", f"hydra.run.dir={value}", cwd=tmp_path)
    one_line(out, 2, *names)
    assert not list(tmp_path.iterdir())


def test_stages_in_any_order_run_in_pipeline_order(tmp_path: Path, collected: Path) -> None:
    """stages=[train,label] runs label then train; the manifest records them in that order."""
    cfg = compose_run(["stages=[train,label]", f"from_run={collected}", "trainer.max_epochs=1", "train.batch_size=32",
                       "label.train_frames=6"])
    out = run_pipeline(cfg, tmp_path / "run", STAGES)
    assert list(out) == ["label", "train"]
    import json
    manifest = json.loads((tmp_path / "run" / "manifest.json").read_text())
    assert manifest["stages"]["train"]["inputs"]["label"] == str(tmp_path / "run" / "label")
