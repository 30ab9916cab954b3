"""What a checkpoint records about its network, and loading one safely (``weights_only=True``).

A Lightning checkpoint written by :func:`graspal.training.fit.fit` holds, beside ``state_dict``, a
``"graspal"`` record of plain types: the network's class (``target``), its resolved config and
``signature()``, the train config, the seed and the per-epoch history. Loading into a network whose
signature differs (another architecture, input size or input scaling) fails naming each difference.
A checkpoint names its network's class, but only a registered network plugin (graspal.app.plugins) is built
from one: no other name is imported; its recorded config's numbers are checked as options are (graspal.core.numbers). Checkpoints and other torch files are written whole (:func:`save_plain`).
"""

from __future__ import annotations

import dataclasses
import importlib
import io
import pickle
import typing
import warnings
import zipfile
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

import torch
from torch import nn

from graspal.core import atomic
from graspal.core.errors import ConfigError, InputError
from graspal.core.numbers import check_numbers
from graspal.core.options import OPTION_GROUP, PluginOption

FORMAT = 1  # version of the "graspal" record inside checkpoints
PREFIX = "network."  # GraspModule holds the network as ``self.network``


class CheckpointError(InputError):
    """A file is not a checkpoint graspal wrote; the message names it."""


class CheckpointMismatch(CheckpointError):
    """A checkpoint was written by a network other than the one it is being loaded into."""


def network_record(network: nn.Module) -> dict:
    """The network's class, resolved config (when it has a dataclass ``config``) and signature."""
    config = getattr(network, "config", None)
    return {
        "target": f"{type(network).__module__}.{type(network).__qualname__}",
        "config": dataclasses.asdict(config) if dataclasses.is_dataclass(config) else None,
        "signature": network.signature(),
    }


def differences(stored: Any, current: Any, key: str = "", names: tuple[str, str] = ("checkpoint", "network")) -> list[str]:
    """``key: checkpoint X, network Y`` for every leaf where two nested dicts differ."""
    if isinstance(stored, dict) and isinstance(current, dict):
        return [d for k in sorted(set(stored) | set(current), key=str)
                for d in differences(stored.get(k), current.get(k), f"{key}.{k}" if key else str(k), names)]
    return [] if stored == current else [f"{key}: {names[0]} {stored!r}, {names[1]} {current!r}"]


def load_plain(path: Path, expected: str, error: type[InputError] = InputError) -> Any:
    """``torch.load`` of ``path`` with ``weights_only=True`` onto the CPU; a file that is no torch file, or
    holds objects other than tensors and plain data, raises ``error`` naming it and what was ``expected``
    (never torch's own advice to load it with ``weights_only=False``)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # e.g. "Detected pickle protocol 4": the refusal below says it all
            return torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError:
        with open(path, "rb") as f:
            zipped = f.read(2) == b"PK"  # torch.save's zip archive: readable, but holds other objects
        what = "holds objects other than tensors and plain data" if zipped else "not a torch file"
        raise error(f"{path}: {what}; {expected}") from None
    except (RuntimeError, EOFError, OSError, ValueError, zipfile.BadZipFile, KeyError, IndexError) as err:
        raise error(f"{path}: not a torch file ({type(err).__name__}); {expected}") from None


def save_plain(path: Path, data: Any) -> None:
    """``torch.save`` of ``data`` into memory, then written whole to ``path`` (graspal.core.atomic): a kill or a full
    disk leaves the old file or none, and a full disk is one line naming the file and its file system."""
    buffer = io.BytesIO()
    torch.save(data, buffer)
    atomic.write_bytes(path, buffer.getvalue())


def load_checkpoint(path: Path) -> dict:
    """The checkpoint dict, loaded with ``weights_only=True`` onto the CPU; fails unless graspal wrote it."""
    path = Path(path)
    expected = f"expected a checkpoint graspal's training wrote (format {FORMAT}); delete it to train anew"
    if not path.is_file():
        raise CheckpointError(f"{path}: no such checkpoint; {expected}")
    checkpoint = load_plain(path, expected, CheckpointError)
    record = checkpoint.get("graspal") if isinstance(checkpoint, dict) else None
    if not isinstance(record, dict) or record.get("format") != FORMAT or not isinstance(
            checkpoint.get("state_dict"), dict):
        raise CheckpointError(f"{path}: no 'graspal' record of format {FORMAT} or no state_dict; {expected}")
    return checkpoint


def _weights(checkpoint: dict) -> dict[str, torch.Tensor]:
    return {k[len(PREFIX):]: v for k, v in checkpoint["state_dict"].items() if k.startswith(PREFIX)}


def _describe(record: dict) -> str:
    signature = record["signature"]
    size = "×".join(map(str, signature.get("input_size", []))) or "?"
    return f"{signature.get('architecture', record['target'])} on {size} input"


def load_weights(network: nn.Module, path: Path) -> nn.Module:
    """Load the checkpoint's weights into ``network`` after checking it is the network that wrote them."""
    checkpoint = load_checkpoint(path)
    stored, current = checkpoint["graspal"]["network"], network_record(network)
    diffs = differences(stored["signature"], current["signature"])
    if diffs:
        raise CheckpointMismatch(f"{path}: written by network {_describe(stored)}, cannot load into "
                                 f"{_describe(current)}; differs in {'; '.join(diffs)}")
    network.load_state_dict(_weights(checkpoint))
    return network


