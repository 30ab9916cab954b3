"""EXP4.P's query distribution over ALBL's arms and its exponential weights (Hsu & Lin 2015, Alg. 1).

EXP4.P (Beygelzimer et al. 2011) takes the advice of N experts, here ALBL's arms: each arm j advises a
distribution ξ_j over the candidates U_s, one-hot at its x*_j (an argmax motivator) or uniform (Random).
With π = softmax(η·Ĝ) over the arms' estimated cumulative rewards Ĝ,

    p_j    = (1 − p_min)·π_j + p_min/N                                          (2: the arms' floor)
    q(x)   = (1 − p_min)·Σ_j p_j·ξ_j(x) + p_min/|U_s|              (1: EXP4.P's query distribution)

so every candidate is queried with probability at least p_min/|U_s| and every arm draws at least
(1 − p_min)·p_min/N of the queries. x ~ q is drawn through its mixture: with probability p_min the floor,
a uniform candidate; else arm j with probability p_j, and x = x*_j. A reward r̂_j per arm (albl.py,
eq. 5) updates

    Ĝ_j ← Ĝ_j + r̂_j,     V ← V + Σ_j p_j·r̂_j²,     η = ½·√(ln N / V)                  (7)

EXP4.P's step is ½·√(ln N/(K·T)) for rewards in [0, 1], K·T bounding V's expectation over T rounds of
K actions; ALBL's rewards are accuracy gains less the time's cost, of no fixed range, so the measured V
stands for the bound (the second-order rate of Cesa-Bianchi, Mansour & Stoltz 2007): an episode leaves
the uniform mix only as fast as its rewards stand out of their noise. EXP4.P's confidence bonus
(v̂_j·√(ln(N/δ)/(KT)), v̂_j = 1/q(x*_j)) is left out: it is scaled for rewards in [0, 1], and beside
accuracy gains of 0.001–0.01 a query it would hold every arm near uniform. EXP4.P's floor, √(ln N/(K·T))
per candidate, is a uniform share √(K ln N/T): 0.57 at 000's |U_s| = 200 and T = 990, above 1 at the
quick preset's 100 and 50; ``p_min`` is an option instead.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import torch


class Exp4:
    """EXP4.P's weights over ``arms`` arms with the floor ``p_min``: draws, q(x) and updates (eqs. 1, 2, 7)."""

    def __init__(self, arms: int, p_min: float) -> None:
        self.p_min = p_min
        self.gains = [0.0] * arms  # Ĝ_j
        self.variance = 0.0  # V

    def probabilities(self) -> list[float]:
        """p_j of eq. (2): sums to 1, each ≥ p_min/N; uniform while V = 0."""
        n = len(self.gains)
        eta = 0.5 * math.sqrt(math.log(n) / self.variance) if self.variance > 0 else 0.0
        share = torch.softmax(eta * torch.tensor(self.gains, dtype=torch.float64), dim=0)
        return ((1.0 - self.p_min) * share + self.p_min / n).tolist()

    def draw(self, generator: torch.Generator) -> int:
        """The component of q that picks x: arm j < N with probability (1 − p_min)·p_j, the floor (N) with p_min."""
        mix = torch.tensor([(1.0 - self.p_min) * p for p in self.probabilities()] + [self.p_min], dtype=torch.float64)
        u = torch.rand(1, generator=generator, dtype=torch.float64, device=generator.device).cpu()
        return min(int(torch.searchsorted(torch.cumsum(mix, dim=0), u, right=True)), len(mix) - 1)

    def choose(self, k: int, picks: Sequence[int | None], uniform: Sequence[bool], candidates: int,
               generator: torch.Generator) -> tuple[int, list[float]]:
        """(x, ξ_j(x) for every arm j): the drawn arm's pick, or for the floor (k = N) a uniform candidate.

        ``picks[j]`` is arm j's x*_j, None where arm j did not run (its ξ_j(x) then counts as 0);
        ``uniform[j]`` marks an arm whose advice is uniform over U_s (ξ_j = 1/|U_s|).
        """
        if k < len(picks):
            x = int(picks[k])  # the drawn arm always runs
        else:
            x = int(torch.randint(candidates, (1,), generator=generator, device=generator.device))
        return x, [1.0 / candidates if u else float(pick == x) for pick, u in zip(picks, uniform)]

    def queried(self, hits: Sequence[float], candidates: int) -> float:
        """q(x) of eq. (1) from ``hits`` = ξ_j(x) of every arm."""
        mixed = sum(p * h for p, h in zip(self.probabilities(), hits))
        return (1.0 - self.p_min) * mixed + self.p_min / candidates

    def update(self, rewards: Sequence[float], p: Sequence[float]) -> None:
        """Eq. (7) with every arm's r̂_j and the p_j it was drawn with."""
        if not all(math.isfinite(r) for r in rewards):
            raise ValueError(f"bandit rewards {list(rewards)!r}: expected finite numbers")
        self.gains = [g + r for g, r in zip(self.gains, rewards)]
        self.variance += sum(pj * r * r for pj, r in zip(p, rewards))

    def state_dict(self) -> dict[str, Any]:
        return {"gains": list(self.gains), "variance": self.variance}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.gains = [float(g) for g in state["gains"]]
        self.variance = float(state["variance"])
