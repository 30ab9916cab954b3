"""Lightning's config groups (trainer, logger, callbacks), with real runs on the collected pybullet trials.

The TensorBoard event files are read back with TensorBoard's own EventAccumulator; the CSV logger's
file with the csv module.
"""

from __future__ import annotations

import csv
import io
import json
import os
import warnings
from pathlib import Path

import pytest
from conftest import SMALL_QUERY, STAGES, compose_run, run_graspal
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
from tensorboard.plugins.hparams.plugin_data_pb2 import HParamsPluginData

from graspal.app.orchestrator import make_fabric, run_pipeline
from graspal.app.trainer_groups import check_trainer, trainer_factory
from graspal.core import artifacts
from graspal.core.errors import ConfigError
from graspal.training.trainer import build_trainer

SMALL = ["network=conv1", "train.batch_size=32", *SMALL_QUERY]


def filled(rows) -> list[dict[str, str]]:
    """CSV rows without their empty cells (a later header adds columns)."""
    return [{k: v for k, v in row.items() if v} for row in rows]


def events(log_dir: Path) -> EventAccumulator:
    accumulator = EventAccumulator(str(log_dir), size_guidance={"scalars": 0, "tensors": 0})
    accumulator.Reload()
    return accumulator


def hyperparameters(accumulator: EventAccumulator) -> dict[str, object]:
    """The hparams of the event file's HParams session, as plain values."""
    content = accumulator.PluginTagToContent("hparams")["_hparams_/session_start_info"]
    hparams = HParamsPluginData.FromString(content).session_start_info.hparams
    return {k: v.WhichOneof("kind") and getattr(v, v.WhichOneof("kind")) for k, v in hparams.items()}


