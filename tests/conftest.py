"""Shared fixtures: configs composed as the `graspal` command does, a collected run, the command itself."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Callable

import pytest
from hydra import compose, initialize_config_module
from omegaconf import DictConfig, open_dict

from graspal.app.cli import STAGES  # importing it stores the config schema
from graspal.app.orchestrator import run_pipeline

REPO = Path(__file__).resolve().parents[1]


SMALL_QUERY = ["query.budget=13", "query.subset_size=6", "query.evaluation_size=4", "query.batch_size=16",
               "query.initial_steps=5", "query.steps=1"]
SMALL_TRAIN = ["trainer.max_epochs=2", "train.batch_size=32"]


def compose_run(overrides: list[str] | None = None) -> DictConfig:
    """The config the `graspal` command would compose from ``overrides`` (without its hydra section)."""
    with initialize_config_module("graspal.app.conf.app", version_base="1.3"):
        cfg = compose("config", overrides=overrides or [])
    with open_dict(cfg):
        cfg.pop("hydra", None)
    return cfg


@pytest.fixture
def make_config() -> Callable[[list[str] | None], DictConfig]:
    return compose_run


@pytest.fixture(scope="session")
def collected(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A run with 40 collected and labelled pybullet trials (the main job's split: 25 training scenes, 15
    novel-object scenes, 5 each of validation, sealed test and near-twin objects)."""
    root = tmp_path_factory.mktemp("collected")
    cfg = compose_run(["+backend=pybullet", "stages=[collect,label]", "collect.trials=40", "collect.workers=1",
                       "label.train_frames=6"])
    run_pipeline(cfg, root, STAGES)
    return root


def run_graspal(*args: str, cwd: Path, env: dict[str, str] | None = None, timeout: float = 600) -> subprocess.CompletedProcess:
    """Run the installed `graspal` command as a user would."""
    full_env = {**os.environ, **(env or {}), "PYTHONUNBUFFERED": "1"}
    exe = Path(sys.executable).with_name("graspal")
    return subprocess.run([str(exe), *args], cwd=cwd, env=full_env, capture_output=True, text=True, timeout=timeout)
