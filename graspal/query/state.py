"""Resume state of an episode, written atomically after every finished query.

One file ``state.pt`` (torch.save of plain tensors, numbers, strings, lists and dicts, so it
loads with ``weights_only=True``): the settings it was made with, the network's and the update's
state dicts, L in the order it grew (U is the rest of the pool), every RNG state, the curve, and the
motivator's own state (empty for motivators that keep none).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import torch

from graspal.errors import ConfigError
from graspal.errors import InputError

STATE = "state.pt"
VERSION = 3  # 2: curve rows carry robot_s; 3: and notes, beside the motivator's own state


def save_state(directory: Path, state: dict[str, Any]) -> None:
    """Write ``directory/state.pt``: a temporary file, flushed to disk, then renamed over the old one."""
    path = directory / STATE
    tmp = directory / (STATE + ".tmp")
    with tmp.open("wb") as f:
        torch.save({"version": VERSION, **state}, f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def load_state(directory: Path, settings: dict[str, Any]) -> dict[str, Any] | None:
    """The saved state, None when there is none; refuses one made with other ``settings``."""
    path = directory / STATE
    if not path.exists():
        return None
    state = torch.load(path, map_location="cpu", weights_only=True)
    if state.get("version") != VERSION:
        raise InputError(f"{path}: resume state version {state.get('version')!r}, expected {VERSION}")
    old, new = canonical(state["settings"]), canonical(settings)
    if old != new:
        changed = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
        detail = "; ".join(f"{k}: {old.get(k)!r} -> {new.get(k)!r}" for k in changed)
        raise ConfigError(f"{path} was made with other settings ({detail}): use a new directory")
    return state


def canonical(settings: dict[str, Any]) -> dict[str, Any]:
    """``settings`` as plain JSON data (tuples as lists), so saved and new settings compare equal."""
    return json.loads(json.dumps(settings, sort_keys=True, default=str))
