"""The fast motivators (fast.py, fast_lookahead.py) against the reference oracle of 000 eqs. (2)–(8).

For fixed seeds, every fast scorer must give the reference's scores within TOL, the same x*, and leave
``context.generator`` in the reference's state (so the next query draws the same), on real networks:
TinyNetwork (test_motivators), small ConvNets (conv1, conv3 at reduced input sizes, dropout on) and
networks off the fast path's assumptions, where the fast scorers must fall back to the same answer.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from test_motivators import TinyNetwork
from torch import nn

from graspal.app import schema
from graspal.core.errors import ConfigError
from graspal.core.pool import Candidates
from graspal.motivators import fast, fast_lookahead, first_step, reference
from graspal.motivators.base import QueryContext, UpdateRule
from graspal.motivators.common import predict
from graspal.motivators.entropy import InputNoise, MaxEntropy, MCDropout
from graspal.motivators.expected_error import ExpectedError, Hybrid
from graspal.motivators.random import Random
from graspal.networks.config import ProbeConfig
from graspal.networks.conv import ConvNet
from graspal.training.step import optimizer, train_step

# Scores are entropies in nats computed in float32; the fast scorers sum in other orders (one GEMM over
# all N·|U_s| rows, the closed-form update) than the reference, so they agree to rounding, not bit for bit.
TOL = 1e-6

RADIUS = [0.03, 0.02, 0.03, 0.03, 0.02, 0.03, 0.1]
SCORERS = {  # name: (reference, fast), both (network, context) -> scores
    "me": (reference.max_entropy, fast.max_entropy),
    "medo": (lambda n, c: reference.mc_dropout(n, c, 7), lambda n, c: fast.mc_dropout(n, c, 7)),
    "mein": (lambda n, c: reference.input_noise(n, c, 6, RADIUS), lambda n, c: fast.input_noise(n, c, 6, RADIUS)),
    "ee-full": (reference.expected_error, fast_lookahead.expected_error),
    "ee-head": (lambda n, c: reference.expected_error(n, c, "head"),
                lambda n, c: fast_lookahead.expected_error(n, c, "head")),
    "hybrid-full": (reference.hybrid, fast_lookahead.hybrid),
    "hybrid-head": (lambda n, c: reference.hybrid(n, c, "head"), lambda n, c: fast_lookahead.hybrid(n, c, "head")),
}


class NoisyTiny(TinyNetwork):
    """TinyNetwork with Gaussian dropout, u·(1 + 0.5·ε), ε ~ N(0, 1): torch.randn over 9 columns draws
    differently in one call than row by row, so the fast scorers must call the head as the reference does."""

    def __init__(self, seed: int) -> None:
        super().__init__(seed=seed)
        self.has_dropout = True

    def head(self, features: torch.Tensor, g: torch.Tensor, s: torch.Tensor,
             generator: torch.Generator | None = None) -> torch.Tensor:
        u = torch.cat([features, g, s], dim=1)
        if self.training:
            u = u * (1 + 0.5 * torch.randn(u.shape, generator=generator))
        return self.linear(u)


class TanhHead(nn.Module):
    """A two-layer head with tanh between its layers: not an MLP of ReLUs, so fast EE falls back."""

    def __init__(self, seed: int = 0) -> None:
        super().__init__()
        self.input_size = (4, 5)
        self.has_dropout = False
        self.first, self.second = nn.Linear(9, 6), nn.Linear(6, 2)
        gen = torch.Generator().manual_seed(seed)
        with torch.no_grad():
            for p in self.parameters():
                p.copy_(torch.randn(p.shape, generator=gen))

    def trunk(self, z: torch.Tensor) -> torch.Tensor:
        return torch.nan_to_num(z).mean(dim=(1, 2)).unsqueeze(1)

    def head(self, features, g, s, generator=None):
        return self.second(torch.tanh(self.first(torch.cat([features, g, s], dim=1))))

    def forward(self, z, g, s, generator=None):
        return self.head(self.trunk(z), g, s, generator)


class ScaledHead(TinyNetwork):
    """TinyNetwork with a learnt logit scale outside any nn.Linear: fast EE falls back."""

    def __init__(self, seed: int = 0) -> None:
        super().__init__(seed=seed)
        self.scale = nn.Parameter(torch.tensor(1.5))

    def head(self, features, g, s, generator=None):
        return self.scale * super().head(features, g, s, generator)


def conv(layers: int, height: int, width: int, seed: int, hidden: int = 256, probes: bool = False) -> ConvNet:
    return ConvNet(ConvNet.Config(conv_layers=layers, input_height=height, input_width=width, hidden=hidden,
                                  dropout=0.5, probes=ProbeConfig(enabled=probes)), seed=seed)


NETWORKS = {
    "tiny": lambda: TinyNetwork(dropout=0.3, seed=11),
    "conv1": lambda: conv(1, 24, 32, seed=1, hidden=48),
    "conv3": lambda: conv(3, 48, 64, seed=2),
    "conv3+probes": lambda: conv(3, 48, 64, seed=3, probes=True),  # the probes move with MEIN's noisy goals
}


def candidates(network: nn.Module, n: int, seed: int) -> Candidates:
    """n candidates from a pool of n + 4 rows of the network's input size (a few depth pixels missing)."""
    rng = np.random.default_rng(seed)
    h, w = network.input_size
    z = rng.uniform(0.3, 3.0, (n + 4, h, w)).astype(np.float32)
    z[rng.random(z.shape) < 0.02] = np.nan
    g = (np.array([0.34, 0.30, 0.30, 0.34, -0.30, 0.30, 0.0]) + rng.normal(0, 0.1, (n + 4, 7))).astype(np.float32)
    s = rng.normal(0, 0.3, (n + 4, 1)).astype(np.float32)
    index = rng.permutation(n + 4)[:n]
    return Candidates(torch.from_numpy(z), torch.from_numpy(g), torch.from_numpy(s), torch.from_numpy(index))


