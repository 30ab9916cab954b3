"""Where Hydra puts a job, and the record it keeps there.

The command line's output options are checked before Hydra makes any directory; a sweep's job must lie in
its sweep directory; and Hydra's record of the job (``.hydra/config.yaml``, ``hydra.yaml``,
``overrides.yaml``) is written by graspal once the run is accepted (``hydra.output_subdir`` is null), so a
command refused for another config, or by another process's lock, leaves the record of what the run did.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from graspal import atomic
from graspal.errors import ConfigError
from graspal.rundir import check_dir

OUTPUT_DIRS = ("hydra.run.dir", "hydra.sweep.dir")  # Hydra creates them before graspal's code runs
NAMES = ("hydra.sweep.subdir", "hydra.job.name")  # a job's folder in its sweep, the job log's file name
OWNED = {"hydra.output_subdir": "graspal writes the job's record (.hydra/) itself, once the run is accepted"}
RECORD = ".hydra"


def _inside(text: str) -> bool:
    """Whether a relative path stays below the folder it is relative to."""
    normal = os.path.normpath(text)
    return not os.path.isabs(text) and normal != ".." and not normal.startswith(f"..{os.sep}")


def check_output_dirs(argv: list[str]) -> None:
    """The command line's Hydra output options, checked before Hydra creates anything (the text before a
    ``${…}`` interpolation is what is checked)."""
    for arg in argv:
        key, equals, value = arg.lstrip("+~").partition("=")
        literal = value.split("${", 1)[0]
        if key in OWNED:
            raise ConfigError(f"{key}: set by graspal ({OWNED[key]})")
        if key in OUTPUT_DIRS and equals:
            check_dir(key, literal or (value and "."), exists=False)
        if key in NAMES and equals and (not value or not _inside(literal or ".")):
            raise ConfigError(f"{key}={value!r}: expected a relative name that stays inside the sweep directory")


def check_job_dir(output_dir: Path, sweep_dir: Path | None) -> None:
    """A sweep's job directory lies in its sweep directory (``hydra.sweep.subdir`` set in a config file)."""
    if sweep_dir is None:
        return
    top, job = Path(os.path.realpath(sweep_dir)), Path(os.path.realpath(output_dir))
    if top not in job.parents:
        raise ConfigError(f"hydra.sweep.subdir: puts the job in {job}, outside its sweep directory {top};"
                          " expected a folder inside it")


def write_record(cfg: DictConfig, hydra_cfg: DictConfig, root: Path) -> None:
    """Hydra's three files of the job in ``<root>/.hydra``, each written atomically."""
    parts: dict[str, Any] = {"config.yaml": cfg, "hydra.yaml": OmegaConf.create({"hydra": hydra_cfg}),
                             "overrides.yaml": hydra_cfg.overrides.task}
    (root / RECORD).mkdir(exist_ok=True)
    for name, node in parts.items():
        atomic.write_bytes(root / RECORD / name, OmegaConf.to_yaml(node).encode())
