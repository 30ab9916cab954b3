"""Motivators of expected future uncertainty, 000 eqs. (5)–(7): EE and Hybrid.

Both retrain copies of the network for M_G steps on one sample (x, γ) with the query's
UpdateRule (optimiser, learning rate, steps; a fresh optimiser state per copy) and average the
entropy of the copy over U_e. ``lookahead`` picks the layers a copy's steps update: "full", every
layer, as 000 retrains the network; "head", only those after the conv trunk (trunk features fixed),
which the fast scorer computes in closed form (fast_lookahead). "full" costs 2·|U_s|·|U_e| trunk
forwards however it is computed (the fast scorer is at that floor); "head" is the named approximation
for when a query must cost about as much as ME's.
"""

from __future__ import annotations

from graspal.motivators import fast_lookahead, reference
from graspal.motivators.common import Implemented
from graspal.motivators.config import LookaheadConfig


class ExpectedError(Implemented):
    """EE, 000 eqs. (5)–(6): x* = argmax_{x∈U_s} (−max_γ P(γ|θ, x) · Ĥ_θ|(x,γ))."""

    subset = True
    Config = LookaheadConfig
    scorers = {"fast": fast_lookahead.expected_error, "reference": reference.expected_error}


class Hybrid(Implemented):
    """H, 000 eq. (7): x* = argmax_{x∈U_s} (H_θ[Γ|x] − max_γ P(γ|θ, x) · Ĥ_θ|(x,γ))."""

    subset = True
    Config = LookaheadConfig
    scorers = {"fast": fast_lookahead.hybrid, "reference": reference.hybrid}