def context(network: nn.Module, seed: int, n: int = 9, rule: UpdateRule | None = None,
            batch_size: int = 4) -> QueryContext:
    return QueryContext(candidates(network, n, seed), candidates(network, 6, seed + 50),
                        rule or UpdateRule("adam", 0.01, 1), batch_size, torch.Generator().manual_seed(seed))


def both(name: str, network: nn.Module, make: callable) -> tuple[torch.Tensor, torch.Tensor]:
    """(reference, fast) scores of ``name`` on fresh copies of one context; asserts equal generator states."""
    ref, quick = SCORERS[name]
    c_ref, c_fast = make(), make()
    expected, got = ref(network, c_ref), quick(network, c_fast)
    assert torch.equal(c_ref.generator.get_state(), c_fast.generator.get_state()), "different draws"
    return expected, got


def assert_same(expected: torch.Tensor, got: torch.Tensor) -> None:
    assert got.shape == expected.shape and got.dtype == expected.dtype
    assert torch.allclose(got, expected, rtol=0, atol=TOL), float((got - expected).abs().max())
    assert int(torch.argmax(got)) == int(torch.argmax(expected))


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("net", list(NETWORKS))
@pytest.mark.parametrize("name", list(SCORERS))
def test_fast_scores_are_the_references(name: str, net: str, seed: int) -> None:
    network = NETWORKS[net]()
    expected, got = both(name, network, lambda: context(network, seed))
    assert_same(expected, got)
    assert float(expected.max() - expected.min()) > 10 * TOL  # the candidates are told apart


@pytest.mark.parametrize("rule", [UpdateRule("rmsprop", 0.01, 1), UpdateRule("adam", 1e-4, 1),
                                  UpdateRule("adam", 0.05, 2)], ids=str)
@pytest.mark.parametrize("name", ["ee-full", "ee-head", "hybrid-head"])
def test_lookahead_follows_the_update_rule(name: str, rule: UpdateRule) -> None:
    """RMSprop's and Adam's closed first steps; M_G = 2 has none, so the reference's loop runs."""
    network = conv(3, 48, 64, seed=3)
    assert_same(*both(name, network, lambda: context(network, 4, n=7, rule=rule)))


@pytest.mark.parametrize("name", ["medo", "ee-full", "ee-head"])
def test_draws_that_do_not_concatenate_follow_the_references_calls(name: str) -> None:
    network = NoisyTiny(seed=5)
    assert not fast.concatenates(network.train().head, tuple(torch.rand(2, k) for k in (1, 7, 1)),
                                 torch.Generator().manual_seed(0))
    # rows that hide the masks (all zeros here, a dead ReLU in a real head) must not fool the probe
    assert not fast.concatenates(network.head, tuple(torch.zeros(2, k) for k in (1, 7, 1)),
                                 torch.Generator().manual_seed(0))
    network.eval()
    assert_same(*both(name, network, lambda: context(network, 6)))


