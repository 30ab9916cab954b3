"""Every option is written once, in its dataclass field, and that one declaration is what the command
registers, checks and describes: ConfigStore's nodes are the dataclasses' defaults, every built-in option
has a one-line description, and `graspal --help` prints each with it."""

from __future__ import annotations

import dataclasses
import re
import typing

import pytest
from conftest import run_graspal
from hydra import compose, initialize_config_module
from hydra.core.config_store import ConfigStore
from omegaconf import OmegaConf

from graspal.app import cli, schema
from graspal.app.builtin_options import OPTIONS
from graspal.app.config import root_config
from graspal.core.options import PluginOption, help_of, option

IDS = [f"{o.group}={o.name}" for o in OPTIONS]


def fields(schema_type: type, prefix: str = "") -> list[tuple[str, dataclasses.Field]]:
    """Every option of ``schema_type`` by dotted key, nested sections' own options included."""
    hints = typing.get_type_hints(schema_type)
    out = []
    for f in dataclasses.fields(schema_type):
        out.append((prefix + f.name, f))
        if dataclasses.is_dataclass(hints[f.name]):
            out += fields(hints[f.name], f"{prefix}{f.name}.")
    return out


def test_every_group_has_its_options() -> None:
    groups: dict[str, set[str]] = {}
    for o in OPTIONS:
        groups.setdefault(o.group, set()).add(o.name)
    assert groups == {
        "backend": {"dataset", "pybullet"},
        "controller": {"reach", "compress", "grasp"},
        "network": {"conv1", "conv3", "conv5"},
        "motivator": {"random", "me", "medo", "mein", "ee", "hybrid", "albl"},
    }


@pytest.mark.parametrize("opt", OPTIONS, ids=IDS)
def test_the_option_names_its_class_and_that_class_takes_its_config(opt: PluginOption) -> None:
    node = schema.option_node(opt)
    assert schema.plugin_class(node, opt.group).Config is opt.config
    if opt.name != "dataset":  # its path is ??? (mandatory) until the user gives one
        schema.check(node, opt.group)


@pytest.mark.parametrize("opt", [o for o in OPTIONS if o.name != "dataset"], ids=lambda o: f"{o.group}={o.name}")
def test_configstore_holds_the_dataclass_defaults(opt: PluginOption) -> None:
    stored = ConfigStore.instance().load(f"{opt.group}/{opt.name}.yaml").node
    expected = {"_target_": opt.target, **dataclasses.asdict(opt.config(**opt.values))}
    assert OmegaConf.to_container(stored) == expected


@pytest.mark.parametrize("opt", OPTIONS, ids=IDS)
def test_an_options_node_is_what_omegaconf_makes_of_its_dataclass(opt: PluginOption) -> None:
    """The node is read from the dataclass's fields (fast); OmegaConf's structured config is the reference."""
    reference = {"_target_": opt.target,
                 **OmegaConf.to_container(OmegaConf.merge(OmegaConf.structured(opt.config), dict(opt.values)))}
    node = schema.option_node(opt)
    assert node == reference and repr(node) == repr(reference)  # the same values, of the same types (1 ≠ 1.0 here)


def test_an_options_values_naming_no_field_are_refused() -> None:
    with pytest.raises(TypeError, match=r"network=conv3: values names dropuot, not options of ConvNetConfig"):
        dataclasses.replace(next(o for o in OPTIONS if o.name == "conv3"), values={"dropuot": 0.5})


def test_a_mandatory_option_is_stored_as_missing() -> None:
    stored = ConfigStore.instance().load("backend/dataset.yaml").node
    assert OmegaConf.is_missing(stored, "path") and stored._target_ == "graspal.backends.dataset.DatasetBackend"


def test_every_built_in_option_has_a_one_line_description() -> None:
    schemas = [root_config(cli.STAGES), *(o.config for o in OPTIONS)]
    missing = sorted({f"{s.__qualname__}.{key}" for s in schemas for key, f in fields(s) if not help_of(f)})
    assert not missing, f"declare these with graspal.core.options.option(default, help): {missing}"
    assert all(o.help and "\n" not in o.help for o in OPTIONS)


def test_option_refuses_an_empty_or_multi_line_description() -> None:
    for bad in ("", "two\nlines"):
        with pytest.raises(ValueError, match="one non-empty line"):
            option(1, bad)
    copies = dataclasses.make_dataclass("C", [("xs", list, option([1, 2], "a list"))])
    first, second = copies(), copies()
    first.xs.append(3)
    assert second.xs == [1, 2]  # a mutable default is copied per instance


def composed_help(*overrides: str) -> str:
    with initialize_config_module("graspal.app.conf.app", version_base="1.3"):
        cfg = compose("config", overrides=list(overrides), return_hydra_config=True)
    return cli.options_help(_root_=cfg)


@pytest.mark.parametrize("opt", OPTIONS, ids=IDS)
def test_help_describes_every_option_of_the_chosen_plugin(opt: PluginOption) -> None:
    choice = f"+backend={opt.name}" if opt.group == "backend" else f"{opt.group}={opt.name}"
    text = composed_help(choice, *(["+backend.path=/data"] if opt.name == "dataset" else []))
    assert f"{opt.group}:  # {opt.name}: {opt.help}" in text
    for key, f in fields(opt.config):
        name = key.rsplit(".", 1)[-1]
        assert f"{name}:" in text and f"  # {help_of(f)}" in text, key


def test_help_describes_the_stages_options_with_the_composed_values() -> None:
    text = composed_help("collect.trials=7")
    assert "collect:  # collect: run trials on the backend and record them to MCAP" in text
    assert "  trials: 7  # N trials in all (training scenes and novel-object scenes)" in text
    assert "seed: 0  # seeds trials" in text
    assert not re.search(r"\b00[01]\b", text), "name the papers: Takahashi et al. 2018, Wong et al. 2016"


def test_graspal_help_prints_plugins_and_options_with_descriptions(tmp_path) -> None:
    out = run_graspal("--help", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    for o in OPTIONS:
        assert f"{o.group}={o.name}" in out.stdout and o.help in out.stdout
    assert "  passes:" not in out.stdout  # only the chosen motivator's (random's) options are listed
    assert "motivator:  # random: Random (R), Takahashi et al. 2018 eq. (8)" in out.stdout
    assert "  implementation: fast  # the scorer:" in out.stdout
