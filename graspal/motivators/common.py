"""What every motivator shares: entropy, batched forwards, the choice of scorer, the dropout check.

Forwards go B = ``batch_size`` candidates at a time (000 §III-B: M_F = ⌈|U_s| / B⌉ batches).
Eval-mode forwards call ``network(z, g, s)``; training-mode ones (dropout active) pass
``generator=`` so dropout masks come from the caller's generator, never the global RNG.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Callable, ClassVar, Mapping

import torch

from graspal.core.errors import require
from graspal.core.pool import Candidates
from graspal.motivators.base import QueryContext
from graspal.motivators.config import ImplementedConfig
from graspal.networks.base import GraspNetwork, kept_mode

Scorer = Callable[..., torch.Tensor]  # (network, context, **options) -> (len(candidates),) scores


def picked(n: int, i: int, device: torch.device | str, dtype: torch.dtype = torch.float32) -> torch.Tensor:
    """Scores of a motivator that picks x* itself (R, 000 eq. 8; ALBL's draw): 1 at candidate ``i``, 0 elsewhere."""
    scores = torch.zeros(n, dtype=dtype, device=device)
    scores[i] = 1
    return scores


def entropy(logits: torch.Tensor) -> torch.Tensor:
    """H[Γ|x] = −Σ_γ P(γ|x) log P(γ|x) in nats, per row of (n, |Γ|) logits (000 eq. 2)."""
    log_p = torch.log_softmax(logits, dim=-1)
    return -(log_p.exp() * log_p).sum(dim=-1)


def forward(
    network: GraspNetwork,
    candidates: Candidates,
    batch_size: int,
    *,
    noise: torch.Tensor | None = None,
    generator: torch.Generator | None = None,
) -> torch.Tensor:
    """Logits (n, 2) of every candidate, B at a time, in the network's current mode, without grad.

    ``noise`` (n, 7) is added to the goals g (000 eq. 4); ``generator`` draws the dropout masks of a
    network in training mode (000 eq. 3).
    """
    parts = []
    with torch.no_grad():
        for rows, z, g, s in candidates.batches(batch_size):
            if noise is not None:
                g = g + noise[rows]
            parts.append(network(z, g, s) if generator is None else network(z, g, s, generator=generator))
    return torch.cat(parts) if parts else torch.empty(0, 2, device=candidates.index.device)


def predict(network: GraspNetwork, candidates: Candidates, batch_size: int,
            noise: torch.Tensor | None = None) -> torch.Tensor:
    """Logits of P_θ(γ|x) with θ the current weights: eval mode (no dropout), mode restored after."""
    with kept_mode(network):
        network.eval()
        return forward(network, candidates, batch_size, noise=noise)


def require_dropout(network: GraspNetwork) -> None:
    """MEDO (000 eq. 3) averages over dropout masks: refuse a network without a dropout layer."""
    require(
        bool(network.has_dropout),
        "network.has_dropout",
        network.has_dropout,
        "True: MEDO (motivator=medo, 000 eq. 3) averages entropy over dropout masks; give the network "
        "a dropout layer (e.g. network.dropout > 0) or choose another motivator",
    )


class Implemented:
    """A motivator whose ``Config.implementation`` picks one of its ``scorers`` (one per ``Config.implementations``).

    "reference" is the literal oracle of :mod:`graspal.motivators.reference`; a faster scorer with
    the same signature is added to the table under its own name. The scorer is called with every
    other Config field as a keyword argument.
    """

    subset: ClassVar[bool]
    scorers: ClassVar[Mapping[str, Scorer]]  # scorer name (each of Config.implementations) -> scorer

    def __init__(self, config: ImplementedConfig) -> None:
        self.config = config
        self._scorer = self.scorers[config.implementation]
        self._options: dict[str, Any] = {
            f.name: getattr(config, f.name) for f in dataclasses.fields(config) if f.name != "implementation"
        }

    def scores(self, network: GraspNetwork, context: QueryContext) -> torch.Tensor:
        """(len(context.candidates),) scores; x* = argmax. Leaves the network's weights and mode unchanged."""
        return self._scorer(network, context, **self._options)
