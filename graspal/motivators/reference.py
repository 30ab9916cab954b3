"""Literal reference scorers of 000's motivators, eqs. (2)–(8): the oracle for faster versions.

Written straight from the equations: a loop per pass, one forward per batch of B, a deep copy
of the network per look-ahead. A faster scorer must give the same scores on the same network
and context, drawing from ``context.generator`` in the same order:

- eq. (3): pass n = 1..N, batch by batch, each forward drawing its dropout masks;
- eq. (4): pass n = 1..N_ε, one (|U_s|, 7) draw of ε_n for all candidates, then the forwards;
- eqs. (5)–(7): candidate by candidate, γ = 0 then 1, each look-ahead step drawing its masks.

``lookahead`` (EE, Hybrid) picks which layers the look-ahead steps update (config.LOOKAHEADS):
"full", every layer, is 000's; "head" keeps the trunk fixed, the oracle of the fast "head" option.

Every scorer returns (len(context.candidates),) float scores on the candidates' device and leaves
the network's weights and train/eval mode as it found them.
"""

from __future__ import annotations

import copy

import torch

from graspal.core.trial import GOAL_SIZE
from graspal.motivators.base import QueryContext
from graspal.motivators.common import entropy, forward, picked, predict, require_dropout
from graspal.networks.base import GraspNetwork, kept_mode
from graspal.training.step import optimizer, train_step


def uniform(network: GraspNetwork, context: QueryContext) -> torch.Tensor:
    """R, eq. (8): i* ~ Uniform(1, |U|); score 1 at i*, 0 elsewhere (the network is not consulted)."""
    n = len(context.candidates)
    i = int(torch.randint(n, (1,), generator=context.generator, device=context.generator.device))
    return picked(n, i, context.candidates.index.device)


def max_entropy(network: GraspNetwork, context: QueryContext) -> torch.Tensor:
    """ME, eq. (2): H_θ[Γ|x] for x ∈ U_s."""
    return entropy(predict(network, context.candidates, context.batch_size))


def mc_dropout(network: GraspNetwork, context: QueryContext, passes: int) -> torch.Tensor:
    """MEDO, eq. (3): (1/N) Σ_n H_θ̂n[Γ|x], θ̂_n a dropout mask per forward pass (training mode)."""
    require_dropout(network)
    total = torch.zeros(len(context.candidates), device=context.candidates.index.device)
    with kept_mode(network):
        network.train()
        for _ in range(passes):
            total += entropy(forward(network, context.candidates, context.batch_size, generator=context.generator))
    return total / passes


def input_noise(network: GraspNetwork, context: QueryContext, samples: int, radius: list[float]) -> torch.Tensor:
    """MEIN, eq. (4): (1/N_ε) Σ_n H_θ[Γ|(z, g + ε_n, s)], each element ε_{i,n} ~ Uniform(0, r_i)."""
    candidates = context.candidates
    device = candidates.index.device
    r = torch.tensor(radius, dtype=candidates.g.dtype, device=context.generator.device)
    total = torch.zeros(len(candidates), device=device)
    for _ in range(samples):
        eps = torch.rand(len(candidates), GOAL_SIZE, generator=context.generator, device=r.device) * r
        total += entropy(predict(network, candidates, context.batch_size, noise=eps.to(candidates.g.device)))
    return total / samples


def future_entropy(
    network: GraspNetwork,
    x: tuple[torch.Tensor, torch.Tensor, torch.Tensor],
    label: int,
    context: QueryContext,
    lookahead: str = "full",
) -> torch.Tensor:
    """Ĥ_θ|(x,γ) of eq. (6): mean H over U_e after M_G steps on (x, γ) alone, from a copy of θ."""
    updated = copy.deepcopy(network)
    rule = context.update
    opt = optimizer(rule.optimizer, rule.lr, updated.parameters())
    y = torch.tensor([label], device=x[0].device)
    for _ in range(rule.steps):
        train_step(updated, opt, x, y, context.generator, head_only=lookahead == "head")
    return entropy(predict(updated, context.evaluation, context.batch_size)).mean()


def expected_error(network: GraspNetwork, context: QueryContext, lookahead: str = "full") -> torch.Tensor:
    """EE, eq. (5): −max_γ P(γ|θ, x) · Ĥ_θ|(x,γ) for x ∈ U_s."""
    candidates = context.candidates
    device = candidates.index.device
    p = torch.softmax(predict(network, candidates, context.batch_size), dim=-1)
    future = torch.empty(len(candidates), 2, device=device)
    for i in range(len(candidates)):
        x = candidates.batch(torch.tensor([i], device=device))
        for label in (0, 1):
            future[i, label] = future_entropy(network, x, label, context, lookahead)
    return -(p * future).max(dim=-1).values


def hybrid(network: GraspNetwork, context: QueryContext, lookahead: str = "full") -> torch.Tensor:
    """H, eq. (7): H_θ[Γ|x] − max_γ P(γ|θ, x) · Ĥ_θ|(x,γ) for x ∈ U_s."""
    return max_entropy(network, context) + expected_error(network, context, lookahead)
