"""Resume state of an episode, written atomically after every finished query.

One file ``state.pt`` (torch.save of plain tensors, numbers, strings, lists and dicts, so it
loads with ``weights_only=True``): the settings it was made with, the network's and the update's
state dicts, L in the order it grew (U is the rest of the pool), every RNG state, the curve, and the
motivator's own state (empty for motivators that keep none). A state is checked before it is resumed: L
holds distinct rows of the pool, and the curve's rows are a learning curve's (graspal.core.artifacts.curve_row)
that ends at |L|; otherwise it is refused in one line naming the file.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from graspal.core.artifacts import curve_row
from graspal.core.errors import ConfigError, InputError
from graspal.training.checkpoint import load_plain, save_plain

STATE = "state.pt"
VERSION = 3  # 2: curve rows carry robot_s; 3: and notes, beside the motivator's own state


def _write(path: Path, payload: dict[str, Any]) -> None:
    """``payload`` saved to ``path``: a temporary file, flushed to disk, then renamed over the old one (a full
    disk: one line naming the file and its file system)."""
    save_plain(path, {"version": VERSION, **payload})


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
        check_state(path, state)
    return states


def load_state(directory: Path, settings: dict[str, Any]) -> dict[str, Any] | None:
    """The saved state, None when there is none; refuses one made with other ``settings``."""
    path = directory / STATE
    if not path.exists():
        return None
    state = read_state(path)
    same_settings(path, state, settings)
    check_state(path, state)
    return state


def check_state(path: Path, state: dict[str, Any]) -> None:
    """Refuse a state whose L is not distinct rows of the pool (the training pool and the live samples its
    source added), or whose curve is not a learning curve ending at |L|."""
    expected = "expected an episode's resume state as graspal wrote it (delete it to start the episode anew)"
    source, labelled, curve = state["source"], state["labelled"], state["curve"]
    added = source.get("y", ()) if isinstance(source, dict) else None  # LiveSource's added samples; {} for the pool
    pool = state["settings"].get("pool") if isinstance(state["settings"], dict) else None
    if not isinstance(pool, int) or added is None or not isinstance(labelled, list) or not isinstance(curve, list):
        raise InputError(f"{path}: settings, source, labelled or curve of the wrong type; {expected}")
    rows = pool + len(added)
    bad = [i for i in labelled if isinstance(i, bool) or not isinstance(i, int) or not 0 <= i < rows]
    if bad or len(set(labelled)) != len(labelled):
        what = f"{bad[0]!r}, not one of the pool's {rows} rows" if bad else "a row twice"
        raise InputError(f"{path}: L (labelled) holds {what}; {expected}")
    if not curve or not all(isinstance(r, dict) and isinstance(r.get("notes", {}), dict) for r in curve):
        raise InputError(f"{path}: curve is not a list of rows; {expected}")
    checked = [curve_row(f"{path}: curve row {i}", i - 1, r, r.get("notes", {})) for i, r in enumerate(curve, 1)]
    outside = [r.query for r in checked if r.index is not None and r.index >= rows]
    if outside or checked[-1].labelled != len(labelled):
        what = (f"query {outside[0]} names a row outside the pool's {rows} rows" if outside else
                f"the curve ends at |L| = {checked[-1].labelled}, L holds {len(labelled)}")
        raise InputError(f"{path}: {what}; {expected}")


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
