"""Backend ``dataset`` over real shards: where it looks, in which order, and what it refuses."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_recording import CONFIG, assert_same_trial, foreign_shard, synthetic_trial

from graspal.app.schema import build
from graspal.backends.base import RecordedBackend
from graspal.backends.dataset import DatasetBackend
from graspal.core.errors import ConfigError
from graspal.recording import ShardError, ShardWriter

TARGET = "graspal.backends.dataset.DatasetBackend"


def collect_dir(run: Path) -> Path:
    """A run directory whose collect/ holds shards 0, 2, 10 (one trial each) and a leftover .part file."""
    collect = run / "collect"
    for worker in (10, 2, 0):
        with ShardWriter(collect / f"shard-{worker}.mcap", CONFIG) as writer:
            writer.write(synthetic_trial(worker, n_frames=2))
    (collect / "shard-3.mcap.part").write_bytes(b"killed before its header was renamed into place")
    return collect


def test_shard_directory_or_run_directory(tmp_path: Path) -> None:
    collect = collect_dir(tmp_path / "run")
    names = ["shard-0.mcap", "shard-2.mcap", "shard-10.mcap"]
    for path in (collect, tmp_path / "run"):
        backend = build({"_target_": TARGET, "path": str(path)}, "backend")
        assert isinstance(backend, RecordedBackend)
        assert [f.name for f in backend.trial_files()] == names
        assert all(f.parent == collect.absolute() for f in backend.trial_files())
    trials = list(backend.trials())
    assert [t.trial_id for t in trials] == [0, 2, 10]
    assert_same_trial(trials[1], synthetic_trial(2, n_frames=2))


def test_missing_empty_and_unreadable_paths_are_named(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="backend.path"):
        build({"_target_": TARGET}, "backend")
    with pytest.raises(ConfigError, match="nowhere.*is not a directory"):
        DatasetBackend(DatasetBackend.Config(path=str(tmp_path / "nowhere")))
    (tmp_path / "empty" / "collect").mkdir(parents=True)
    with pytest.raises(ConfigError, match=r"no \*\.mcap shards in .*empty"):
        DatasetBackend(DatasetBackend.Config(path=str(tmp_path / "empty")))
    collect = collect_dir(tmp_path / "run")
    foreign_shard(collect / "shard-5.mcap", {"format_version": "99"})
    with pytest.raises(ShardError, match=r"shard-5\.mcap: recording format version '99'.*reads version 1, 2"):
        DatasetBackend(DatasetBackend.Config(path=str(tmp_path / "run")))
