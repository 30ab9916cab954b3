"""A config node's ``_target_`` checked against the type its group allows before anything is built: an
override such as ``+callbacks.x._target_=pathlib.Path.write_text`` is refused without being called."""

from __future__ import annotations

import importlib
from typing import Any

from graspal.core.errors import ConfigError


def located(target: str) -> Any:
    """The object the dotted path ``target`` names: its longest prefix that imports as a module, then
    attributes (as Hydra's ``_target_`` resolution, without its error log)."""
    parts = target.split(".")
    if not all(p.isidentifier() for p in parts):
        raise ValueError("not a dotted path of Python names")
    for cut in range(len(parts), 0, -1):
        try:
            found = importlib.import_module(".".join(parts[:cut]))
        except ModuleNotFoundError as err:
            if cut == 1 or not (err.name and ".".join(parts[:cut]).startswith(err.name)):
                raise
            continue
        for attribute in parts[cut:]:
            found = getattr(found, attribute)
        return found
    raise ValueError("empty")


def checked_class(target: Any, key: str, base: type, shown: str) -> type:
    """The class ``target`` names (imported, not instantiated), refused unless it is ``base`` or a subclass.

    ``key`` is the node's dotted key (``callbacks.lr``) and ``shown`` the public name of ``base``
    (``lightning.pytorch.Callback``), both named in the error.
    """
    expected = f"expected {shown} or a subclass"
    if not isinstance(target, str) or not target.strip():
        raise ConfigError(f"{key}._target_={target!r}: {expected}")
    try:
        found = located(target)
    except (ImportError, AttributeError, ValueError) as err:
        raise ConfigError(f"{key}._target_={target!r}: cannot import it ({err}); {expected}") from None
    if not isinstance(found, type):
        raise ConfigError(f"{key}._target_={target!r}: a {type(found).__name__}, not a class; {expected}")
    if not issubclass(found, base):
        raise ConfigError(f"{key}._target_={target!r}: {expected}")
    return found
