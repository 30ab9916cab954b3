"""The run's config schema: top-level keys and one section per stage (stored in Hydra's ConfigStore).

Plugin groups (backend, controller, network, motivator) are checked separately against their
plugin classes' own ``Config`` (graspal.schema). Ranges are checked in ``__post_init__``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

from hydra.core.config_store import ConfigStore

from graspal.errors import require
from graspal.evaluation.significance import TESTS
from graspal.query.config import QueryConfig
from graspal.training.config import TrainConfig

STAGE_ORDER = ("collect", "label", "train", "query", "report")


@dataclass
class FabricConfig:
    """Lightning Fabric settings for the whole run."""

    accelerator: str = "auto"  # "auto" takes a GPU when one is present, else the CPU
    precision: str = "32-true"  # Fabric precision, e.g. "32-true", "bf16-mixed"


@dataclass
class CollectConfig:
    """collect: run trials on the backend and record them to MCAP (001 §II-C, 000 §IV-C)."""

    trials: int = 60  # N trials in all (training scenes and novel-object scenes)
    test_fraction: float = 0.25  # share of the N trials set on novel test objects (000: 127 of 512)
    workers: int = 1  # K parallel workers, one backend client and one MCAP shard each; 0: one per core (at most the backend's)

    def __post_init__(self) -> None:
        require(self.trials > 0, "trials", self.trials, "a positive number of trials")
        require(0.0 <= self.test_fraction < 1.0, "test_fraction", self.test_fraction, "a fraction in [0, 1)")
        require(self.workers >= 0, "workers", self.workers, "a number of workers, or 0 for one per core")


@dataclass
class LabelConfig:
    """label: re-derive γ from the traces (000 eq. 1, the controller's ε1, ε2) and build the dataset."""

    train_frames: int = 20  # frames kept per training trial (000 §IV-C: 20)
    test_frames: int = 10  # frames kept per novel-object test trial (000 §IV-C: 10)

    def __post_init__(self) -> None:
        require(self.train_frames > 0, "train_frames", self.train_frames, "a positive number of frames")
        require(self.test_frames > 0, "test_frames", self.test_frames, "a positive number of frames")


@dataclass
class ReportConfig:
    """report: curves, ALC tables and significance of this run (or of a sweep with `graspal report`)."""

    query_times: list[float] = field(default_factory=lambda: [30.0, 1.0])  # t of Q_t in seconds (000: 30, 1)
    test: str = "unpaired"  # Table I's test: "unpaired" (000's randomization test) or "paired" (sign flips over seeds)
    count_update: bool = False  # Q_t adds the network's update to CT (named Q_t+update; 000's Q_t does not)

    def __post_init__(self) -> None:
        for t in self.query_times:
            require(t >= 0, "query_times", self.query_times, "non-negative seconds per query")
        require(self.test in TESTS, "test", self.test, f"one of {', '.join(TESTS)}")


@dataclass
class RootConfig:
    """Top level of a graspal run."""

    seed: int = 0  # seeds trials, labels' frame choice, network init and queries
    stages: list[str] = field(default_factory=lambda: list(STAGE_ORDER))  # which stages to run, in order
    from_run: Optional[str] = None  # an earlier run directory whose artifacts later stages may read
    fabric: FabricConfig = field(default_factory=FabricConfig)
    collect: CollectConfig = field(default_factory=CollectConfig)
    label: LabelConfig = field(default_factory=LabelConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    query: QueryConfig = field(default_factory=QueryConfig)
    report: ReportConfig = field(default_factory=ReportConfig)
    backend: Any = None
    controller: Any = None
    network: Any = None
    motivator: Any = None


def store() -> None:
    """Register the schema as ``graspal_schema`` for conf/config.yaml's defaults list."""
    ConfigStore.instance().store(name="graspal_schema", node=RootConfig)
