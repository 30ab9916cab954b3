"""The run directory: one folder per stage and a manifest of what each stage finished.

A stage's record holds a fingerprint of the config it depends on and of its inputs, so a rerun
with the same config skips finished stages, and a rerun with a different one is refused before
any work instead of mixing two experiments' artifacts in one directory.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from graspal.errors import InputError

MANIFEST = "manifest.json"
MANIFEST_VERSION = 1


@dataclass
class StageRecord:
    """What the manifest keeps of one stage."""

    status: str  # "running" or "done"
    fingerprint: str  # hash of the config sections the stage depends on and of its inputs
    config: dict[str, Any]  # those config sections, resolved, for a readable diff
    inputs: dict[str, str] = field(default_factory=dict)  # input stage -> directory it was read from
    metrics: dict[str, Any] = field(default_factory=dict)  # headline figures the stage returned
    seconds: float = 0.0
    options: dict[str, str] = field(default_factory=dict)  # plugin group -> the option the command chose ("ee")
    overrides: list[str] = field(default_factory=list)  # the command line's overrides ("motivator.lookahead=head")
    task_name: str = ""  # the run's task_name ("graspal" unless the command named it)
    tags: list[str] = field(default_factory=list)  # the run's tags (tags=[a,b])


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


class RunDir:
    """A run directory and its manifest; nothing is created before a stage is written."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    def exists(self) -> bool:
        """Whether the directory holds a manifest: a graspal run."""
        return (self.root / MANIFEST).is_file()

    def stage_dir(self, stage: str) -> Path:
        path = self.root / stage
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
        version = data.get("version") if isinstance(data, dict) else None
        if version != MANIFEST_VERSION:
            raise InputError(f"{path}: manifest version {version!r}, expected {MANIFEST_VERSION}")
        return data

    def record(self, stage: str) -> StageRecord | None:
        raw = self._read()["stages"].get(stage)
        return StageRecord(**raw) if raw else None

    def done(self, stage: str) -> StageRecord | None:
        rec = self.record(stage)
        return rec if rec is not None and rec.status == "done" else None

    def write(self, stage: str, rec: StageRecord) -> None:
        """Store a stage's record atomically (a killed process leaves the old manifest intact)."""
        data = self._read()
        data["stages"][stage] = asdict(rec)
        self.root.mkdir(parents=True, exist_ok=True)
        tmp = self.root / f".{MANIFEST}.{os.getpid()}.tmp"
        tmp.write_text(json.dumps(data, indent=2, sort_keys=True, default=str))
        tmp.replace(self.root / MANIFEST)
