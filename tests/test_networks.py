"""The 1/3/5-conv grasp networks: 001 §II-D / Fig. 9 shapes, input handling, dropout, config checks."""

from __future__ import annotations

import math

import pytest
import torch
from omegaconf import OmegaConf
from torch import nn

from graspal.app.schema import build
from graspal.core.errors import ConfigError
from graspal.networks.conv import ConvNet

# (C, H, W) after each conv layer on 120×160 (001 prints W×H×C: 38×29×16 — see conv.py — and 18×13×32).
PAPER_SHAPES = {
    1: [(16, 29, 39)],
    3: [(16, 29, 39), (32, 13, 18), (32, 5, 8)],
    5: [(16, 29, 39), (32, 13, 18), (32, 5, 8), (32, 4, 7), (32, 3, 6)],
}


def inputs(net: ConvNet, batch: int = 3, seed: int = 0) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    gen = torch.Generator().manual_seed(seed)
    h, w = net.input_size
    z = 0.5 + 2.0 * torch.rand(batch, h, w, generator=gen)
    g = torch.tensor([0.34, 0.30, 0.30, 0.34, -0.30, 0.30, 10.0]) + 0.05 * torch.rand(batch, 7, generator=gen)
    s = 0.3 * torch.rand(batch, 1, generator=gen)
    return z, g, s


def network(seed: int = 0, **overrides) -> ConvNet:
    return build({"_target_": "graspal.networks.conv.ConvNet", **overrides}, "network", seed=seed)


@pytest.mark.parametrize("layers", [1, 3, 5])
def test_layer_shapes_follow_001_on_120x160(layers: int) -> None:
    net = network(conv_layers=layers)
    assert net.input_size == (120, 160)
    x = torch.zeros(2, 1, 120, 160)
    seen = []
    for module in net.convs:
        x = module(x)
        if isinstance(module, nn.ReLU):
            seen.append(tuple(x.shape[1:]))
    assert seen == PAPER_SHAPES[layers]
    shapes = dict(net.layer_shapes())
    assert [shapes[f"conv{i + 1}"] for i in range(layers)] == PAPER_SHAPES[layers]
    features = math.prod(PAPER_SHAPES[layers][-1])
    assert shapes["features"] == (features,) and shapes["joined"] == (features + 8,)
    assert shapes["hidden"] == (256,) and shapes["output"] == (2,)
    z, g, s = inputs(net)
    assert net.trunk(z).shape == (3, features)
    assert net(z, g, s).shape == (3, 2)
    assert net.signature()["architecture"] == f"conv{layers}"
    assert net.signature()["input_size"] == [120, 160]


@pytest.mark.parametrize("layers", [1, 3, 5])
def test_flops_match_a_count_from_the_running_layers(layers: int) -> None:
    net = network(conv_layers=layers)
    counted = []

    def hook(module: nn.Module, args, out: torch.Tensor) -> None:
        if isinstance(module, nn.Conv2d):
            counted.append(2 * out[0].numel() * module.in_channels * module.kernel_size[0] * module.kernel_size[1])
        else:
            counted.append(2 * module.in_features * module.out_features)

    for module in net.modules():
        if isinstance(module, (nn.Conv2d, nn.Linear)):
            module.register_forward_hook(hook)
    net(*inputs(net, batch=1))
    assert net.flops() == sum(counted)


def test_trunk_then_head_is_forward_and_the_trunk_ignores_goals() -> None:
    net = network(conv_layers=3).eval()
    z, g, s = inputs(net)
    torch.testing.assert_close(net.head(net.trunk(z), g, s), net(z, g, s), rtol=0, atol=0)
    assert not torch.equal(net(z, g, s), net(z, g + 0.1, s))  # g reaches the output
    assert not torch.equal(net(z, g, s), net(z, g, s + 0.1))  # so does s


def test_missing_depth_is_filled_and_depth_is_clipped() -> None:
    net = network(conv_layers=3, depth_fill=1.25, depth_min=0.5, depth_max=2.0).eval()
    z, g, s = inputs(net)
    holes, filled = z.clone(), z.clone()
    holes[:, 10:30, 40:80] = float("nan")
    filled[:, 10:30, 40:80] = 1.25
    torch.testing.assert_close(net(holes, g, s), net(filled, g, s), rtol=0, atol=0)
    far, clipped = z.clone(), z.clone()
    far[:, :5] = 9.0
    clipped[:, :5] = 2.0
    torch.testing.assert_close(net(far, g, s), net(clipped, g, s), rtol=0, atol=0)
    assert torch.isfinite(net(holes, g, s)).all()


