"""Where Hydra puts a job, and the record it keeps there.

The command line's output options are checked before Hydra makes any directory; a sweep's job must lie in
its sweep directory; and Hydra's record of the job (``.hydra/config.yaml``, ``hydra.yaml``,
``overrides.yaml``) is written by graspal once the run is accepted (``hydra.output_subdir`` is null), so a
command refused for another config, or by another process's lock, leaves the record of what the run did.
A refused run leaves its directory as it found it: :class:`JobDirWatch` notes, before Hydra makes the
directory, what was there, and :func:`discard` takes away what the refused command added (the directory and
its parents where they are new, the lock, the job log or the lines it added to one).
"""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

from graspal.app.rundir import LOCK, RunDir, RunLocked, check_dir
from graspal.core import atomic
from graspal.core.errors import ConfigError

OUTPUT_DIRS = ("hydra.run.dir", "hydra.sweep.dir")  # Hydra creates them before graspal's code runs
NAMES = {  # names that become part of a path, and the folder each must stay inside
    "hydra.sweep.subdir": "the sweep directory",  # a job's folder in its sweep
    "hydra.job.name": "the run directory",  # the job log's file name
    "task_name": "outputs/",  # the default run and sweep directories' folder
}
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
            raise ConfigError(f"{key}={value!r}: expected a relative name that stays inside {NAMES[key]}")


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


@dataclass
class Before:
    """What a run directory was before Hydra made or entered it."""

    made: list[Path]  # the directory and those of its parents that did not exist, deepest first
    entries: set[str]  # the names it held
    logs: dict[str, int]  # the size of each job log (*.log) it held


_BEFORE: dict[Path, Before] = {}  # run directory (absolute) -> what it was, noted by JobDirWatch


def _absolute(path: Any) -> Path:
    return Path(os.path.abspath(str(path)))


class JobDirWatch(Callback):
    """A Hydra callback (``hydra.callbacks.graspal_job_dir``): notes the run directory as it is before Hydra
    makes it or writes its job log there, for :func:`discard`."""

    def on_run_start(self, config: DictConfig, **kwargs: Any) -> None:
        root = _absolute(config.hydra.run.dir)
        made = [p for p in (root, *root.parents) if not p.exists()]
        entries = {p.name for p in root.iterdir()} if root.is_dir() else set()
        logs = {p.name: p.stat().st_size for p in root.glob("*.log") if p.is_file()} if root.is_dir() else {}
        _BEFORE[root] = Before(made, entries, logs)


def _close_job_logs(root: Path) -> None:
    """Close and detach the logging handlers that write into ``root`` (Hydra's job log)."""
    for logger in (logging.getLogger(), *(logging.getLogger(n) for n in list(logging.root.manager.loggerDict))):
        for handler in list(getattr(logger, "handlers", ())):
            if isinstance(handler, logging.FileHandler) and _absolute(handler.baseFilename).parent == root:
                handler.close()
                logger.removeHandler(handler)


def _restore(root: Path, before: Before) -> None:
    """Take away from ``root`` the lock and job logs a refused command added, and the empty folders it made."""
    for path in root.iterdir():
        if path.name in before.logs:
            os.truncate(path, before.logs[path.name])
        elif path.name not in before.entries and path.is_file() and (path.name == LOCK or path.suffix == ".log"):
            path.unlink()
    for path in sorted((p for p in root.rglob("*") if p.is_dir() and p.relative_to(root).parts[0] not in before.entries),
                       key=lambda p: len(p.parts), reverse=True):
        try:
            path.rmdir()  # only empty ones: anything written there stays
        except OSError:
            pass


def discard(root: Path) -> None:
    """Leave the run directory of a command refused before any work as :class:`JobDirWatch` found it (nothing
    is touched while another process holds the directory)."""
    root = _absolute(root)
    before = _BEFORE.pop(root, None)
    if before is None or not root.is_dir():
        return
    _close_job_logs(root)
    try:
        with RunDir(root).lock():
            _restore(root, before)
    except RunLocked:
        return
    for path in before.made:
        try:
            path.rmdir()
        except OSError:
            return
