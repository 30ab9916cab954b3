"""The reference motivators of 000 eqs. (2)–(8) against closed forms computed here in numpy.

TinyNetwork (also used by tests/test_query.py) is a real GraspNetwork small enough to solve by
hand: trunk = mean depth, head = one linear layer on u = [mean z, g, s] (9 inputs), with optional
inverted dropout on u whose masks come only from the ``generator`` it is given.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import torch
from torch import nn

from graspal.app import schema
from graspal.core.errors import ConfigError
from graspal.core.pool import Candidates
from graspal.motivators.base import QueryContext, UpdateRule
from graspal.motivators.common import entropy
from graspal.motivators.entropy import InputNoise, MaxEntropy, MCDropout
from graspal.motivators.expected_error import ExpectedError, Hybrid
from graspal.motivators.random import Random

INPUTS = 9  # u = [mean z, g (7), s]


class TinyNetwork(nn.Module):
    """logits = W · dropout([mean z, g, s]) + b, on (4, 5) depth images."""

    def __init__(self, dropout: float = 0.0, seed: int = 0) -> None:
        super().__init__()
        self.input_size = (4, 5)
        self.p = dropout
        self.has_dropout = dropout > 0
        self.linear = nn.Linear(INPUTS, 2)
        gen = torch.Generator().manual_seed(seed)
        with torch.no_grad():
            self.linear.weight.copy_(torch.randn(2, INPUTS, generator=gen))
            self.linear.bias.copy_(torch.randn(2, generator=gen) * 0.1)

    def trunk(self, z: torch.Tensor) -> torch.Tensor:
        return torch.nan_to_num(z).mean(dim=(1, 2)).unsqueeze(1)

    def head(self, features: torch.Tensor, g: torch.Tensor, s: torch.Tensor,
             generator: torch.Generator | None = None) -> torch.Tensor:
        u = torch.cat([features, g, s], dim=1)
        if self.training and self.has_dropout:
            if generator is None:
                raise RuntimeError("TinyNetwork: dropout needs an explicit generator (no global RNG)")
            keep = torch.rand(u.shape, generator=generator, device=generator.device) >= self.p
            u = u * keep.to(u.device, u.dtype) / (1.0 - self.p)
        return self.linear(u)

    def forward(self, z: torch.Tensor, g: torch.Tensor, s: torch.Tensor,
                generator: torch.Generator | None = None) -> torch.Tensor:
        return self.head(self.trunk(z), g, s, generator)

    def signature(self) -> dict:
        return {"architecture": "tiny", "input_size": list(self.input_size), "dropout": self.p}


# --- closed forms, numpy float64, independent of graspal's code --------------------------------

def np_inputs(c: Candidates) -> np.ndarray:
    idx = c.index.numpy()
    z = np.nan_to_num(c.z.numpy()[idx].astype(np.float64))
    return np.concatenate([z.mean(axis=(1, 2))[:, None], c.g.numpy()[idx], c.s.numpy()[idx]], axis=1)


def np_entropy(logits: np.ndarray) -> np.ndarray:
    a = logits - logits.max(axis=-1, keepdims=True)
    log_p = a - np.log(np.exp(a).sum(axis=-1, keepdims=True))
    return -(np.exp(log_p) * log_p).sum(axis=-1)


def np_softmax(logits: np.ndarray) -> np.ndarray:
    e = np.exp(logits - logits.max(axis=-1, keepdims=True))
    return e / e.sum(axis=-1, keepdims=True)


def weights(net: TinyNetwork) -> tuple[np.ndarray, np.ndarray]:
    return net.linear.weight.detach().numpy().astype(np.float64), net.linear.bias.detach().numpy().astype(np.float64)


def np_lookahead(W: np.ndarray, b: np.ndarray, u: np.ndarray, label: int, rule: UpdateRule) -> tuple:
    """rule.steps steps of torch's Adam / RMSprop (default hyper-parameters) on one sample's cross-entropy."""
    W, b = W.copy(), b.copy()
    state = [np.zeros_like(W), np.zeros_like(b), np.zeros_like(W), np.zeros_like(b)]  # m_W, m_b, v_W, v_b
    for t in range(1, rule.steps + 1):
        delta = np_softmax(W @ u + b) - np.eye(2)[label]
        grads = (np.outer(delta, u), delta)
        params = [W, b]
        for k, grad in enumerate(grads):
            if rule.optimizer == "adam":
                state[k] = 0.9 * state[k] + 0.1 * grad
                state[k + 2] = 0.999 * state[k + 2] + 0.001 * grad**2
                m_hat, v_hat = state[k] / (1 - 0.9**t), state[k + 2] / (1 - 0.999**t)
                params[k] -= rule.lr * m_hat / (np.sqrt(v_hat) + 1e-8)
            else:  # torch RMSprop: alpha 0.99, eps 1e-8
                state[k + 2] = 0.99 * state[k + 2] + 0.01 * grad**2
                params[k] -= rule.lr * grad / (np.sqrt(state[k + 2]) + 1e-8)
    return W, b


def np_expected_error(net: TinyNetwork, context: QueryContext) -> np.ndarray:
    """−max_γ P(γ|θ,x) Ĥ_θ|(x,γ), 000 eqs. (5)–(6), by hand."""
    W, b = weights(net)
    u, u_e = np_inputs(context.candidates), np_inputs(context.evaluation)
    p = np_softmax(u @ W.T + b)
    out = []
    for i in range(len(u)):
        future = []
        for label in (0, 1):
            W2, b2 = np_lookahead(W, b, u[i], label, context.update)
            future.append(np_entropy(u_e @ W2.T + b2).mean())
        out.append(-max(p[i, 0] * future[0], p[i, 1] * future[1]))
    return np.array(out)


# --- fixtures ---------------------------------------------------------------------------------

def make_candidates(n: int, seed: int, zero_row: int | None = None) -> Candidates:
    """n candidates of a pool of n + 3 (the last 3 rows unused); ``zero_row``: x = 0, so logits = b."""
    rng = np.random.default_rng(seed)
    z = rng.uniform(0.2, 1.5, (n + 3, 4, 5)).astype(np.float32)
    z[0, 1, 2] = np.nan
    g = rng.normal(0, 0.5, (n + 3, 7)).astype(np.float32)
    s = rng.normal(0, 0.5, (n + 3, 1)).astype(np.float32)
    index = rng.permutation(n + 3)[:n]
    if zero_row is not None:
        row = index[zero_row]
        z[row], g[row], s[row] = 0.0, 0.0, 0.0
    return Candidates(torch.from_numpy(z), torch.from_numpy(g), torch.from_numpy(s), torch.from_numpy(index))


def make_context(n: int = 7, seed: int = 0, zero_row: int | None = None, rule: UpdateRule | None = None,
                 batch_size: int = 3) -> QueryContext:
    return QueryContext(
        candidates=make_candidates(n, seed, zero_row),
        evaluation=make_candidates(5, seed + 100),
        update=rule or UpdateRule("adam", 0.1, 1),
        batch_size=batch_size,
        generator=torch.Generator().manual_seed(seed),
    )


def unbiased(net: TinyNetwork) -> TinyNetwork:
    with torch.no_grad():
        net.linear.bias.zero_()
    return net


def record_inputs(net: TinyNetwork) -> list[np.ndarray]:
    """The inputs u of every forward of ``net``'s linear layer, in order."""
    seen: list[np.ndarray] = []
    net.linear.register_forward_pre_hook(lambda module, args: seen.append(args[0].detach().numpy().copy()))
    return seen


