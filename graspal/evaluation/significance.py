"""Randomization tests between two motivators over episodes (000 §V, Table I).

- ``unpaired`` (000's): the episodes' motivator labels are exchanged under the null hypothesis.
- ``paired``: episodes that share a seed (the same initial L and the same U_s, U_e draws) form a
  pair; under the null hypothesis the sign of each pair's difference is flipped (sign-flip test).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from itertools import combinations, product
from typing import Sequence

import numpy as np

ALPHA = 0.05  # 000 §V: p < 0.05
MAX_EXACT = 200_000  # enumerate every split when there are at most this many (10 vs 10: 184,756)
PERMUTATIONS = 100_000  # otherwise draw this many random splits
_TIE = 1e-12  # statistics this close to the observed one count as at least as extreme

TESTS = ("unpaired", "paired")
_ENUMERATION = (
    f"enumerated when there are at most {MAX_EXACT:,} (exact p), else {PERMUTATIONS:,} are drawn from a "
    "seeded generator (p = (1 + hits) / (1 + draws))"
)
_CELL = (
    f"A cell says the row is significantly better than the column when the two-sided p < {ALPHA} and the "
    "row's mean ALC is the higher (one-sided p-values are in the CSV as well)."
)
SIGNIFICANCE_RULES = {
    "unpaired": (
        "Significance test: unpaired randomization test on per-episode ALCs (Takahashi et al. 2018, §V), statistic = "
        "mean(row) − mean(column), the episodes' motivator labels exchanged under the null hypothesis: "
        f"every split of the pooled episodes is {_ENUMERATION}. " + _CELL
    ),
    "paired": (
        "Significance test: paired sign-flip test on per-episode ALCs (not Takahashi et al. 2018's): episodes "
        "of the two "
        "motivators with the same seed (the same initial L and the same U_s, U_e draws) form a pair, "
        "statistic = mean over pairs of ALC(row) − ALC(column), each pair's sign flipped under the null "
        f"hypothesis: every assignment of signs is {_ENUMERATION}. Seeds only one of the two ran are "
        "left out of that comparison. " + _CELL
    ),
}


@dataclass(frozen=True)
class RandomizationResult:
    """p-values of mean(a) − mean(b) against every (or many random) relabelling of the episodes."""

    difference: float  # observed mean(a) − mean(b) (paired: the mean of the pairs' differences)
    p_greater: float  # P(stat >= observed): evidence that a is better than b
    p_less: float  # P(stat <= observed): evidence that b is better than a
    p_two_sided: float  # P(|stat| >= |observed|)
    exact: bool  # True: all splits enumerated; False: Monte Carlo
    splits: int  # splits (paired: sign assignments) enumerated or drawn
    test: str  # "unpaired" or "paired" (TESTS)
    sizes: tuple[int, int]  # episodes of a and of b (paired: the number of pairs, twice)

    def better(self, alpha: float = ALPHA) -> bool:
        """a significantly better than b: two-sided p < alpha and a's mean is the higher."""
        return self.p_two_sided < alpha and self.difference > 0

    @property
    def smallest_p(self) -> float:
        """The smallest two-sided p this test can give at these sizes, whatever the ALCs.

        Exact unpaired, n vs m episodes: 2 / C(n+m, n) when n = m (the observed split and its
        mirror), else 1 / C(n+m, n). Exact paired, n pairs: 2 / 2^n (all signs kept or all flipped).
        Monte Carlo: 1 / (1 + draws).
        """
        if not self.exact:
            return 1.0 / (1 + self.splits)
        n, m = self.sizes
        if self.test == "paired":
            return 2.0 / 2**n
        return (2.0 if n == m else 1.0) / math.comb(n + m, n)


def _samples(a: Sequence[float], b: Sequence[float], permutations: int) -> tuple[np.ndarray, np.ndarray]:
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.ndim != 1 or b.ndim != 1 or a.size == 0 or b.size == 0:
        raise ValueError("randomization test: expected two non-empty 1-d samples")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise ValueError("randomization test: samples must be finite")
    if permutations < 1:
        raise ValueError(f"randomization test: permutations={permutations!r}: expected >= 1")
    return a, b