@pytest.mark.parametrize("network", [TanhHead(seed=7), ScaledHead(seed=8)], ids=["tanh", "scale"])
@pytest.mark.parametrize("name", ["ee-full", "ee-head", "hybrid-full"])
def test_heads_off_the_closed_form_fall_back_to_the_reference(network: nn.Module, name: str) -> None:
    assert_same(*both(name, network, lambda: context(network, 9)))


def test_a_trained_networks_tiny_gradients_keep_adams_epsilon() -> None:
    """A confident network's gradients are ~ε, where Adam's first step is far from −lr·sign(g)."""
    network = conv(3, 48, 64, seed=4)
    c = context(network, 10, n=12, rule=UpdateRule("adam", 1e-4, 1))
    z, g, s = fast.rows(c.candidates)
    y = (torch.nan_to_num(z).mean(dim=(1, 2)) > 1.6).long()
    opt = torch.optim.Adam(network.parameters(), lr=3e-3)
    for _ in range(60):
        train_step(network, opt, (z, g, s), y, torch.Generator().manual_seed(0))
    network.zero_grad(set_to_none=True)
    p = torch.softmax(predict(network, c.candidates, 4), dim=-1)
    assert float(p.max(dim=-1).values.median()) > 0.999
    for name in ("ee-head", "ee-full"):
        assert_same(*both(name, network, lambda: context(network, 10, n=12, rule=UpdateRule("adam", 1e-4, 1))))


@pytest.mark.parametrize("name", ["adam", "rmsprop"])
def test_first_step_is_the_optimisers_own(name: str) -> None:
    grad = torch.tensor([0.0, 1e-12, -1e-9, 1e-8, -3e-8, 1e-6, -1e-3, 0.5, -40.0])
    param = torch.zeros_like(grad, requires_grad=True)
    opt = optimizer(name, 1e-3, [param])
    param.grad = grad.clone()
    opt.step()
    s, eps = first_step.first_step(UpdateRule(name, 1e-3, 1))
    assert torch.allclose(first_step.step(grad, s, eps), param.detach(), rtol=1e-6, atol=0)


def stepped_case(pairs: int, n_in: int, n_out: int, seed: int, d_scale: float, tiny_x: int) -> tuple:
    """A layer's U_e inputs and outputs, and per-pair (d, x): ReLU-like x with zeros and ``tiny_x`` near-zero
    columns, d with zero rows and magnitudes spread over decades around ``d_scale``."""
    gen = torch.Generator().manual_seed(seed)
    weight, bias = torch.randn(n_out, n_in, generator=gen) * 0.1, torch.randn(n_out, generator=gen) * 0.1
    x_e = torch.relu(torch.randn(12, n_in, generator=gen))
    x = torch.relu(torch.randn(pairs, n_in, generator=gen))
    x[:, :tiny_x] = torch.rand(pairs, tiny_x, generator=gen) * 1e-9
    d = torch.randn(pairs, n_out, generator=gen) * d_scale * 10.0 ** (-4 * torch.rand(pairs, n_out, generator=gen))
    d[torch.rand(pairs, n_out, generator=gen) < 0.5] = 0.0
    return weight, bias, x_e, x, d


