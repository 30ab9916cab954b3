"""The motivator plugin kind: which sample x* to query next (000 §III-B, eqs. 2–8), and x* itself, the argmax."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import torch

from graspal.core.pool import Candidates
from graspal.networks.base import GraspNetwork
from graspal.training.step import Diverged


@dataclass(frozen=True)
class UpdateRule:
    """How the network learns from one labelled sample: optimiser, learning rate and M_G steps (000 §IV-D)."""

    optimizer: str  # "adam" (000) or "rmsprop" (001)
    lr: float
    steps: int  # M_G


@dataclass
class QueryContext:
    """Everything a motivator may look at for one query."""

    candidates: Candidates  # U_s (|U_s| = 200), or all of U for motivators with subset = False
    evaluation: Candidates  # U_e (|U_e| = 64) for the expected future entropy of eq. (6)
    update: UpdateRule
    batch_size: int  # B of 000 §III-B
    generator: torch.Generator  # the only randomness a motivator may use (dropout masks, noise, ties)
    labelled: Candidates | None = None  # L in the order it grew (the initial L, then each answered x*)
    labels: torch.Tensor | None = None  # (|L|,) its labels γ: the only labels a motivator may see


class Motivator(Protocol):
    """Scores candidates by informativeness; the query stage takes x* = argmax (ties: lowest row).

    Optional: ``check(network)`` refuses an unusable network before any work; a motivator that learns
    across queries (ALBL) has ``state_dict()``/``load_state_dict(state)``, saved with every finished
    query, and ``notes()``, the str columns curve.csv records of its last query (ALBL: its arm).
    """

    subset: bool  # True: candidates are U_s (eqs. 2–7); False: all of U (Random, eq. 8)

    def scores(self, network: GraspNetwork, context: QueryContext) -> torch.Tensor:
        """(len(candidates),) scores; must leave ``network``'s weights and mode unchanged."""


def x_star(scores: torch.Tensor, n: int, name: str, lr: float | None = None) -> int:
    """x* = argmax (the first of equal maxima), refusing scores of the wrong shape or not finite; with the
    query's ``lr``, scores not finite are divergence (EE's and Hybrid's look-ahead steps at that rate)."""
    if tuple(scores.shape) != (n,):
        raise RuntimeError(f"motivator {name}: {tuple(scores.shape)} scores for {n} candidates")
    if not bool(torch.isfinite(scores).all()):
        bad = f"{int((~torch.isfinite(scores)).sum())} of {n}"
        if lr is not None:
            raise Diverged("query", f"in motivator {name}'s scores ({bad} not finite)", "query.lr", lr)
        raise RuntimeError(f"motivator {name}: {bad} scores are not finite")
    return int(torch.argmax(scores))
