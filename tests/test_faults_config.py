"""Fault suite, bad options and paths: each refused before any work in one line naming the key, nothing
created (neither the run directory nor a path given as an input)."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import compose_run, run_graspal
from fault_helpers import copy_run, one_line, refused, run_blocked, started_run

from graspal.app.cli import STAGES
from graspal.app.orchestrator import run_pipeline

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


# --- what Hydra refuses, and sections of stages that do not run: one line, exit 2, nothing left behind ------------

HYDRA_REFUSALS = {  # arguments -> what the line names
    "an unknown key": (["collect.bogus=1"], ["collect.bogus: unknown key", "trials, workers"]),
    "an unknown key, near a known one": (["motivatr=me"], ["motivatr: unknown key", "did you mean 'motivator'?"]),
    "a value of the wrong type": (["collect.trials=abc"], ["collect.trials='abc': expected int"]),
    "an unknown group option": (["network=conv7"],
                                ["network=conv7", "Available options in 'network': conv1, conv3, conv5"]),
    "a lightning-hydra-template callback": (["callbacks=early_stopping"],
                                            ["callbacks=early_stopping", "Available options in 'callbacks': default,"
                                             " lr_monitor, model_summary; the train stage runs Lightning's"
                                             " EarlyStopping and ModelCheckpoint itself", "train.patience"]),
    "the group option's old name": (["callbacks=none"], ["callbacks=none", "is now callbacks=default"]),
    "an override Hydra cannot parse": (["collect.trials=[1"], ["collect.trials=[1", "expected key=value"]),
    "a renamed option": (["train.epochs=3"], ["train.epochs: renamed trainer.max_epochs"]),
    "an unknown Trainer option": (["trainer.bogus=1"], ["trainer.bogus: unknown key", "+trainer.bogus=…"]),
    "a task_name out of outputs/": (["task_name=../up"], ["task_name='../up'", "inside outputs/"]),
    "two of Hydra's modes": (["-m", "--cfg", "job"], ["--multirun and --cfg: one at a time"]),
}


@pytest.mark.parametrize("case", list(HYDRA_REFUSALS))
def test_what_hydra_refuses_is_one_line_and_exit_2_leaving_nothing(tmp_path: Path, case: str) -> None:
    args, names = HYDRA_REFUSALS[case]
    one_line(run_graspal("+backend=pybullet", "stages=[train]", *args, cwd=tmp_path), 2, *names)
    assert not list(tmp_path.iterdir())


UNRUN_SECTIONS = [  # overrides of a section whose stage is not chosen (stages=[label]) -> what the line names
    (["+collect.bogus=1"], ["collect.bogus: unknown key"]),
    (["collect.trials=-1"], ["collect.trials=-1"]),
    (["+train.epochs=3"], ["train.epochs: renamed trainer.max_epochs"]),
    (["train.batch_size=0"], ["train.batch_size=0"]),
    (["trainer.max_epochs=0"], ["trainer.max_epochs=0"]),
    (["+bogus=1"], ["bogus: unknown key", "the run takes"]),
]


@pytest.mark.parametrize("overrides, names", UNRUN_SECTIONS, ids=[" ".join(o) for o, _ in UNRUN_SECTIONS])
def test_every_section_is_checked_whether_or_not_its_stage_runs(tmp_path: Path, overrides: list[str],
                                                                names: list[str]) -> None:
    cfg = compose_run(["+backend=pybullet", "stages=[label]", *overrides])
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), *names)
    assert not (tmp_path / "run").exists()


CHEAP_REFUSALS = {  # a command refused before its work needs a library: overrides -> what the line names
    "a section": (["collect.trials=-1"], ["collect.trials=-1"]),
    "a network's option": (["network.dropout=7"], ["network.dropout=7"]),
    "an ALBL arm's option": (["motivator=albl", "+motivator.arms.me.bogus=1"], ["motivator.arms.me", "bogus"]),
    "the Trainer's numbers": (["trainer.max_epochs=0"], ["trainer.max_epochs=0"]),
}


@pytest.mark.parametrize("case", list(CHEAP_REFUSALS))
def test_a_refusal_comes_before_torch_lightning_or_pybullet_load(tmp_path: Path, case: str) -> None:
    """Only the Trainer's own arguments need Lightning to judge them (last in the plan): any other refusal is
    made with the heavy libraries blocked, in about a second instead of the seven their loading takes."""
    overrides, names = CHEAP_REFUSALS[case]
    out = run_blocked("+backend=pybullet", "stages=[collect]", *overrides, cwd=tmp_path)
    assert "BLOCKED" not in out.stderr, out.stderr[-2000:]
    one_line(out, 2, *names)


def test_a_run_made_with_another_config_is_refused_before_torch_loads(tmp_path: Path, collected: Path) -> None:
    run = copy_run(collected, tmp_path / "run")  # collected with collect.trials=40
    out = run_blocked("+backend=pybullet", "stages=[collect]", "collect.trials=3", f"hydra.run.dir={run}", cwd=tmp_path)
    assert "BLOCKED" not in out.stderr, out.stderr[-2000:]
    one_line(out, 2, "made with another config")


def test_a_section_of_a_stage_not_run_is_refused_by_the_command(tmp_path: Path) -> None:
    one_line(run_graspal("+backend=pybullet", "stages=[train]", "collect.trials=-1", cwd=tmp_path), 2,
             "collect.trials=-1")
    assert not list(tmp_path.iterdir())


def test_a_refused_rerun_leaves_its_run_directory_as_it_was(tmp_path: Path) -> None:
    """A run directory a refused command enters: nothing added (no lock), its job log as long as before."""
    run = started_run(tmp_path / "run")
    (run / "graspal.log").write_text("an earlier attempt's log\n")
    before = {p.name: p.read_bytes() for p in run.iterdir()}
    one_line(run_graspal(f"hydra.run.dir={run}", cwd=tmp_path), 2, "need a backend")
    assert {p.name: p.read_bytes() for p in run.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_trainer_options_override_without_a_plus_and_reach_the_trainer(tmp_path: Path) -> None:
    from graspal.app.trainer_groups import check_trainer, trainer_factory
    from graspal.training.trainer import build_trainer

    args = ["trainer=cpu", "trainer.gradient_clip_val=1.0", "trainer.deterministic=true",
            "trainer.accumulate_grad_batches=2", "trainer.precision=64-true"]
    out = run_graspal("stages=[train]", *args, "--cfg", "job", cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "gradient_clip_val: 1.0" in out.stdout and "deterministic: true" in out.stdout
    cfg = compose_run(args)
    check_trainer(cfg.trainer)
    trainer = build_trainer(trainer_factory(cfg.trainer), [], [], None)
    assert (trainer.gradient_clip_val, trainer.accumulate_grad_batches) == (1.0, 2)
    assert type(trainer.accelerator).__name__ == "CPUAccelerator" and trainer.precision == "64-true"


def test_the_trainer_group_lists_lightning_s_own_defaults(tmp_path: Path) -> None:
    """Each option of trainer/default.yaml is a Trainer argument at Lightning's default, but those graspal chooses."""
    import inspect

    import lightning as L

    chosen = {"max_epochs", "accelerator", "precision", "log_every_n_steps", "enable_model_summary"}
    options = {k: v for k, v in compose_run().trainer.items() if k != "_target_"}
    defaults = inspect.signature(L.Trainer.__init__).parameters
    assert {"gradient_clip_val", "deterministic", "precision", "accumulate_grad_batches", "benchmark"} <= set(options)
    for key, value in options.items():
        assert key in defaults, key
        assert key in chosen or value == defaults[key].default, (key, value, defaults[key].default)