REF = "reference"  # these tests check the literal oracles; tests/test_fast_motivators.py checks "fast" against them
ALL = {
    "random": lambda: Random(Random.Config(implementation=REF)),
    "me": lambda: MaxEntropy(MaxEntropy.Config(implementation=REF)),
    "medo": lambda: MCDropout(MCDropout.Config(passes=5, implementation=REF)),
    "mein": lambda: InputNoise(InputNoise.Config(samples=5, implementation=REF)),
    "ee": lambda: ExpectedError(ExpectedError.Config(implementation=REF)),
    "hybrid": lambda: Hybrid(Hybrid.Config(implementation=REF)),
}


# --- tests ------------------------------------------------------------------------------------

def test_entropy_is_the_closed_form_and_finite_at_extremes() -> None:
    logits = np.array([[0.0, 0.0], [2.0, -1.0], [300.0, -300.0], [-1e4, 5.0]])
    got = entropy(torch.tensor(logits, dtype=torch.float32)).numpy()
    assert np.allclose(got, np_entropy(logits), atol=1e-6)
    assert got[0] == pytest.approx(math.log(2), abs=1e-7) and np.isfinite(got).all() and got[2] == 0.0


def test_max_entropy_scores_choice_and_batches() -> None:
    net = unbiased(TinyNetwork(seed=1))
    context = make_context(n=7, zero_row=4, batch_size=3)
    seen = record_inputs(net)
    scores = MaxEntropy(MaxEntropy.Config(implementation=REF)).scores(net, context).numpy()
    W, b = weights(net)
    expected = np_entropy(np_inputs(context.candidates) @ W.T + b)
    assert np.allclose(scores, expected, atol=1e-6)
    assert int(np.argmax(scores)) == 4 and scores[4] == pytest.approx(math.log(2), abs=1e-6)
    assert [len(u) for u in seen] == [3, 3, 1]  # B = 3: M_F = ⌈7/3⌉ forwards


