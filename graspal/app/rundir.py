"""The run directory: one folder per stage and a manifest of what each stage finished.

A stage's record holds a fingerprint of the config it depends on and of its inputs, so a rerun
with the same config skips finished stages, and a rerun with a different one is refused before
any work instead of mixing two experiments' artifacts in one directory.

One process at a time works in a run directory: :meth:`RunDir.lock` holds an exclusive ``flock`` on
``.graspal.lock`` from planning to the end of the last stage, and a second process is refused at
once, naming the holder's pid. Path options are checked by :func:`check_dir` before any work, and an
input directory is never created.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import typing
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any, Mapping

from omegaconf import DictConfig, OmegaConf

from graspal.core import atomic
from graspal.core.errors import ConfigError, InputError

MANIFEST = "manifest.json"
MANIFEST_VERSION = 1
LOCK = ".graspal.lock"  # holds the pid of the process working in the directory
PATH_MAX, NAME_MAX = 4095, 255  # Linux's limits on a path and on one of its parts
PSEUDO_FILESYSTEMS = (Path("/proc"), Path("/sys"), Path("/dev"))


class RunLocked(InputError):
    """Another process is working in the run directory."""


def check_dir(key: str, value: Any, *, exists: bool) -> Path:
    """``value`` as a directory path fit for ``key``, checked without creating anything.

    ``exists``: an input (``from_run``), which must be a directory already; else an output, which may
    be missing but must not be a file, nor lie under /proc, /sys or /dev.
    """
    if not isinstance(value, (str, os.PathLike)) or not str(value) or "\0" in str(value):
        raise ConfigError(f"{key}={value!r}: expected a directory path")
    path, text = Path(value), str(value)
    shown = text if len(text) <= 80 else f"{text[:40]}…({len(text)} characters)"
    if len(text) > PATH_MAX or any(len(part) > NAME_MAX for part in path.parts):
        raise ConfigError(f"{key}={shown!r}: expected a path of at most {PATH_MAX} characters,"
                          f" each part at most {NAME_MAX}")
    absolute = Path(os.path.abspath(path))
    pseudo = [p for p in PSEUDO_FILESYSTEMS if absolute == p or p in absolute.parents]
    if pseudo:
        raise ConfigError(f"{key}={shown!r}: under {pseudo[0]}, a kernel file system; expected a directory on a disk")
    broken = next((p for p in (path, *path.parents) if os.path.lexists(p) and not os.path.exists(p)), None)
    if broken is not None:
        raise ConfigError(f"{key}={shown!r}: {broken} is a link to nothing, or a loop of links; expected a directory")
    try:
        if path.exists() and not path.is_dir():
            raise ConfigError(f"{key}={shown!r}: a file; expected a directory")
        if exists and not path.is_dir():
            raise ConfigError(f"{key}={shown!r}: no such directory")
        nearest = next(p for p in (absolute, *absolute.parents) if p.exists())
        if not exists and not os.access(nearest, os.W_OK):
            raise ConfigError(f"{key}={shown!r}: {nearest} is not writable (read-only, or no permission);"
                              " expected a directory graspal can write")
    except OSError as err:
        raise ConfigError(f"{key}={shown!r}: {err.strerror}; expected a directory path") from None
    return path


def check_inside(key: str, value: Any, root: Path, base: Path | None = None) -> Path:
    """``value`` (relative: under ``base``, by default ``root``) as an absolute path inside ``root``, the run
    or sweep directory that owns every file a run writes; refused, naming ``key``, where it resolves outside."""
    if not isinstance(value, (str, os.PathLike)) or not str(value) or "\0" in str(value):
        raise ConfigError(f"{key}={value!r}: expected a path inside the run directory {root}")
    top = Path(os.path.realpath(root))
    path = Path(os.path.realpath(Path(base or root) / value))  # links resolved: a link out of the run is outside
    if path != top and top not in path.parents:
        raise ConfigError(f"{key}={str(value)!r}: resolves to {path}, outside the run directory {top};"
                          " expected a path inside it")
    return path


PATH_KEYS = ("save_dir", "dirpath", "dir", "log_dir", "root_dir", "default_root_dir")  # where Lightning's write


def paths_inside(node: Mapping[str, Any], key: str, base: Path, root: Path) -> dict[str, str]:
    """The path options (PATH_KEYS) of a logger's or callback's ``node`` as absolute paths, a relative one
    under ``base``; refused where one resolves outside ``root``."""
    return {k: str(check_inside(f"{key}.{k}", v, root, base)) for k, v in node.items()
            if k in PATH_KEYS and v is not None}


@dataclass
class StageRecord:
    """What the manifest keeps of one stage."""

    status: str  # "running", "done" or "failed"
    fingerprint: str  # hash of the config sections the stage depends on and of its inputs
    config: dict[str, Any]  # those config sections, resolved, for a readable diff
    inputs: dict[str, str] = field(default_factory=dict)  # input stage -> directory it was read from
    metrics: dict[str, Any] = field(default_factory=dict)  # headline figures the stage returned
    seconds: float = 0.0
    options: dict[str, str] = field(default_factory=dict)  # plugin group -> the option the command chose ("ee")
    overrides: list[str] = field(default_factory=list)  # the command line's overrides ("motivator.lookahead=head")
    error: str = ""  # why the stage failed, when its status is "failed"
    task_name: str = ""  # the run's task_name ("graspal" unless the command named it)
    tags: list[str] = field(default_factory=list)  # the run's tags (tags=[a,b])
    torch_threads: int = 0  # torch's intra-op threads it ran with (results depend on them); 0: not recorded
    thread_env: dict[str, str] = field(default_factory=dict)  # OMP_NUM_THREADS, MKL_NUM_THREADS where set
    torch_kernels: str = ""  # the CPU kernels torch dispatched to ("AVX2", "AVX512": results depend on them); "": none
    cpu: str = ""  # the CPU model and its SIMD flags (graspal.core.machine.cpu: times depend on it); "": not recorded


def fingerprint(sections: dict[str, Any], inputs: dict[str, str]) -> str:
    """A stable hash of a stage's config sections and of its inputs' fingerprints."""
    text = json.dumps({"config": sections, "inputs": inputs}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def sections_of(cfg: DictConfig, keys: tuple[str, ...]) -> dict[str, Any]:
    """The named top-level sections of ``cfg``, resolved to plain data (absent ones as None)."""
    data = OmegaConf.to_container(cfg, resolve=True)
    assert isinstance(data, dict)
    return {k: data.get(k) for k in keys}


def diff(old: dict[str, Any], new: dict[str, Any], prefix: str = "") -> list[str]:
    """Dotted keys whose values differ between two nested dicts, as ``key: old -> new``."""
    out: list[str] = []
    for key in sorted(set(old) | set(new), key=str):
        a, b = old.get(key), new.get(key)
        name = f"{prefix}{key}"
        if isinstance(a, dict) and isinstance(b, dict):
            out += diff(a, b, name + ".")
        elif a != b:
            out.append(f"{name}: {a!r} -> {b!r}")
    return out


STATUSES = ("running", "done", "failed")
RECORD_TYPES = {f.name: typing.get_origin(t) or t for f, t in
                zip(fields(StageRecord), typing.get_type_hints(StageRecord).values())}


def _record_problem(record: Any) -> str:
    """What is wrong with one manifest stage record ("" when nothing is)."""
    if not isinstance(record, dict):
        return f"{record!r}, not a mapping"
    missing = [k for k in ("status", "fingerprint", "config") if k not in record]
    unknown = [k for k in record if k not in RECORD_TYPES]
    if missing or unknown:
        return f"{'missing' if missing else 'unknown'} key {(missing or unknown)[0]!r}"
    if record["status"] not in STATUSES:
        return f"status={record['status']!r}, expected one of {', '.join(STATUSES)}"
    for key, value in record.items():
        kind = RECORD_TYPES[key]
        allowed = (int, float) if kind is float else (kind,)
        if not isinstance(value, allowed) or (isinstance(value, bool) and kind is not bool):
            return f"{key}={value!r}, expected {'a number' if kind is float else f'a {kind.__name__}'}"
    return ""


HYDRA_LEFTOVERS = (LOCK,)  # with Hydra's job log (*.log): what a refused or not yet started run leaves


class RunDir:
    """A run directory and its manifest; nothing is created before a stage is written."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    def exists(self) -> bool:
        """Whether the directory holds a manifest: a graspal run."""
        return (self.root / MANIFEST).is_file()

    def check_ours(self) -> None:
        """Refuse a directory that is neither missing, empty nor a graspal run (another program's files); one
        another graspal process holds is left to :meth:`lock`, which names that process."""
        if not self.root.is_dir() or self.exists() or self.holder() is not None:
            return
        foreign = sorted(p.name for p in self.root.iterdir() if p.name not in HYDRA_LEFTOVERS
                         and not (p.suffix == ".log" and p.is_file()))
        if foreign:
            shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
            raise InputError(f"{self.root}: holds {shown} and no {MANIFEST}: neither empty nor a graspal run;"
                             " choose a new run directory")

    @contextmanager
    def lock(self) -> Iterator[None]:
        """Hold the directory for this process (creating it); refuse at once when another process holds it.

        A directory this call created is removed again when the body fails and left nothing but the lock.
        """
        made = [p for p in (self.root, *self.root.parents) if not p.exists()]
        try:
            self.root.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.root / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as err:
            raise atomic.disk_error(self.root, err) from None
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
                raise RunLocked(f"{self.root}: in use by process {holder} (lock {self.root / LOCK}); wait for it"
                                " to finish, or choose another run directory") from None
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
            try:
                yield
            except BaseException:
                if made and {p.name for p in self.root.iterdir()} == {LOCK}:
                    (self.root / LOCK).unlink()  # still locked: a process waiting on it is refused, not fooled
                    for p in made:
                        p.rmdir()
                raise
        finally:
            os.close(fd)

    def holder(self) -> str | None:
        """The pid of another process working in the directory now (its lock is held), else None."""
        try:
            fd = os.open(self.root / LOCK, os.O_RDONLY)
        except OSError:
            return None
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            pid = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
            return None if pid == str(os.getpid()) else pid  # this process (a run's report stage) is not another
        finally:
            os.close(fd)  # a shared lock taken here goes with the descriptor
        return None

    def unfinished(self) -> list[str]:
        """Stages recorded as running: with no process holding the directory, stopped before they finished."""
        return [name for name, raw in self._read()["stages"].items() if raw["status"] == "running"]

    def stage_dir(self, stage: str) -> Path:
        """The stage's own directory in the run, made where missing; refused where it is a link out of the run
        (every file a stage writes lies inside its run)."""
        path = self.root / stage
        top, real = Path(os.path.realpath(self.root)), Path(os.path.realpath(path))
        if top not in real.parents:
            raise InputError(f"{path}: a link to {real}, outside the run directory {top}; expected the stage's own"
                             " directory inside it (remove the link)")
        path.mkdir(parents=True, exist_ok=True)
        return path

    def _read(self) -> dict[str, Any]:
        path = self.root / MANIFEST
        if not path.exists():
            return {"version": MANIFEST_VERSION, "stages": {}}
        try:
            data = json.loads(path.read_text())
        except (ValueError, UnicodeDecodeError) as err:
            raise InputError(f"{path}: not JSON ({err}); expected a graspal run's manifest") from None
        except OSError as err:
            raise InputError(f"{path}: cannot read it ({err.strerror}); expected a graspal run's manifest") from None
        version = data.get("version") if isinstance(data, dict) else None
        if version != MANIFEST_VERSION:
            raise InputError(f"{path}: manifest version {version!r}, expected {MANIFEST_VERSION}")
        stages = data.get("stages")
        if not isinstance(stages, dict):
            raise InputError(f"{path}: 'stages' is not a mapping of stage records; expected a graspal run's manifest")
        for name, record in stages.items():
            problem = _record_problem(record)
            if problem:
                raise InputError(f"{path}: stage {name!r}: {problem}; expected a graspal run's manifest")
        return data

    def record(self, stage: str) -> StageRecord | None:
        raw = self._read()["stages"].get(stage)
        return StageRecord(**raw) if raw else None

    def failures(self) -> list[str]:
        """Why the last command on this directory failed: before any stage ran, or in a stage."""
        data = self._read()
        stages = [f"stage {name} failed: {raw.get('error') or 'no reason recorded'}"
                  for name, raw in data["stages"].items() if raw["status"] == "failed"]
        return ([str(data["failure"])] if "failure" in data else []) + stages

    def fail(self, reason: str) -> None:
        """Record why the command failed before any stage ran (a sweep's job: the report shows it)."""
        data = self._read()
        data["failure"] = reason
        self._store(data)

    def done(self, stage: str) -> StageRecord | None:
        """The stage's record where it finished and its directory is still there (one deleted is not done)."""
        rec = self.record(stage)
        return rec if rec is not None and rec.status == "done" and (self.root / stage).is_dir() else None

    def write(self, stage: str, rec: StageRecord) -> None:
        """Store a stage's record atomically (a killed process leaves the old manifest intact)."""
        data = self._read()
        data["stages"][stage] = asdict(rec)
        data.pop("failure", None)
        self._store(data)

    def _store(self, data: dict[str, Any]) -> None:
        try:
            self.root.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise atomic.disk_error(self.root, err) from None
        atomic.write_bytes(self.root / MANIFEST, json.dumps(data, indent=2, sort_keys=True, default=str).encode())