def recorded_config(schema: type, data: dict) -> Any:
    """``schema`` rebuilt from ``dataclasses.asdict`` of one: nested dataclass fields from their dicts."""
    hints = typing.get_type_hints(schema)
    return schema(**{key: recorded_config(hints[key], value) if dataclasses.is_dataclass(hints.get(key))
                     and isinstance(value, dict) else value for key, value in data.items()})


def registered_networks() -> list[str]:
    """The classes of the installed network options, by dotted path: those the entry points of
    :data:`OPTION_GROUP` declare (graspal's own and third parties'; graspal.app.plugins checks each list)."""
    return sorted({o.target for ep in entry_points(group=OPTION_GROUP) for o in ep.load()
                   if isinstance(o, PluginOption) and o.group == "network"})


def _imported(target: str) -> type:
    module, _, name = target.rpartition(".")
    return getattr(importlib.import_module(module), name)


def network_class(path: Path, target: Any) -> type:
    """The class of the network plugin ``target`` (a checkpoint's record: the class's own module and name), refused
    unless it is one of :func:`registered_networks` or the class one of them names (a plugin may register a class
    its package re-exports); only registered targets are imported, never ``target`` itself."""
    registered = registered_networks()
    if target in registered:
        return _imported(target)
    found = [cls for cls in map(_imported, registered) if f"{cls.__module__}.{cls.__qualname__}" == target]
    if not found:
        raise CheckpointError(f"{path}: records network {target!r}, not a registered network plugin; expected one"
                              f" of {', '.join(registered)}")
    return found[0]


def network_from_checkpoint(path: Path) -> nn.Module:
    """Rebuild the network a checkpoint records (a registered network plugin and its ``Config`` of plain fields
    and nested dataclasses) and load its weights."""
    checkpoint = load_checkpoint(path)
    record = checkpoint["graspal"]["network"]
    if not isinstance(record, dict) or not isinstance(record.get("config"), dict):
        target = record.get("target") if isinstance(record, dict) else None
        raise CheckpointError(f"{path}: network {target!r} recorded no config; build it and use load_weights")
    cls = network_class(path, record.get("target"))
    try:
        check_numbers(cls.Config, record["config"])
    except ConfigError as err:
        raise CheckpointError(f"{path}: its network config {err}; expected a checkpoint graspal's training wrote") from None
    try:
        network = cls(recorded_config(cls.Config, record["config"]))
        network.load_state_dict(_weights(checkpoint))
    except (TypeError, ValueError, RuntimeError) as err:  # a config or weights the class does not take
        reason = next((line.strip() for line in str(err).splitlines() if line.strip()), type(err).__name__)
        raise CheckpointError(f"{path}: its network {record['target']} cannot be rebuilt ({reason}); expected a"
                              " checkpoint graspal's training wrote") from None
    return network
