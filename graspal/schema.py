"""Config schemas: every plugin's options are a dataclass, checked before any work starts.

A plugin is a class named by ``_target_`` in a config node. It declares its options as a
nested dataclass ``Config`` (typed fields, one-line comment each) and is constructed as
``cls(config)``. :func:`build` merges the node into that schema, so a wrong type or an
unknown key fails with the key's full path, and runs the dataclass's ``__post_init__``,
where :func:`require` checks ranges.
"""

from __future__ import annotations

import dataclasses
from typing import Any, TypeVar

from hydra.utils import get_class
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from graspal.errors import ConfigError, require

T = TypeVar("T")


def chosen(cfg: Any, group: str) -> bool:
    """Whether ``group`` names a plugin: its node has a ``_target_``. A node of options alone is the settings
    a preset gives for when the group is chosen (wong2016's fixed goal for any ``+backend=``)."""
    node = cfg.get(group)
    return node is not None and OmegaConf.select(node, "_target_", default=None) is not None


def _describe(err: OmegaConfBaseException, prefix: str, schema: type, data: dict[str, Any]) -> str:
    """``key=value: expected <type>`` for a value of a schema's own field, else the key and OmegaConf's line."""
    import typing

    field = getattr(err, "key", None)
    hint = typing.get_type_hints(schema).get(field) if isinstance(field, str) and field in data else None
    if hint is not None:
        shown = str(hint) if typing.get_args(hint) else getattr(hint, "__name__", str(hint))
        return f"{prefix}.{field}={data[field]!r}: expected {shown.replace('typing.', '')}"
    key = getattr(err, "full_key", None) or getattr(err, "key", None) or "?"
    key = f"{prefix}.{key}" if prefix and not str(key).startswith(prefix) else str(key)
    msg = str(err).splitlines()[0]
    return f"{key}: {msg}"


def to_schema(schema: type[T], node: Any, path: str) -> T:
    """Merge ``node`` into the dataclass ``schema`` and return the checked dataclass instance.

    ``path`` is the node's dotted place in the whole config (``"motivator"``), used in messages.
    """
    data = OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else dict(node or {})
    data.pop("_target_", None)
    names = {f.name for f in dataclasses.fields(schema)}  # type: ignore[arg-type]
    unknown = sorted(set(data) - names)
    if unknown:
        raise ConfigError(
            f"{path}.{unknown[0]}: unknown key; {schema.__qualname__} takes {', '.join(sorted(names))}"
        )
    for name, value in data.items():  # nested sections first, so their errors carry their own path
        nested = _nested(schema, name)
        if nested is not None:
            require(isinstance(value, dict), f"{path}.{name}", value, f"a mapping of {nested.__qualname__} options")
            to_schema(nested, value, f"{path}.{name}")
    try:
        merged = OmegaConf.merge(OmegaConf.structured(schema), data)
        obj = OmegaConf.to_object(merged)
    except OmegaConfBaseException as err:
        raise ConfigError(_describe(err, path, schema, data)) from None
    except ConfigError as err:
        raise ConfigError(f"{path}.{err}") from None
    return obj  # type: ignore[return-value]


def plugin_class(node: Any, path: str) -> type:
    """The class a plugin node names by ``_target_``."""
    target = node.get("_target_") if node is not None else None
    require(isinstance(target, str), f"{path}._target_", target, "the dotted name of a plugin class")
    try:
        cls = get_class(target)
    except Exception as err:  # hydra wraps import errors in several types
        raise ConfigError(f"{path}._target_={target!r}: cannot import it ({str(err).splitlines()[0]})") from None
    require(
        dataclasses.is_dataclass(getattr(cls, "Config", None)),
        f"{path}._target_",
        target,
        "a plugin class with a nested dataclass `Config`",
    )
    return cls


def check(node: Any, path: str) -> Any:
    """Validate a plugin node against its class's ``Config``, and the plugin nodes it holds; return the config."""
    cls = plugin_class(node, path)
    config = to_schema(cls.Config, node, path)
    for key in getattr(cls, "plugin_options", ()):
        for name, part in getattr(config, key).items():
            check(part, f"{path}.{key}.{name}")
    return config


def build(node: Any, path: str, **extra: Any) -> Any:
    """Validate a plugin node and construct the plugin as ``cls(config, **parts, **extra)``.

    A plugin that composes others (ALBL's arms) names, in ``plugin_options``, its Config fields that map
    names to plugin nodes; each is built here and passed as the keyword of that field, name -> plugin.
    """
    cls = plugin_class(node, path)
    config = to_schema(cls.Config, node, path)
    parts = {key: {name: build(part, f"{path}.{key}.{name}") for name, part in getattr(config, key).items()}
             for key in getattr(cls, "plugin_options", ())}
    return cls(config, **parts, **extra)


def _field_comments(schema: type) -> dict[str, str]:
    """The one-line ``# comment`` beside each field in the dataclass's source."""
    import inspect
    import re

    comments: dict[str, str] = {}
    for klass in schema.__mro__:  # the class's own comments first, then its bases'
        if dataclasses.is_dataclass(klass):
            for line in inspect.getsource(klass).splitlines():
                match = re.match(r"\s+(\w+)\s*:[^#=]*(?:=[^#]*)?#\s*(.+)$", line)
                if match:
                    comments.setdefault(match.group(1), match.group(2).strip())
    return comments


def options_yaml(cls: type, node: Any = None) -> str:
    """Every option of a plugin class as commented yaml (values from ``node`` over the defaults).

    Plugin yaml files list every option so each can be overridden on the command line
    (``network.dropout=0.5``) and ``graspal --cfg job`` shows them all.
    """
    import yaml

    target = f"{cls.__module__}.{cls.__qualname__}"

    def lines(schema: type, values: dict[str, Any], indent: str) -> list[str]:
        out, comments = [], _field_comments(schema)
        for f in dataclasses.fields(schema):  # type: ignore[arg-type]
            note = f"  # {comments[f.name]}" if f.name in comments else ""
            value = values[f.name]
            if _nested(schema, f.name) is not None:
                out.append(f"{indent}{f.name}:{note}")
                out += lines(_nested(schema, f.name), value, indent + "  ")
            else:
                text = yaml.safe_dump(value, default_flow_style=True, width=1000).strip()
                text = text[:-4].strip() if text.endswith("...") else text
                out.append(f"{indent}{f.name}: {text}{note}")
        return out

    data = OmegaConf.to_container(OmegaConf.merge(OmegaConf.structured(cls.Config),
                                                  {k: v for k, v in dict(node or {}).items() if k != "_target_"}))
    doc = (cls.__doc__ or "").strip().splitlines()[0]
    return "\n".join([f"# {doc}", f"_target_: {target}", *lines(cls.Config, data, "")]) + "\n"


def _nested(schema: type, name: str) -> type | None:
    """The dataclass type of field ``name`` when it is one (resolving string annotations)."""
    import typing

    hint = typing.get_type_hints(schema).get(name)
    return hint if dataclasses.is_dataclass(hint) else None
