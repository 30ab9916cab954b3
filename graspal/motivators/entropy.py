"""Motivators of current uncertainty, 000 eqs. (2)–(4): ME, MEDO, MEIN."""

from __future__ import annotations

from dataclasses import dataclass, field

from graspal.errors import require
from graspal.motivators import fast, reference
from graspal.motivators.common import Implemented, ImplementedConfig, require_dropout
from graspal.networks.base import GraspNetwork
from graspal.trial import GOAL_SIZE


class MaxEntropy(Implemented):
    """ME, 000 eq. (2): x* = argmax_{x∈U_s} H_θ[Γ|x]."""

    subset = True

    @dataclass
    class Config(ImplementedConfig):
        implementations = {"fast": fast.max_entropy, "reference": reference.max_entropy}


class MCDropout(Implemented):
    """MEDO, 000 eq. (3): x* = argmax_{x∈U_s} (1/N) Σ_n H_θ̂n[Γ|x] over N dropout masks θ̂_n."""

    subset = True

    @dataclass
    class Config(ImplementedConfig):
        implementations = {"fast": fast.mc_dropout, "reference": reference.mc_dropout}
        passes: int = 30  # N: dropout forward passes per candidate (000 §IV-D: 30)

        def __post_init__(self) -> None:
            super().__post_init__()
            require(self.passes > 0, "passes", self.passes, "a positive number of dropout passes N")

    def check(self, network: GraspNetwork) -> None:
        """Refuse, before any work, a network without dropout."""
        require_dropout(network)


class InputNoise(Implemented):
    """MEIN, 000 eq. (4): x* = argmax_{x∈U_s} (1/N_ε) Σ_n H_θ[Γ|(z, g + ε_n, s)], ε_{i,n} ~ U(0, r_i).

    The noise is one-sided, as 000 writes it, and enters every element of g = (x_L, y_L, z_L,
    x_R, y_R, z_R, F_ref), F_ref included ("each element ε_{i,n} of ε_n"); set an r_i to 0 to
    keep that element exact.
    """

    subset = True

    @dataclass
    class Config(ImplementedConfig):
        implementations = {"fast": fast.input_noise, "reference": reference.input_noise}
        samples: int = 30  # N_ε: noise draws ε_n per candidate (000 §IV-D: 30)
        # r_i per element of g = (x_L, y_L, z_L, x_R, y_R, z_R, F_ref), in g's units (m, m, m, m, m, m, N)
        # (000 §IV-D: r_i = 0.03)
        radius: list[float] = field(default_factory=lambda: [0.03] * GOAL_SIZE)

        def __post_init__(self) -> None:
            super().__post_init__()
            require(self.samples > 0, "samples", self.samples, "a positive number of noise draws N_ε")
            require(len(self.radius) == GOAL_SIZE and all(r >= 0 for r in self.radius), "radius", self.radius,
                    f"{GOAL_SIZE} non-negative numbers r_i, one per element of g")
