"""The motivators' options (``motivator=…``), importable without torch for the command's config and help.

A motivator with several scorers of one equation (:class:`graspal.motivators.common.Implemented`)
takes :class:`ImplementedConfig`, or a subclass adding its equation's own options; the scorers
themselves are the motivator class's ``scorers``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, ClassVar

from graspal.core.errors import require
from graspal.core.options import option
from graspal.core.trial import GOAL_SIZE

# Which layers the one-sample look-ahead of 000 eq. (6) updates: "full" every layer (000 retrains the
# network); "head" only the layers after the conv trunk, whose features of x and of U_e stay fixed.
LOOKAHEADS = ("full", "head")
ADVICE = ("all", "drawn")  # ALBL: which arms score U_s each query
FLOOR = "floor"  # curve.csv's arm of a query ALBL drew from its uniform floor, not from an arm
ARM_NAME = re.compile(r"[a-z][a-z0-9_]*")  # an arm's name is what curve.csv's arm column holds
MAX_DRAWS = 10_000  # MEDO's passes N and MEIN's draws N_ε per candidate (the papers': 30), each held in memory


@dataclass
class ImplementedConfig:
    """Options of a motivator with several scorers of one equation (ME's and Random's: the scorer alone)."""

    implementations: ClassVar[tuple[str, ...]] = ("fast", "reference")  # the scorers every such motivator has
    implementation: str = option(
        "fast", 'the scorer: "fast" (batched, the reference\'s scores) or "reference" (the literal oracle)')

    def __post_init__(self) -> None:
        require(self.implementation in self.implementations, "implementation", self.implementation,
                f"one of {', '.join(sorted(self.implementations))}")


@dataclass
class LookaheadConfig(ImplementedConfig):
    """Options of a motivator of expected future entropy (Takahashi et al. 2018 eq. 6, EE's and Hybrid's): scorer and look-ahead."""

    lookahead: str = option(
        "full", 'layers eq. (6)\'s step updates: "full" all (Takahashi et al. 2018); "head" those after the trunk '
        "(approximate)")

    def __post_init__(self) -> None:
        super().__post_init__()
        require(self.lookahead in LOOKAHEADS, "lookahead", self.lookahead, f"one of {', '.join(LOOKAHEADS)}")


@dataclass
class MCDropoutConfig(ImplementedConfig):
    """MEDO's options (Takahashi et al. 2018 eq. 3)."""

    passes: int = option(30, "N: dropout forward passes per candidate (Takahashi et al. 2018 §IV-D: 30)")

    def __post_init__(self) -> None:
        super().__post_init__()
        require(0 < self.passes <= MAX_DRAWS, "passes", self.passes, f"a number of dropout passes N in 1..{MAX_DRAWS}")


@dataclass
class InputNoiseConfig(ImplementedConfig):
    """MEIN's options (Takahashi et al. 2018 eq. 4)."""

    samples: int = option(30, "N_ε: noise draws ε_n per candidate (Takahashi et al. 2018 §IV-D: 30)")
    radius: list[float] = option(
        [0.03] * GOAL_SIZE, "r_i per element of g = (x_L, y_L, z_L, x_R, y_R, z_R, F_ref), in g's units "
        "(Takahashi et al. 2018 §IV-D: 0.03)")

    def __post_init__(self) -> None:
        super().__post_init__()
        require(0 < self.samples <= MAX_DRAWS, "samples", self.samples, f"a number of noise draws N_ε in 1..{MAX_DRAWS}")
        require(len(self.radius) == GOAL_SIZE and all(r >= 0 for r in self.radius), "radius", self.radius,
                f"{GOAL_SIZE} non-negative numbers r_i, one per element of g")


def default_arms() -> dict[str, Any]:
    """ME, MEDO, MEIN, Hybrid at lookahead=head and Random (000 eqs. 2–4, 7, 8), each as a plugin node."""
    return {
        "me": {"_target_": "graspal.motivators.entropy.MaxEntropy"},
        "medo": {"_target_": "graspal.motivators.entropy.MCDropout"},
        "mein": {"_target_": "graspal.motivators.entropy.InputNoise"},
        "hybrid": {"_target_": "graspal.motivators.expected_error.Hybrid", "lookahead": "head"},
        "random": {"_target_": "graspal.motivators.random.Random"},
    }


@dataclass
class ALBLConfig:
    """ALBL's options (graspal.motivators.albl): its arms, the Q_t it plays for, EXP4.P's floor, who advises."""

    may_be_infinite: ClassVar[tuple[str, ...]] = ("query_time",)  # graspal.app.schema.check_numbers: inf is Q_A
    plugin_options: ClassVar[tuple[str, ...]] = ("arms",)  # arms holds plugin nodes (graspal.app.schema.build)
    arms: dict[str, Any] = option(
        {}, "name -> a motivator's plugin node (_target_ and its options); empty: ME, MEDO, MEIN, Hybrid "
        "(lookahead=head), Random")
    query_time: float = option(
        math.inf, "t, seconds of a query in the Q_t to win (Takahashi et al. 2018: 1 or 30); inf: per query (Q_A)")
    p_min: float = option(
        0.05, "EXP4.P's floor: every candidate is queried with probability >= p_min/|U_s|, every arm weighted "
        "p_j >= p_min/N, drawn with probability (1 - p_min)·p_j (0.05: the best of 0.02-0.2 on the validation "
        "objects, docs/results/takahashi2018/quick/albl_floor)")
    advice: str = option(
        "all", '"all": every arm scores U_s each query (EXP4.P, unbiased; all their CT is ALBL\'s); '
        '"drawn": only the drawn arm runs (q_t(x) misses the others\' agreement)')

    def __post_init__(self) -> None:
        if not self.arms:
            self.arms = default_arms()
        require(len(self.arms) >= 2, "arms", sorted(self.arms), "at least two motivators for the bandit to choose")
        for name, node in self.arms.items():
            require(isinstance(name, str) and ARM_NAME.fullmatch(name) is not None and name != FLOOR, "arms", name,
                    f"arm names of lower-case letters, digits and _, starting with a letter, other than {FLOOR}")
            require(isinstance(node, dict) and isinstance(node.get("_target_"), str), f"arms.{name}", node,
                    "a motivator node with _target_ and its options")
        require(self.query_time > 0, "query_time", self.query_time, "a query time t > 0 in seconds, or inf")
        require(0 < self.p_min <= 1, "p_min", self.p_min, "a probability in (0, 1]")
        require(self.advice in ADVICE, "advice", self.advice, f"one of {', '.join(ADVICE)}")