def test_random_is_uniform_over_all_of_u() -> None:
    n, draws = 10, 10_000
    motivator = Random(Random.Config())
    assert motivator.subset is False
    net, context = TinyNetwork(), make_context(n=n)
    counts = np.zeros(n)
    picks = []
    for _ in range(draws):
        scores = motivator.scores(net, context)
        assert scores.shape == (n,) and float(scores.sum()) == 1.0
        picks.append(int(torch.argmax(scores)))
    counts = np.bincount(picks, minlength=n)
    chi2 = float(((counts - draws / n) ** 2 / (draws / n)).sum())
    assert chi2 < 27.88  # χ²(9) at p = 0.001
    again = make_context(n=n)  # same generator seed: the same draws
    assert [int(torch.argmax(motivator.scores(net, again))) for _ in range(50)] == picks[:50]


def test_mc_dropout_is_the_expected_entropy_over_masks() -> None:
    p, passes = 0.3, 2000
    net = unbiased(TinyNetwork(dropout=p, seed=2))
    context = make_context(n=6, zero_row=2, batch_size=4)
    scores = MCDropout(MCDropout.Config(passes=passes)).scores(net, context).numpy()
    W, b = weights(net)
    u = np_inputs(context.candidates)
    masks = np.array(list(itertools.product((0.0, 1.0), repeat=INPUTS)))  # all 512 masks of u
    prob = np.prod(np.where(masks == 1.0, 1 - p, p), axis=1)
    h = np.stack([np_entropy((u * m / (1 - p)) @ W.T + b) for m in masks])  # (512, n)
    mean = prob @ h
    se = np.sqrt((prob @ (h - mean) ** 2) / passes)
    assert np.all(np.abs(scores - mean) <= 5 * se + 1e-4), (scores, mean, se)  # + float32 sums
    assert int(np.argmax(scores)) == 2 and scores[2] == pytest.approx(math.log(2), abs=1e-4)


def test_mc_dropout_refuses_a_network_without_dropout() -> None:
    motivator = MCDropout(MCDropout.Config())
    with pytest.raises(ConfigError, match="has_dropout"):
        motivator.check(TinyNetwork())
    with pytest.raises(ConfigError, match="has_dropout"):
        motivator.scores(TinyNetwork(), make_context())


def test_input_noise_is_one_sided_within_r_and_scores_match() -> None:
    radius = [0.03, 0.01, 0.05, 0.03, 0.02, 0.03, 0.0]  # F_ref kept exact here
    samples, n = 40, 5
    net = TinyNetwork(seed=3)
    context = make_context(n=n, batch_size=2)
    seen = record_inputs(net)
    scores = InputNoise(InputNoise.Config(samples=samples, radius=radius, implementation=REF)).scores(net, context).numpy()
    batches_per_pass = math.ceil(n / 2)
    assert len(seen) == samples * batches_per_pass
    u = np.concatenate(seen).reshape(samples, n, INPUTS)  # pass, candidate, input
    clean = np_inputs(context.candidates)
    eps = u[:, :, 1:8] - clean[None, :, 1:8]
    r = np.array(radius)
    assert np.all(eps >= -1e-7) and np.all(eps <= r + 1e-6)  # ε ~ Uniform(0, r_i): one-sided
    assert np.all(eps[:, :, 6] == 0.0)  # r = 0: exact
    assert np.allclose(eps[:, :, :6].mean(axis=(0, 1)), r[:6] / 2, atol=r[:6] / 6)
    assert np.allclose(u[:, :, [0, 8]], clean[None][:, :, [0, 8]])  # z and s untouched
    assert len({e.tobytes() for e in eps.reshape(samples * n, 7)}) == samples * n  # fresh ε per pass, per x
    W, b = weights(net)
    expected = np_entropy(u.astype(np.float64) @ W.T + b).mean(axis=0)
    assert np.allclose(scores, expected, atol=1e-6)
    assert int(np.argmax(scores)) == int(np.argmax(expected))


