"""Plugin options are found through the entry point `graspal.configs`, graspal's own first, and stored in
Hydra's ConfigStore, where `group=name` finds them as it finds a yaml file."""

from __future__ import annotations

from conftest import compose_run

from graspal.app.builtin_options import OPTIONS
from graspal.app.plugins import plugin_options


def test_graspal_registers_its_own_options_through_the_entry_point() -> None:
    found = plugin_options()
    assert found[:len(OPTIONS)] == OPTIONS


def test_options_compose_as_config_group_options() -> None:
    cfg = compose_run(["+backend=pybullet", "motivator=ee", "motivator.lookahead=head", "network=conv5"])
    assert cfg.backend._target_ == "graspal.backends.pybullet.backend.PybulletBackend"
    assert cfg.backend.camera.width == 160
    assert (cfg.motivator._target_, cfg.motivator.lookahead) == ("graspal.motivators.expected_error.ExpectedError",
                                                                "head")
    assert cfg.network.conv_layers == 5 and cfg.controller._target_ == "graspal.control.programs.Grasp"


def test_an_experiment_merges_over_a_chosen_option() -> None:
    cfg = compose_run(["+backend=pybullet", "+experiment=wong2016"])
    assert cfg.backend.goals.x_left == [0.34, 0.34] and cfg.backend.physics_hz == 240
    assert cfg.stages == ["train"]


def test_an_arm_of_albl_can_be_dropped_or_changed() -> None:
    cfg = compose_run(["motivator=albl", "~motivator.arms.random", "motivator.arms.hybrid.lookahead=full",
                       "motivator.arms.medo.passes=10"])
    assert sorted(cfg.motivator.arms) == ["hybrid", "me", "medo", "mein"]
    assert cfg.motivator.arms.hybrid.lookahead == "full" and cfg.motivator.arms.medo.passes == 10
