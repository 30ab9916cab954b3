"""The numbers an option may hold: floats finite (±inf only where a Config allows it), integers an int64 holds.

Checked wherever options enter: from the command line and configs (graspal.app.schema, before a Config's
``__post_init__`` compares them) and from a checkpoint's recorded network config (graspal.training.checkpoint).
"""

from __future__ import annotations

import dataclasses
import math
import typing
from typing import Any, Mapping

from graspal.core.errors import ConfigError

INT64 = (-(2**63), 2**63 - 1)  # the integers numpy's and torch's int64 hold


def nested_dataclass(schema: type, name: str) -> type | None:
    """The dataclass type of field ``name`` when it is one (resolving string annotations)."""
    hint = typing.get_type_hints(schema).get(name)
    return hint if dataclasses.is_dataclass(hint) else None


def _number_ok(value: Any, infinite: bool) -> bool:
    """A float finite (or ±inf where ``infinite``), an int within int64; other values are not checked here."""
    if isinstance(value, bool):
        return True
    if isinstance(value, float):
        return math.isfinite(value) or (infinite and not math.isnan(value))
    if isinstance(value, int):
        return INT64[0] <= value <= INT64[1]
    return True


def _expected(bad: Any, infinite: bool, many: bool) -> str:
    """What a field holding the refused number ``bad`` takes, for one value or for each of ``many``."""
    if isinstance(bad, int):
        return f"{'integers' if many else 'an integer'} in [{INT64[0]}, {INT64[1]}] (int64)"
    return ("finite numbers" if many else "a finite number") + (" or inf" if infinite else "")


def check_numbers(schema: type, values: Mapping[str, Any]) -> None:
    """Refuse a non-finite float or an integer beyond int64 among the field ``values`` of the dataclass
    ``schema`` (or in a list one holds), naming the field; nested dataclasses' fields are named under theirs.

    A Config whose field may be infinite names it in a ``may_be_infinite`` class attribute (ALBL's
    ``query_time=inf``: per query); NaN is refused everywhere. An instance is checked as
    ``check_numbers(type(config), dataclasses.asdict(config))``.
    """
    infinite = getattr(schema, "may_be_infinite", ())
    for name, value in values.items():
        nested = nested_dataclass(schema, name)
        if nested is not None and isinstance(value, Mapping):
            try:
                check_numbers(nested, value)
            except ConfigError as err:
                raise ConfigError(f"{name}.{err}") from None
            continue
        many = isinstance(value, (list, tuple))
        whole = name in infinite
        bad = [item for item in (value if many else [value]) if not _number_ok(item, whole)]
        if bad:
            raise ConfigError(f"{name}={value!r}: expected {_expected(bad[0], whole, many)}")