@pytest.mark.parametrize("n_in", [5, 40, 300])
@pytest.mark.parametrize("d_scale", [1.0, 1e-4, 1e-8], ids=["far", "mixed", "eps"])
@pytest.mark.parametrize("block", [None, 40], ids=["one-block", "blocks"])
def test_stepped_outputs_are_the_stepped_layers(n_in: int, d_scale: float, block: int | None,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    """Every regime of first_step.stepped_outputs (series rows, small columns, rows summed entry by entry,
    in blocks of pairs or not, layers narrower than SMALL_COLUMNS) against W + ΔW formed entry by entry
    in float64."""
    if block is not None:
        monkeypatch.setattr(first_step, "ENTRY_FLOATS", block * n_in)
    s, eps = 1e-3, 1e-8
    weight, bias, x_e, x, d = stepped_case(7, n_in, 30, seed=n_in, d_scale=d_scale, tiny_x=3)
    rows, before, after = first_step.stepped_outputs(x_e @ weight.T + bias, x_e, d, x, True, s, eps)
    d64, x64 = d.double(), x.double()
    stepped = weight.double() - s * first_step.phi(d64[:, :, None] * x64[:, None, :], eps)
    want = stepped @ x_e.double().T + (bias.double() - s * first_step.phi(d64, eps))[:, :, None]
    moving = (d != 0).sum(dim=1)
    assert rows.shape[1] == int(moving.max()) and all(set(rows[i, :m].tolist()) == set(d[i].nonzero().view(-1).tolist())
                                                    for i, m in enumerate(moving))
    picked = rows[:, :, None].expand_as(after)
    assert torch.allclose(after.double(), want.gather(1, picked), rtol=0, atol=1e-5)
    assert torch.equal(before, (x_e @ weight.T + bias).T[rows])
    assert float((want - (x_e @ weight.T + bias).T.double()).abs().max()) > 100 * 1e-5  # the step is seen


@pytest.mark.parametrize("name", ["medo", "mein"])
def test_split_heads_lift_each_candidate_once(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """ConvNet splits its head (HeadSplit): the features' share of the hidden layer is computed once per
    candidate; only the readout (dropout, output layer) is repeated, and the goals' join where they are
    noisy (MEIN)."""
    network = conv(1, 24, 32, seed=16, hidden=32)
    seen = {"lift": [], "join": [], "readout": []}
    for method in seen:
        def counted(*args, _method=getattr(network, method), _name=method, **kwargs):
            seen[_name].append(len(args[0]))
            return _method(*args, **kwargs)
        monkeypatch.setattr(network, method, counted)
    SCORERS[name][1](network, context(network, 17, n=9))
    copies = 7 if name == "medo" else 6
    assert [n for n in seen["lift"] if n > 2] == [9]  # rows > 2: not fast.is_split's or fast.concatenates's probes
    assert sum(n for n in seen["join"] if n > 2) == (9 if name == "medo" else copies * 9)
    assert sum(n for n in seen["readout"] if n > 2) == copies * 9


class ScaledConv(ConvNet):
    """A ConvNet whose head scales its logits, inheriting join and readout that no longer make its head."""

    def head(self, features, g, s, generator=None):
        return 2.0 * super().head(features, g, s, generator)


@pytest.mark.parametrize(("layers", "probes"), [(1, False), (3, False), (3, True)])
def test_a_conv_nets_split_is_its_head(layers: int, probes: bool) -> None:
    network = conv(layers, 48, 64, seed=20, probes=probes).train()
    f, g, s = network.trunk(torch.rand(5, 48, 64) + 0.5), torch.rand(5, 7), torch.rand(5, 1)
    lifted = network.join(network.lift(f), g, s)
    for seed in (0, 1):  # the same masks from the same generator, in training mode
        split = network.readout(lifted, torch.Generator().manual_seed(seed))
        whole = network.head(f, g, s, torch.Generator().manual_seed(seed))
        assert torch.allclose(split, whole, rtol=1e-5, atol=1e-6)


def test_a_split_that_is_not_the_head_is_not_used() -> None:
    network = ScaledConv(ConvNet.Config(conv_layers=1, input_height=24, input_width=32, hidden=32, dropout=0.5), seed=18)
    f, g, s = torch.rand(2, network.features), torch.rand(2, 7), torch.rand(2, 1)
    assert not fast.is_split(network, f, g, s) and fast.is_split(conv(1, 24, 32, seed=18, hidden=32), f, g, s)
    assert_same(*both("medo", network, lambda: context(network, 19)))


def test_head_only_step_moves_the_head_and_keeps_the_trunk() -> None:
    network = conv(1, 24, 32, seed=9, hidden=16)
    before = {k: v.clone() for k, v in network.state_dict().items()}
    x = fast.rows(candidates(network, 1, 0))
    train_step(network, optimizer("adam", 0.01, network.parameters()), x, torch.tensor([1]),
               torch.Generator().manual_seed(0), head_only=True)
    moved = {k for k, v in network.state_dict().items() if not torch.equal(v, before[k])}
    assert moved == {"hidden.weight", "hidden.bias", "output.weight", "output.bias"}


def test_head_lookahead_equals_full_where_the_trunk_has_no_weights() -> None:
    network = TinyNetwork(dropout=0.2, seed=12)
    full = reference.expected_error(network, context(network, 2))
    head = reference.expected_error(network, context(network, 2), "head")
    assert torch.equal(full, head)


@pytest.mark.parametrize("name", list(SCORERS))
@pytest.mark.parametrize("training", [True, False], ids=["train-mode", "eval-mode"])
def test_fast_scorers_leave_the_network_and_global_rng_untouched(name: str, training: bool) -> None:
    network = conv(1, 24, 32, seed=13, hidden=16).train(training)
    before = {k: v.clone() for k, v in network.state_dict().items()}
    rng = torch.get_rng_state()
    scores = SCORERS[name][1](network, context(network, 3, n=5))
    assert scores.shape == (5,) and torch.isfinite(scores).all()
    assert all(torch.equal(before[k], v) for k, v in network.state_dict().items())
    assert [m.training for m in network.modules()] == [training] * len(list(network.modules()))
    assert all(p.grad is None for p in network.parameters())
    assert torch.equal(torch.get_rng_state(), rng)
    assert all(not m._forward_hooks for m in network.modules())


def test_configs_default_to_fast_and_keep_the_reference() -> None:
    for cls in (Random, MaxEntropy, MCDropout, InputNoise, ExpectedError, Hybrid):
        built = schema.build({"_target_": f"{cls.__module__}.{cls.__name__}"}, "motivator")
        assert built.config.implementation == "fast" and set(cls.scorers) == set(cls.Config.implementations)
        assert built.scorers["reference"].__module__ == "graspal.motivators.reference"
    ee = schema.build({"_target_": "graspal.motivators.expected_error.Hybrid", "implementation": "reference",
                       "lookahead": "head"}, "motivator")
    network = TinyNetwork(seed=14)
    assert torch.equal(ee.scores(network, context(network, 5)), reference.hybrid(network, context(network, 5), "head"))
    assert ExpectedError.Config().lookahead == "full"


@pytest.mark.parametrize("target", ["ExpectedError", "Hybrid"])
def test_bad_lookahead_names_its_key(target: str) -> None:
    with pytest.raises(ConfigError, match=r"motivator\.lookahead"):
        schema.build({"_target_": f"graspal.motivators.expected_error.{target}", "lookahead": "linear"}, "motivator")


def test_random_fast_is_the_reference_draw() -> None:
    network = TinyNetwork()
    a, b = context(network, 8, n=30), context(network, 8, n=30)
    assert torch.equal(Random(Random.Config()).scores(network, a), reference.uniform(network, b))
    assert math.isclose(float(Random(Random.Config()).scores(network, a).sum()), 1.0)


def test_the_closed_form_applies_to_mlp_heads_only() -> None:
    for make in NETWORKS.values():
        network = make()
        for lookahead in ("full", "head"):
            assert fast_lookahead.future_entropies(network, context(network, 0), lookahead) is not None
    for network in (TanhHead(seed=1), ScaledHead(seed=1)):
        assert fast_lookahead.future_entropies(network, context(network, 0), "head") is None
    network = TinyNetwork(seed=1)
    assert fast_lookahead.future_entropies(network, context(network, 0, rule=UpdateRule("adam", 0.01, 2)),
                                           "full") is None


@pytest.mark.parametrize("name", list(SCORERS))
def test_no_candidates_no_scores(name: str) -> None:
    network = conv(1, 24, 32, seed=1, hidden=16)
    assert SCORERS[name][1](network, context(network, 0, n=0)).shape == (0,)


@pytest.mark.parametrize("name", ["me", "medo", "mein", "ee-head", "hybrid-full"])
def test_a_live_scene_shares_one_depth_image(name: str) -> None:
    """Live candidates (one scene, many goals): z has one row, z_index points every candidate at it."""
    network = conv(1, 24, 32, seed=15, hidden=32)

    def make() -> QueryContext:
        c = context(network, 7, n=8)
        live = Candidates(c.candidates.z[:1], c.candidates.g, c.candidates.s, c.candidates.index,
                          z_index=torch.zeros(8, dtype=torch.long))
        return QueryContext(live, c.evaluation, c.update, c.batch_size, c.generator)

    assert_same(*both(name, network, make))