def _result(observed: float, stats: np.ndarray, exact: bool, test: str, sizes: tuple[int, int]) -> RandomizationResult:
    """p-values of ``observed`` among the null distribution's ``stats``."""
    hits = (
        np.count_nonzero(stats >= observed - _TIE),
        np.count_nonzero(stats <= observed + _TIE),
        np.count_nonzero(np.abs(stats) >= abs(observed) - _TIE),
    )
    p = [h / stats.size for h in hits] if exact else [(1 + h) / (1 + stats.size) for h in hits]
    return RandomizationResult(float(observed), p[0], p[1], p[2], exact, int(stats.size), test, sizes)


@lru_cache(maxsize=8)
def _split_masks(n: int, k: int) -> np.ndarray:
    """(C(n, k), n) float masks: row i marks the i-th k-subset of n pooled episodes."""
    masks = np.zeros((math.comb(n, k), n))
    for row, chosen in enumerate(combinations(range(n), k)):
        masks[row, list(chosen)] = 1.0
    masks.setflags(write=False)
    return masks


def _random_sums(pooled: np.ndarray, k: int, draws: int, seed: int) -> np.ndarray:
    """Sums of the first k of ``draws`` random permutations of ``pooled``."""
    rng = np.random.default_rng(seed)
    chunk = 10_000
    sums = [
        rng.permuted(np.tile(pooled, (min(chunk, draws - start), 1)), axis=1)[:, :k].sum(axis=1)
        for start in range(0, draws, chunk)
    ]
    return np.concatenate(sums)


def randomization_test(
    a: Sequence[float],
    b: Sequence[float],
    *,
    max_exact: int = MAX_EXACT,
    permutations: int = PERMUTATIONS,
    seed: int = 0,
) -> RandomizationResult:
    """Two-sample (unpaired) randomization test of mean(a) − mean(b) (both directions and two-sided)."""
    a, b = _samples(a, b, permutations)
    pooled = np.concatenate([a, b])
    n, k = pooled.size, a.size
    total = pooled.sum()
    observed = a.mean() - b.mean()
    exact = math.comb(n, k) <= max_exact
    sums = _split_masks(n, k) @ pooled if exact else _random_sums(pooled, k, permutations, seed)
    stats = sums / k - (total - sums) / (n - k)
    return _result(observed, stats, exact, "unpaired", (a.size, b.size))


@lru_cache(maxsize=8)
def _sign_masks(n: int) -> np.ndarray:
    """(2^n, n) every assignment of signs ±1 to n pairs."""
    masks = np.array(list(product((1.0, -1.0), repeat=n)))
    masks.setflags(write=False)
    return masks


def paired_test(
    a: Sequence[float],
    b: Sequence[float],
    *,
    max_exact: int = MAX_EXACT,
    permutations: int = PERMUTATIONS,
    seed: int = 0,
) -> RandomizationResult:
    """Sign-flip test of mean(a_i − b_i) over pairs (a_i, b_i) (both directions and two-sided)."""
    a, b = _samples(a, b, permutations)
    if a.size != b.size:
        raise ValueError(f"paired test: expected pairs, got {a.size} and {b.size} values")
    d = a - b
    n = d.size
    exact = 2**n <= max_exact
    if exact:
        signs = _sign_masks(n)
    else:
        signs = np.random.default_rng(seed).choice((1.0, -1.0), size=(permutations, n))
    return _result(float(d.mean()), signs @ d / n, exact, "paired", (n, n))


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson's score interval for a proportion of ``successes`` in ``n`` (z = 1.96: 95%)."""
    if n <= 0:
        raise ValueError(f"wilson: n={n}; expected a positive number of trials")
    p, z2 = successes / n, z * z
    centre, half = (p + z2 / (2 * n)) / (1 + z2 / n), z * np.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return float(max(0.0, centre - half)), float(min(1.0, centre + half))