def test_graspal_logs_the_query_curve_and_the_config_to_tensorboard(tmp_path: Path, collected: Path) -> None:
    run = tmp_path / "run"
    out = run_graspal("stages=[train,query,report]", f"from_run={collected}", "trainer.max_epochs=3",
                      "logger=tensorboard", "tags=[a,b]", "task_name=grasp-demo", f"hydra.run.dir={run}", *SMALL,
                      cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "srun" not in out.stderr  # graspal's Trainer and Fabric name their cluster environment
    tensorboard = events(run / "logs" / "tensorboard")
    curve = artifacts.read_curve(run / "query")
    for column in ("accuracy", "selection_s", "update_s"):
        logged = tensorboard.Scalars(f"query/{column}")
        assert [e.step for e in logged] == [r.query for r in curve]
        assert [e.value for e in logged] == pytest.approx([getattr(r, column) for r in curve], rel=1e-6, abs=1e-7)
    epoch, val_accuracy = artifacts.read_metrics(run / "train")
    assert list(epoch) == [1, 2, 3]
    assert [e.value for e in tensorboard.Scalars("val_accuracy")] == pytest.approx(list(val_accuracy))
    assert [e.value for e in tensorboard.Scalars("epoch")][-1] == 3  # counted from 1, as train/epochs.csv
    hparams = hyperparameters(tensorboard)
    assert hparams["trainer/max_epochs"] == 3 and hparams["task_name"] == "grasp-demo"
    assert hparams["tags"] == str(["a", "b"]) and hparams["query/budget"] == 13
    assert not (run / "logs" / "csv").exists() and not (run / "train" / "logs").exists()  # logger=tensorboard alone
    manifest = json.loads((run / "manifest.json").read_text())
    assert {(s["task_name"], tuple(s["tags"])) for s in manifest["stages"].values()} == {("grasp-demo", ("a", "b"))}
    (threads,) = {s["torch_threads"] for s in manifest["stages"].values()}  # every stage records its count
    assert f"Task: grasp-demo. Tags: a, b. Torch threads: {threads} (results depend on the count)." in (
        run / "report" / "report.md").read_text()


def test_one_csv_metrics_file_is_appended_by_each_invocation(tmp_path: Path, collected: Path) -> None:
    common = [f"from_run={collected}", "trainer.max_epochs=2", "trainer.log_every_n_steps=2", *SMALL]
    run_pipeline(compose_run(["stages=[train]", *common]), tmp_path, STAGES)
    metrics = tmp_path / "logs" / "csv" / "metrics.csv"
    first = filled(csv.DictReader(io.StringIO(metrics.read_text())))
    run_pipeline(compose_run(["stages=[train,query]", *common]), tmp_path, STAGES)  # train is done: skipped
    assert [p.relative_to(tmp_path) for p in tmp_path.rglob("metrics.csv")] == [Path("logs/csv/metrics.csv")]
    with open(metrics) as f:
        rows = list(csv.DictReader(f))
    assert filled(rows)[:len(first)] == first and len(rows) > len(first)  # the first invocation's rows kept
    epochs = [r for r in rows if r["val_accuracy"]]
    with open(artifacts.METRICS.at(tmp_path / "train")) as f:
        history = list(csv.DictReader(f))
    assert [float(r["epoch"]) for r in epochs] == [1.0, 2.0]  # counted from 1, as train/epochs.csv
    assert [float(r["val_accuracy"]) for r in epochs] == pytest.approx([float(r["val_accuracy"]) for r in history])
    assert all(float(r["epoch"]) >= 1 for r in rows if r["train_loss_step"])
    queries = [r for r in rows if r["query/accuracy"]]
    curve = artifacts.read_curve(tmp_path / "query")
    assert [int(r["step"]) for r in queries] == [c.query for c in curve]
    assert [float(r["query/accuracy"]) for r in queries] == [c.accuracy for c in curve]
    assert any(r["train/novel_object_accuracy_per_sample"] for r in rows)  # the first invocation's stage figures
    assert any(r["query/final_accuracy"] for r in rows)  # the second's
    hparams = (tmp_path / "logs" / "csv" / "hparams.yaml").read_text()
    assert "max_epochs: 2" in hparams and "task_name: graspal" in hparams


@pytest.mark.parametrize(("override", "message"), [
    ("+trainer.gradient_clip=1", r"trainer.gradient_clip: not an argument of lightning.pytorch.Trainer"),
    ("+trainer.devices=2", r"trainer.devices: set by graspal \(the train stage runs in one process"),
    ("trainer.max_epochs=0", r"trainer.max_epochs=0: expected a positive number of epochs"),
    ("trainer.gradient_clip_algorithm=sideways", r"trainer \(accelerator=.*\): `gradient_clip_algorithm` sideways"),
    ("logger.csv._target_=graspal.nowhere.Logger", r"logger.csv._target_=.graspal.nowhere.Logger.: cannot import it"),
    ("callbacks=lr_monitor callbacks.lr_monitor.logging_interval=hourly",
     r"callbacks.lr_monitor \(lightning.pytorch.callbacks.LearningRateMonitor\): logging_interval should be"),
    ("+callbacks.stop._target_=lightning.pytorch.callbacks.EarlyStopping +callbacks.stop.monitor=val_loss",
     r"callbacks.stop: an EarlyStopping; the train stage stops early itself, .*: set train.patience"),
    ("+callbacks.best._target_=lightning.pytorch.callbacks.ModelCheckpoint +callbacks.best.monitor=val_accuracy"
     " +callbacks.best.mode=max", r"callbacks.best: a ModelCheckpoint on val_accuracy, max, every epoch, as the"),
    ("+callbacks.mine._target_=lightning.pytorch.callbacks.ModelCheckpoint +callbacks.mine.dirpath=.",
     r"callbacks.mine.dirpath='.': the train stage's own directory, where its best.ckpt and last.ckpt lie"),
])
def test_bad_lightning_options_are_refused_before_any_work(tmp_path: Path, collected: Path, override: str,
                                                           message: str) -> None:
    cfg = compose_run(["stages=[train]", f"from_run={collected}", *override.split()])
    with pytest.raises(ConfigError, match=message):
        run_pipeline(cfg, tmp_path, STAGES)
    assert not (tmp_path / "train").exists()


def test_no_srun_warning_where_slurm_is_installed(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """With an ``srun`` on PATH (as on a Slurm machine) Lightning's own detection warns; graspal's does not."""
    srun = tmp_path / "srun"
    srun.write_text("#!/bin/sh\nexit 0\n")
    srun.chmod(0o755)
    monkeypatch.setenv("PATH", f"{tmp_path}:{os.environ['PATH']}")
    for key in ("SLURM_NTASKS", "SLURM_JOB_NAME"):
        monkeypatch.delenv(key, raising=False)
    import lightning as L

    with pytest.warns(UserWarning, match="srun"):
        L.Trainer(logger=False, accelerator="cpu", devices=1)  # the warning graspal must keep from its users
    cfg = compose_run(["~logger", "fabric.accelerator=cpu"])
    check_trainer(cfg.trainer)
    with warnings.catch_warnings():
        warnings.filterwarnings("error", message=".*srun.*")
        build_trainer(trainer_factory(cfg.trainer), [], [], tmp_path)
        make_fabric(cfg, tmp_path)


def test_graspals_trainer_logs_lightnings_setup_but_not_its_advertisement(tmp_path: Path) -> None:
    import logging

    import lightning as L
    from lightning.fabric.plugins.environments import LightningEnvironment

    seen: list[str] = []
    handler = logging.Handler()
    handler.emit = lambda record: seen.append(record.getMessage())  # type: ignore[method-assign]
    rank_zero = logging.getLogger("lightning.pytorch.utilities.rank_zero")
    rank_zero.addHandler(handler)
    try:
        cfg = compose_run(["~logger", "fabric.accelerator=cpu"])
        build_trainer(trainer_factory(cfg.trainer), [], [], tmp_path)
        graspals = list(seen)
        for f in list(rank_zero.filters):  # the same Trainer without graspal's filter tells the tip
            rank_zero.removeFilter(f)
        seen.clear()
        L.Trainer(logger=False, accelerator="cpu", devices=1, plugins=[LightningEnvironment()])  # as graspal's: no
        # Slurm detection, whose "srun is available" warning a machine with Slurm installed would print
    finally:
        rank_zero.removeHandler(handler)
    assert any("GPU available" in m for m in graspals) and not any("Tip" in m for m in graspals)
    assert any("Tip" in m for m in seen)
