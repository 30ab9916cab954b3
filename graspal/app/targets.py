"""A config node's ``_target_`` checked against the type its group allows before anything is built: an
override such as ``+callbacks.x._target_=pathlib.Path.write_text`` is refused without being called."""

from __future__ import annotations

import importlib
import logging
from collections.abc import Callable, Iterator, Mapping
from typing import Any

from graspal.core.errors import ConfigError

log = logging.getLogger(__name__)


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


def built_group(group: str, nodes: Mapping[str, Any] | None, base: type, shown: str,
                paths: Callable[[str, Mapping[str, Any]], dict[str, str]], announce: bool = True,
                hint: Callable[[str, BaseException], str] = lambda name, cause: "") -> Iterator[tuple[str, Any]]:
    """Each object a plugin group of Lightning's (``logger``, ``callbacks``: name -> node with ``_target_``; a
    null node is switched off) chose, in turn, built with ``hydra.utils.instantiate``: its class checked first
    (:func:`checked_class`), the directories ``paths`` gives for its key and node passed in, the build logged
    where ``announce``. A build that fails (a missing package, an unknown option) is one :class:`ConfigError`
    naming the key and its target, ``hint`` appending what to do (as installing an extra)."""
    from hydra.utils import instantiate

    for name, node in (nodes or {}).items():
        if node is None:  # switched off: logger.csv=null
            continue
        key = f"{group}.{name}"
        if not isinstance(node, Mapping) or "_target_" not in node:
            raise ConfigError(f"{key}: {node!r}; expected a config with a _target_ naming a {shown}")
        target = node["_target_"]
        checked_class(target, key, base, shown)
        directories = paths(key, node)
        if announce:
            log.info("%s: instantiating <%s>", key, target)
        try:
            built = instantiate(node, **directories)
        except Exception as err:  # Hydra wraps the object's own error
            cause = err.__cause__ or err
            raise ConfigError(f"{key} ({target}): {str(cause).strip().splitlines()[-1]}{hint(name, cause)}") from None
        yield name, built
