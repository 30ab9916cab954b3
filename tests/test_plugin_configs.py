"""Every built-in plugin's yaml names a real plugin class and lists each of its options once."""

from __future__ import annotations

import dataclasses
import typing
from pathlib import Path

import pytest
from conftest import REPO
from omegaconf import OmegaConf

from graspal import schema

YAMLS = sorted((REPO / "conf" / "plugins").glob("*/*.yaml"))


def keys(schema_type: type, prefix: str = "") -> set[str]:
    hints = typing.get_type_hints(schema_type)
    out: set[str] = set()
    for f in dataclasses.fields(schema_type):
        nested = hints[f.name]
        out |= keys(nested, f"{prefix}{f.name}.") if dataclasses.is_dataclass(nested) else {prefix + f.name}
    return out


def node_keys(node: dict, prefix: str = "") -> set[str]:
    """Dotted keys of ``node``'s options; a mapping of plugin nodes (ALBL's arms: each has a _target_) is one."""
    out: set[str] = set()
    for k, v in node.items():
        nested = isinstance(v, dict) and not any(isinstance(x, dict) and "_target_" in x for x in v.values())
        out |= node_keys(v, f"{prefix}{k}.") if nested else {prefix + k}
    return out


def test_every_group_has_its_options() -> None:
    groups = {p.parent.name: set() for p in YAMLS}
    for p in YAMLS:
        groups[p.parent.name].add(p.stem)
    assert groups == {
        "backend": {"dataset", "pybullet"},
        "controller": {"reach", "compress", "grasp"},
        "network": {"conv1", "conv3", "conv5"},
        "motivator": {"random", "me", "medo", "mein", "ee", "hybrid", "albl"},
    }


@pytest.mark.parametrize("path", YAMLS, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_yaml_lists_every_option_of_its_class(path: Path) -> None:
    node = OmegaConf.to_container(OmegaConf.load(path))
    cls = schema.plugin_class(node, path.parent.name)
    listed = node_keys({k: v for k, v in node.items() if k != "_target_"})
    assert listed == keys(cls.Config), f"regenerate with graspal.schema.options_yaml({cls.__name__})"
    if path.stem != "dataset":  # its path is ??? (mandatory) until the user gives one
        schema.check(node, path.parent.name)


def test_options_yaml_round_trips_values_and_comments() -> None:
    from graspal.networks.conv import ConvNet

    text = schema.options_yaml(ConvNet, {"conv_layers": 5})
    node = OmegaConf.create(text)
    assert node.conv_layers == 5 and node._target_ == "graspal.networks.conv.ConvNet"
    assert "# p of the dropout layer" in text
