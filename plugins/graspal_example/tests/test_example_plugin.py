"""The example plugin's own tests: the least-margin scores by hand, the pooled MLP's shapes."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from graspal_example.margin import LeastMargin
from graspal_example.pooled_mlp import PooledMLP

from graspal.app.schema import build
from graspal.core.errors import ConfigError
from graspal.core.pool import Candidates
from graspal.motivators.base import QueryContext, UpdateRule


class Fixed(torch.nn.Module):
    """logits = (0, a·g_0): P(γ=1) = σ(a·g_0), so the margin is known in closed form."""

    has_dropout = False

    def forward(self, z, g, s, generator=None):
        return torch.stack([torch.zeros_like(g[:, 0]), 3.0 * g[:, 0]], dim=1)


def context(g0: list[float]) -> QueryContext:
    n = len(g0)
    g = torch.zeros(n, 7)
    g[:, 0] = torch.tensor(g0)
    cands = Candidates(torch.zeros(n, 4, 4), g, torch.zeros(n, 1), torch.arange(n))
    return QueryContext(cands, cands, UpdateRule("adam", 1e-4, 1), 2, torch.Generator().manual_seed(0))


def test_least_margin_scores_by_hand() -> None:
    g0 = [1.0, -0.2, 0.05, 2.0]
    motivator = build({"_target_": "graspal_example.margin.LeastMargin", "batch_size": 3}, "motivator")
    scores = motivator.scores(Fixed(), context(g0))
    p1 = 1 / (1 + np.exp(-3.0 * np.array(g0)))
    np.testing.assert_allclose(scores.numpy(), -np.abs(2 * p1 - 1), rtol=1e-6)
    assert int(scores.argmax()) == 2  # the candidate nearest P = 1/2


def test_least_margin_checks_its_options() -> None:
    with pytest.raises(ConfigError, match="motivator.batch_size=0: expected a positive integer"):
        build({"_target_": "graspal_example.margin.LeastMargin", "batch_size": 0}, "motivator")


def test_pooled_mlp_shapes_and_missing_depth() -> None:
    net = PooledMLP(PooledMLP.Config(input_height=24, input_width=32, pool=8, hidden=5))
    z = torch.rand(3, 24, 32)
    z[0, :4, :4] = float("nan")
    logits = net(z, torch.zeros(3, 7), torch.zeros(3, 1))
    assert logits.shape == (3, 2) and torch.isfinite(logits).all()
    assert net.trunk(z).shape == (3, 12)
    assert isinstance(LeastMargin.Config(), LeastMargin.Config)
