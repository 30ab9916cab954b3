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

from graspal import atomic
from graspal.errors import ConfigError, InputError
from graspal.training.checkpoint import load_plain

STATE = "state.pt"
VERSION = 3  # 2: curve rows carry robot_s; 3: and notes, beside the motivator's own state


def _write(path: Path, payload: dict[str, Any]) -> None:
    """``payload`` saved to ``path``: a temporary file, flushed to disk, then renamed over the old one."""
    with atomic.replacing(path) as tmp, tmp.open("wb") as f:
        torch.save({"version": VERSION, **payload}, f)
        f.flush()
        os.fsync(f.fileno())


def save_state(directory: Path, state: dict[str, Any]) -> None:
    """Write ``directory/state.pt`` atomically."""
    _write(directory / STATE, state)


def save_batch(path: Path, states: list[dict[str, Any]]) -> None:
    """Write the states of episodes in lockstep (graspal.query.lockstep) to the one file ``path``, atomically,
    so that a kill leaves every episode at the same query."""
    _write(path, {"episodes": states})


KEYS = ("settings", "network", "update", "labelled", "source", "rng", "curve", "motivator")  # save_state's


def read_state(path: Path) -> dict[str, Any]:
    """``path`` loaded with ``weights_only=True``, refused in one line unless an episode's state wrote it."""
    expected = f"expected an episode's resume state of version {VERSION} (delete it to start the episode anew)"
    state = load_plain(path, expected)
    if not isinstance(state, dict) or state.get("version") != VERSION or not set(KEYS) <= set(state):
        version = state.get("version") if isinstance(state, dict) else None
        raise InputError(f"{path}: version {version!r} or missing entries; {expected}")
    return state


def load_batch(path: Path, settings: list[dict[str, Any]]) -> list[dict[str, Any]] | None:
    """The states ``save_batch`` wrote, None when there are none; refuses them made with other ``settings``."""
    if not path.exists():
        return None
    expected = f"expected the resume state of {len(settings)} episodes in lockstep (delete it to start them anew)"
    batch = load_plain(path, expected)
    states = batch.get("episodes") if isinstance(batch, dict) and batch.get("version") == VERSION else None
    if not isinstance(states, list) or len(states) != len(settings) or not all(
            isinstance(s, dict) and set(KEYS) <= set(s) for s in states):
        raise InputError(f"{path}: not {len(settings)} episodes' states of version {VERSION}; {expected}")
    for state, wanted in zip(states, settings):
        same_settings(path, state, wanted)
    return states


def load_state(directory: Path, settings: dict[str, Any]) -> dict[str, Any] | None:
    """The saved state, None when there is none; refuses one made with other ``settings``."""
    path = directory / STATE
    if not path.exists():
        return None
    state = read_state(path)
    same_settings(path, state, settings)
    return state


def same_settings(path: Path, state: dict[str, Any], settings: dict[str, Any]) -> None:
    """Refuse, naming what changed, a state made with other ``settings``."""
    old, new = canonical(state["settings"]), canonical(settings)
    if old != new:
        changed = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
        detail = "; ".join(f"{k}: {old.get(k)!r} -> {new.get(k)!r}" for k in changed)
        raise ConfigError(f"{path} was made with other settings ({detail}): use a new directory")


def canonical(settings: dict[str, Any]) -> dict[str, Any]:
    """``settings`` as plain JSON data (tuples as lists), so saved and new settings compare equal."""
    return json.loads(json.dumps(settings, sort_keys=True, default=str))
