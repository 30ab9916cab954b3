"""EXP3 over K arms with an exploration floor (Auer et al. 2002, Alg. Exp3; Hsu & Lin 2015, Alg. 1).

Hsu & Lin's ALBL runs EXP4.P, whose experts advise a distribution over samples; here each arm is a
motivator and only the drawn arm runs, so the bandit is over arms, as google's active-learning
library does with EXP3. In the form Hsu & Lin write EXP4.P's query vector, with a floor p_min on
every arm's probability (EXP3's γ = K·p_min):

    p_k = (1 − K·p_min) · w_k / Σ_j w_j + p_min                                       (mixture)
    r̂_k = r / p_k for the drawn arm k, 0 for the others                (importance-weighted reward)
    w_k ← w_k · exp(η · r̂_k)                                                           (update)

EXP3 takes η = γ/K = p_min for rewards in [0, 1]; ALBL's rewards (graspal.motivators.albl) are
accuracy changes, mostly |r| < 0.1, so η is an option of its own. Weights are kept as log w, so
rewards of either sign and any size neither overflow nor underflow.
"""

from __future__ import annotations

import math
from typing import Any

import torch


class Exp3:
    """The bandit's weights over ``arms`` arms, its draws and its updates."""

    def __init__(self, arms: int, p_min: float, learning_rate: float) -> None:
        self.p_min = p_min
        self.learning_rate = learning_rate
        self.log_weights = [0.0] * arms  # log w_k; w_k = 1 at the start: p uniform

    def probabilities(self) -> torch.Tensor:
        """(K,) float64 p_k = (1 − K·p_min)·w_k/Σw + p_min: sums to 1, each ≥ p_min."""
        k = len(self.log_weights)
        share = torch.softmax(torch.tensor(self.log_weights, dtype=torch.float64), dim=0)
        return (1.0 - k * self.p_min) * share + self.p_min

    def draw(self, generator: torch.Generator) -> tuple[int, float]:
        """(k, p_k): an arm drawn from p with one uniform number of ``generator``."""
        p = self.probabilities()
        u = torch.rand(1, generator=generator, dtype=torch.float64, device=generator.device).cpu()
        k = min(int(torch.searchsorted(torch.cumsum(p, dim=0), u, right=True)), len(p) - 1)
        return k, float(p[k])

    def update(self, arm: int, reward: float, p: float) -> None:
        """w_k ← w_k · exp(η · r/p_k) for the arm drawn with probability p_k = ``p``; other arms unchanged."""
        if not math.isfinite(reward):
            raise ValueError(f"bandit reward {reward!r}: expected a finite number")
        self.log_weights[arm] += self.learning_rate * reward / p

    def state_dict(self) -> dict[str, Any]:
        return {"log_weights": list(self.log_weights)}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.log_weights = [float(w) for w in state["log_weights"]]
