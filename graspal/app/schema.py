"""Config schemas: every plugin's options are a dataclass, checked before any work starts.

A plugin is a class named by ``_target_`` in a config node. It declares its options as a
dataclass ``Config`` (typed fields, each declared with :func:`graspal.core.options.option` and its one-line
description) and is constructed as ``cls(config)``. :func:`build` merges the node into that schema,
so a wrong type or an unknown key fails with the key's full path, and runs the dataclass's
``__post_init__``, where :func:`require` checks ranges; before it, :func:`check_numbers` refuses a float
that is not finite (unless the Config names the field in ``may_be_infinite``) and an integer no int64 holds.
Each plugin option is registered in Hydra's ConfigStore from its Config (:func:`store_options`).
"""

from __future__ import annotations

import dataclasses
import importlib.util
from typing import Any, Iterable, Mapping, TypeVar

from hydra.core.config_store import ConfigStore
from hydra.utils import get_class
from omegaconf import Container, DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from graspal.core.errors import ConfigError, require
from graspal.core.numbers import check_numbers, nested_dataclass
from graspal.core.options import PluginOption

T = TypeVar("T")


def chosen(cfg: Any, group: str) -> bool:
    """Whether ``group`` names a plugin: its node has a ``_target_``. A node of options alone is the settings
    a preset gives for when the group is chosen (wong2016's fixed goal for any ``+backend=``)."""
    node = cfg.get(group)
    return node is not None and OmegaConf.select(node, "_target_", default=None) is not None


def type_name(hint: Any) -> str:
    """A field's type as a message names it: ``int``, ``list[float]``, ``str | None``."""
    import typing

    return str(hint).replace("typing.", "") if typing.get_args(hint) else getattr(hint, "__name__", str(hint))


def _describe(err: OmegaConfBaseException, prefix: str, schema: type, data: dict[str, Any]) -> str:
    """``key=value: expected <type>`` for a value of a schema's own field, else the key and OmegaConf's line."""
    import typing

    field = getattr(err, "key", None)
    hint = typing.get_type_hints(schema).get(field) if isinstance(field, str) and field in data else None
    if hint is not None:
        return f"{prefix}.{field}={data[field]!r}: expected {type_name(hint)}"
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
        nested = nested_dataclass(schema, name)
        if nested is not None:
            require(isinstance(value, dict), f"{path}.{name}", value, f"a mapping of {nested.__qualname__} options")
            to_schema(nested, value, f"{path}.{name}")
    try:
        merged = OmegaConf.merge(OmegaConf.structured(schema), data)
        check_numbers(schema, OmegaConf.to_container(merged))  # before __post_init__ compares them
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
        "a plugin class with a dataclass `Config`",
    )
    return cls


def config_class(node: Any, path: str, registered: Mapping[str, type]) -> type:
    """The ``Config`` of the plugin a node names: a registered option's (``registered``: target -> Config), its
    module found but not yet imported (a network's imports torch: that waits for the stage that builds it),
    else the class's own, imported."""
    target = node.get("_target_") if node is not None else None
    if isinstance(target, str) and target in registered:
        module = target.rpartition(".")[0]
        try:
            found = importlib.util.find_spec(module) is not None
        except (ImportError, ValueError):
            found = False
        require(found, f"{path}._target_", target, f"a plugin class in an installed module ({module} is not)")
        return registered[target]
    return plugin_class(node, path).Config


def check(node: Any, path: str, registered: Mapping[str, type] | None = None) -> Any:
    """Validate a plugin node against its class's ``Config``, and the plugin nodes it holds (the fields the
    Config names in ``plugin_options``); return the config. ``registered``: target -> Config of the registered
    plugin options, whose classes are not imported to check them."""
    registered = registered or {}
    config = to_schema(config_class(node, path, registered), node, path)
    for key in getattr(config, "plugin_options", ()):
        for name, part in getattr(config, key).items():
            check(part, f"{path}.{key}.{name}", registered)
    return config


def build(node: Any, path: str, **extra: Any) -> Any:
    """Validate a plugin node and construct the plugin as ``cls(config, **parts, **extra)``.

    A plugin that composes others (ALBL's arms) names, in its Config's ``plugin_options``, the fields that map
    names to plugin nodes; each is built here and passed as the keyword of that field, name -> plugin.
    """
    cls = plugin_class(node, path)
    config = to_schema(cls.Config, node, path)
    parts = {key: {name: build(part, f"{path}.{key}.{name}") for name, part in getattr(config, key).items()}
             for key in getattr(config, "plugin_options", ())}
    return cls(config, **parts, **extra)


def _plain(value: Any) -> Any:
    """``value`` with dataclasses as dicts and tuples as lists, as a config node holds them."""
    if isinstance(value, Container):
        return OmegaConf.to_container(value)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


def _defaults(config: type) -> dict[str, Any]:
    """Every field of the dataclass ``config`` at its default (``???`` where it has none, as OmegaConf marks it)."""
    def default(field: dataclasses.Field) -> Any:
        if field.default is not dataclasses.MISSING:
            return field.default
        return field.default_factory() if field.default_factory is not dataclasses.MISSING else "???"

    return {field.name: _plain(default(field)) for field in dataclasses.fields(config)}


def _merged(base: dict[str, Any], values: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``values`` over it, nested mappings merged key by key."""
    out = dict(base)
    for key, value in values.items():
        out[key] = (_merged(out[key], value) if isinstance(value, Mapping) and isinstance(out.get(key), dict)
                    else _plain(value))
    return out


def option_node(option: PluginOption) -> dict[str, Any]:
    """The config node of a plugin option: its class's ``_target_`` and every option's default (over Config's
    defaults, the option's ``values``), so each can be overridden (``network.dropout=0.5``) and ``--cfg job``
    shows them all. A plain mapping, not a typed node: graspal's own check reports a bad key in one line. Read
    from the dataclass's fields, not through ``OmegaConf.structured`` (a hundredth of its time: every command
    line, ``--help`` too, stores every option)."""
    return {"_target_": option.target, **_merged(_defaults(option.config), option.values)}


def store_options(options: Iterable[PluginOption]) -> None:
    """Register each plugin option in Hydra's ConfigStore as ``group/name`` (what ``motivator=ee`` loads)."""
    store = ConfigStore.instance()
    for option in options:
        store.store(group=option.group, name=option.name, node=option_node(option), provider="graspal")
