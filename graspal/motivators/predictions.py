"""Heuristics on predicted probabilities P (n, K, T): K class probabilities of each of n candidates from
T forward passes (dropout masks θ̂_t, noise draws ε_t; T = 1: one deterministic pass), as baal's take them.

Higher scores are more informative, x* = argmax. The motivators of current uncertainty of Takahashi et
al. 2018 and the usual pool-based heuristics, each a function of P alone:

- ``me``: H[P̄], P̄ = (1/T) Σ_t P_t, the entropy of eq. (2) (of the mean prediction when T > 1);
- ``medo``, ``mein``: (1/T) Σ_t H[P_t], eqs. (3) and (4), over dropout masks or noise draws;
- ``random``: one uniform draw i* scored 1, the rest 0 (eq. 8);
- ``bald``: H[P̄] − (1/T) Σ_t H[P_t], the mutual information of the label and the weights (Houlsby et
  al. 2011; Gal et al. 2017);
- ``margin``: 1 − (P̄_(1) − P̄_(2)), one minus the gap of the two likeliest classes (Scheffer et al. 2001);
- ``least_confidence``: 1 − max_γ P̄_γ (Lewis & Gale 1994);
- ``variation_ratio``: 1 − f/T, f the passes voting for the modal class (Freeman 1965; Gal et al. 2017).

On a network, :class:`OnProbabilities` computes P itself: T = ``passes`` forwards, in eval mode for
T = 1, else in training mode with dropout masks drawn from the query's generator (as MEDO's, eq. 3).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, ClassVar

import torch

from graspal.core.errors import require
from graspal.motivators.base import QueryContext
from graspal.motivators.common import forward, picked, predict
from graspal.motivators.config import MAX_DRAWS
from graspal.networks.base import GraspNetwork, kept_mode

Scorer = Callable[[torch.Tensor, torch.Generator], torch.Tensor]  # (P (n, K, T), generator) -> (n,) scores


def entropy(p: torch.Tensor) -> torch.Tensor:
    """H = −Σ_γ p_γ log p_γ in nats over the class axis 1 (0 log 0 = 0)."""
    return -torch.special.xlogy(p, p).sum(dim=1)


def max_entropy(p: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
    """ME, Takahashi et al. 2018 eq. (2): H[P̄]."""
    return entropy(p.mean(dim=2))


def mean_entropy(p: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
    """MEDO and MEIN, Takahashi et al. 2018 eqs. (3)–(4): (1/T) Σ_t H[P_t]."""
    return entropy(p).mean(dim=1)


def bald(p: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
    """BALD (Houlsby et al. 2011): I[γ; θ | x] = H[P̄] − (1/T) Σ_t H[P_t]."""
    return max_entropy(p, generator) - mean_entropy(p, generator)


def margin(p: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
    """Margin (Scheffer et al. 2001): 1 − (P̄_(1) − P̄_(2)); the smallest margin scores highest."""
    top = p.mean(dim=2).topk(2, dim=1).values
    return 1 - (top[:, 0] - top[:, 1])


def least_confidence(p: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
    """Least confidence (Lewis & Gale 1994): 1 − max_γ P̄_γ."""
    return 1 - p.mean(dim=2).amax(dim=1)


def variation_ratio(p: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
    """Variation ratio (Freeman 1965): 1 − f/T, f the passes whose argmax is the modal class."""
    votes = torch.nn.functional.one_hot(p.argmax(dim=1), p.shape[1]).sum(dim=1)  # (n, K) passes per class
    return 1 - votes.amax(dim=1).to(p.dtype) / p.shape[2]


def uniform(p: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
    """R, Takahashi et al. 2018 eq. (8): i* ~ Uniform(1, n) scored 1, every other candidate 0."""
    return picked(len(p), int(torch.randint(len(p), (1,), generator=generator, device=generator.device)), p.device,
                  p.dtype)


@dataclass(frozen=True)
class Heuristic:
    """A score of P and the fewest passes T that tell candidates apart (2: disagreement among passes)."""

    score: Scorer
    draws: int = 1


HEURISTICS: dict[str, Heuristic] = {
    "me": Heuristic(max_entropy),
    "medo": Heuristic(mean_entropy),
    "mein": Heuristic(mean_entropy),
    "random": Heuristic(uniform),
    "bald": Heuristic(bald, draws=2),
    "margin": Heuristic(margin),
    "least_confidence": Heuristic(least_confidence),
    "variation_ratio": Heuristic(variation_ratio, draws=2),
}
HEURISTICS["variance_ratio"] = HEURISTICS["variation_ratio"]  # the name it often goes by


def probabilities(network: GraspNetwork, context: QueryContext, passes: int) -> torch.Tensor:
    """P (n, K, T = passes) of the candidates: one eval-mode pass, or ``passes`` with dropout masks."""
    if passes == 1:
        return torch.softmax(predict(network, context.candidates, context.batch_size), dim=1)[..., None]
    with kept_mode(network):
        network.train()
        return torch.stack([torch.softmax(forward(network, context.candidates, context.batch_size,
                                                  generator=context.generator), dim=1) for _ in range(passes)], dim=2)


@dataclass
class PassesConfig:
    """T: forward passes per candidate (1: eval mode; more: dropout masks, as MEDO's N)."""

    passes: int = 1

    def __post_init__(self) -> None:
        require(0 < self.passes <= MAX_DRAWS, "passes", self.passes, f"a number of forward passes T in 1..{MAX_DRAWS}")


@dataclass
class DropoutPassesConfig(PassesConfig):
    """T dropout passes per candidate (Takahashi et al. 2018 §IV-D's N = 30)."""

    passes: int = 30


class OnProbabilities:
    """A heuristic of :data:`HEURISTICS` on a network's P, computed with ``Config.passes`` forwards."""

    subset = True
    heuristic: ClassVar[str]
    Config: ClassVar[type[PassesConfig]] = PassesConfig

    def __init__(self, config: PassesConfig | None = None) -> None:
        self.config = config or self.Config()
        draws = HEURISTICS[self.heuristic].draws
        require(self.config.passes >= draws, "passes", self.config.passes,
                f"at least {draws} passes: {self.heuristic} compares the predictions of several dropout masks")

    @property
    def needs_dropout(self) -> bool:
        """Whether its passes differ only by dropout masks (T > 1)."""
        return self.config.passes > 1

    def scores(self, network: GraspNetwork, context: QueryContext) -> torch.Tensor:
        """(len(context.candidates),) scores; leaves the network's weights and mode unchanged."""
        return HEURISTICS[self.heuristic].score(probabilities(network, context, self.config.passes), context.generator)


class BALD(OnProbabilities):
    """BALD (Houlsby et al. 2011) over T = 30 dropout masks (Gal et al. 2017)."""

    heuristic = "bald"
    Config = DropoutPassesConfig


class VariationRatio(OnProbabilities):
    """Variation ratio (Freeman 1965) over T = 30 dropout masks (Gal et al. 2017)."""

    heuristic = "variation_ratio"
    Config = DropoutPassesConfig


class Margin(OnProbabilities):
    """Margin (Scheffer et al. 2001) of one eval-mode pass (or the mean of T dropout passes)."""

    heuristic = "margin"


class LeastConfidence(OnProbabilities):
    """Least confidence (Lewis & Gale 1994) of one eval-mode pass (or the mean of T dropout passes)."""

    heuristic = "least_confidence"


ON_NETWORKS: dict[str, type[OnProbabilities]] = {
    "bald": BALD, "margin": Margin, "least_confidence": LeastConfidence,
    "variation_ratio": VariationRatio, "variance_ratio": VariationRatio,
}  # the heuristics graspal's motivator config group does not hold (it has ME, MEDO, MEIN, R)

