"""Motivators of current uncertainty, 000 eqs. (2)–(4): ME, MEDO, MEIN."""

from __future__ import annotations

from graspal.motivators import fast, reference
from graspal.motivators.common import Implemented, require_dropout
from graspal.motivators.config import ImplementedConfig, InputNoiseConfig, MCDropoutConfig
from graspal.networks.base import GraspNetwork


class MaxEntropy(Implemented):
    """ME, 000 eq. (2): x* = argmax_{x∈U_s} H_θ[Γ|x]."""

    subset = True
    Config = ImplementedConfig
    scorers = {"fast": fast.max_entropy, "reference": reference.max_entropy}


class MCDropout(Implemented):
    """MEDO, 000 eq. (3): x* = argmax_{x∈U_s} (1/N) Σ_n H_θ̂n[Γ|x] over N dropout masks θ̂_n."""

    subset = True
    Config = MCDropoutConfig
    scorers = {"fast": fast.mc_dropout, "reference": reference.mc_dropout}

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
    Config = InputNoiseConfig
    scorers = {"fast": fast.input_noise, "reference": reference.input_noise}
