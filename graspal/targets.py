"""A config node's ``_target_`` checked against the type its group allows before anything is built: an
override such as ``+callbacks.x._target_=pathlib.Path.write_text`` is refused without being called."""

from __future__ import annotations

from typing import Any

from graspal.errors import ConfigError


def checked_class(target: Any, key: str, base: type, shown: str) -> type:
    """The class ``target`` names (imported, not instantiated), refused unless it is ``base`` or a subclass.

    ``key`` is the node's dotted key (``callbacks.lr``) and ``shown`` the public name of ``base``
    (``lightning.pytorch.Callback``), both named in the error.
    """
    from hydra.utils import get_object

    expected = f"expected {shown} or a subclass"
    if not isinstance(target, str) or not target.strip():
        raise ConfigError(f"{key}._target_={target!r}: {expected}")
    try:
        found = get_object(target)
    except Exception as err:  # Hydra wraps the import error in several types, over several lines
        cause = err.__cause__ or err
        reason = next((line for line in str(cause).splitlines() if line.strip()), type(cause).__name__)
        raise ConfigError(f"{key}._target_={target!r}: cannot import it ({reason.strip()}); {expected}") from None
    if not isinstance(found, type):
        raise ConfigError(f"{key}._target_={target!r}: a {type(found).__name__}, not a class; {expected}")
    if not issubclass(found, base):
        raise ConfigError(f"{key}._target_={target!r}: {expected}")
    return found