def test_goal_and_head_scaling_are_the_configs() -> None:
    base = network(conv_layers=1, seed=3)
    moved = network(conv_layers=1, goal_offset=[0.44, 0.3, 0.3, 0.34, -0.3, 0.3, 5.0],
                    goal_scale=[0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 2.0], head_offset=0.2, head_scale=0.5)
    moved.load_state_dict(base.state_dict())
    z, g, s = inputs(base)
    # (g − offset) / scale is the same when g moves with the offset and the scale grows accordingly.
    g2 = g.clone()
    g2[:, 0] += 0.1
    g2[:, 6] = 5.0 + 2.0 * (g[:, 6] - 10.0) / 10.0  # the default F_ref offset 10 N, scale 10 N
    torch.testing.assert_close(moved.eval()(z, g2, 0.2 + 0.5 * s), base.eval()(z, g, s))


def test_dropout_is_active_only_in_training_and_seeded_by_the_generator() -> None:
    net = network(conv_layers=3, dropout=0.5)
    assert net.has_dropout
    z, g, s = inputs(net, batch=8)
    f = net.trunk(z)
    net.train()
    a = net.head(f, g, s, torch.Generator().manual_seed(1))
    b = net.head(f, g, s, torch.Generator().manual_seed(1))
    c = net.head(f, g, s, torch.Generator().manual_seed(2))
    assert torch.equal(a, b) and not torch.equal(a, c)
    net.eval()
    assert torch.equal(net.head(f, g, s, torch.Generator().manual_seed(1)),
                       net.head(f, g, s, torch.Generator().manual_seed(2)))
    plain = network(conv_layers=3, dropout=0.0)
    assert not plain.has_dropout
    assert torch.equal(plain.train()(z, g, s), plain.eval()(z, g, s))


def test_same_seed_same_weights_other_seed_other_weights() -> None:
    a, b, c = (network(conv_layers=5, seed=seed) for seed in (7, 7, 8))
    assert all(torch.equal(x, y) for x, y in zip(a.state_dict().values(), b.state_dict().values()))
    assert not torch.equal(a.convs[0].weight, c.convs[0].weight)


def test_wrong_image_size_is_refused_with_the_expected_shape() -> None:
    net = network(conv_layers=3)
    with pytest.raises(ValueError, match=r"expected shape \(B, 120, 160\), got \(2, 60, 80\)"):
        net.trunk(torch.zeros(2, 60, 80))


@pytest.mark.parametrize(
    ("overrides", "key"),
    [
        ({"conv_layers": 6}, "conv_layers"),
        ({"conv_layers": 5, "input_height": 48, "input_width": 64}, "input_height/input_width"),
        ({"dropout": 1.0}, "dropout"),
        ({"depth_min": 2.0, "depth_max": 1.0}, "depth_max"),
        ({"goal_scale": [1.0, 1.0]}, "goal_scale"),
        ({"head_scale": 0.0}, "head_scale"),
    ],
)
def test_bad_configs_name_their_key(overrides: dict, key: str) -> None:
    with pytest.raises(ConfigError, match=f"network.{key}="):
        network(**overrides)


def test_unknown_key_is_refused() -> None:
    with pytest.raises(ConfigError, match="network.filters: unknown key"):
        network(filters=8)


@pytest.mark.parametrize("layers", [1, 3, 5])
def test_proposed_plugin_yaml_builds_the_network(layers: int) -> None:
    node = OmegaConf.create(PLUGIN_YAML.format(layers=layers))
    net = build(node, "network", seed=0)
    assert isinstance(net, ConvNet) and net.signature()["architecture"] == f"conv{layers}"
    assert net.config.goal_scale == [0.1] * 6 + [1.0] and net.config.depth_max == 3.5


PLUGIN_YAML = """
_target_: graspal.networks.conv.ConvNet
conv_layers: {layers}
input_height: 120
input_width: 160
hidden: 256
dropout: 0.0
depth_fill: 0.0
depth_min: 0.0
depth_max: 3.5
goal_offset: [0.34, 0.30, 0.30, 0.34, -0.30, 0.30, 0.0]
goal_scale: [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 1.0]
head_offset: 0.0
head_scale: 1.0
"""


def test_building_a_network_leaves_the_global_rng_alone() -> None:
    before = torch.random.get_rng_state()
    network(conv_layers=5, dropout=0.5)
    assert torch.equal(torch.random.get_rng_state(), before)