def test_input_noise_defaults_perturb_every_element_of_g() -> None:
    config = InputNoise.Config()
    assert config.samples == 30 and config.radius == [0.03] * 7


@pytest.mark.parametrize("rule", [UpdateRule("adam", 0.1, 1), UpdateRule("adam", 0.05, 2),
                                  UpdateRule("rmsprop", 0.01, 1)], ids=str)
def test_expected_error_is_the_closed_form(rule: UpdateRule) -> None:
    net = TinyNetwork(seed=4)
    context = make_context(n=6, rule=rule)
    scores = ExpectedError(ExpectedError.Config()).scores(net, context).numpy()
    expected = np_expected_error(net, context)
    assert np.allclose(scores, expected, atol=2e-6), (scores, expected)
    top2 = np.sort(expected)[-2:]
    assert top2[1] - top2[0] > 1e-4 and int(np.argmax(scores)) == int(np.argmax(expected))


def test_hybrid_is_current_entropy_minus_expected_future_entropy() -> None:
    net = TinyNetwork(seed=5)
    context = make_context(n=6, rule=UpdateRule("adam", 0.1, 1))
    scores = Hybrid(Hybrid.Config()).scores(net, context).numpy()
    W, b = weights(net)
    expected = np_entropy(np_inputs(context.candidates) @ W.T + b) + np_expected_error(net, context)
    assert np.allclose(scores, expected, atol=2e-6)
    assert int(np.argmax(scores)) == int(np.argmax(expected))


@pytest.mark.parametrize("training", [True, False], ids=["train-mode", "eval-mode"])
@pytest.mark.parametrize("name", list(ALL))
def test_motivators_leave_the_network_and_global_rng_untouched(name: str, training: bool) -> None:
    net = TinyNetwork(dropout=0.2, seed=6)
    net.train(training)
    net.linear.weight.requires_grad_(True)
    before = {k: v.clone() for k, v in net.state_dict().items()}
    rng_before = torch.get_rng_state()
    scores = ALL[name]().scores(net, make_context(n=5))
    assert scores.shape == (5,) and torch.isfinite(scores).all()
    assert all(torch.equal(before[k], v) for k, v in net.state_dict().items())
    assert [m.training for m in net.modules()] == [training] * len(list(net.modules()))
    assert all(p.grad is None for p in net.parameters())
    assert torch.equal(torch.get_rng_state(), rng_before)


@pytest.mark.parametrize("name", ["random", "medo", "mein", "ee"])
def test_scores_depend_only_on_the_context_generator(name: str) -> None:
    net = TinyNetwork(dropout=0.3, seed=7)
    first = ALL[name]().scores(net, make_context(n=8, seed=3))
    torch.manual_seed(12345)  # the global RNG plays no part
    again = ALL[name]().scores(net, make_context(n=8, seed=3))
    assert torch.equal(first, again)
    context = make_context(n=8, seed=3)
    context.generator.manual_seed(99)
    assert not torch.equal(first, ALL[name]().scores(net, context))


@pytest.mark.parametrize("node, key", [
    ({"_target_": "graspal.motivators.entropy.MCDropout", "passes": 0}, "motivator.passes"),
    ({"_target_": "graspal.motivators.entropy.InputNoise", "samples": -1}, "motivator.samples"),
    ({"_target_": "graspal.motivators.entropy.InputNoise", "radius": [0.03] * 6}, "motivator.radius"),
    ({"_target_": "graspal.motivators.entropy.InputNoise", "radius": [-0.01] * 7}, "motivator.radius"),
    ({"_target_": "graspal.motivators.expected_error.Hybrid", "implementation": "quick"},
     "motivator.implementation"),
    ({"_target_": "graspal.motivators.random.Random", "passes": 3}, "motivator.passes"),
])
def test_bad_options_name_their_key(node: dict, key: str) -> None:
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        schema.build(node, "motivator")


def test_plugins_build_from_their_nodes_with_the_papers_defaults() -> None:
    medo = schema.build({"_target_": "graspal.motivators.entropy.MCDropout"}, "motivator")
    assert isinstance(medo, MCDropout) and medo.config.passes == 30 and medo.subset
    for target in ("random.Random", "entropy.MaxEntropy", "entropy.InputNoise", "expected_error.ExpectedError",
                   "expected_error.Hybrid"):
        assert schema.build({"_target_": f"graspal.motivators.{target}"}, "motivator").config.implementation \
            == "fast"
