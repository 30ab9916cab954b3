"""Learning curves of 000 §IV-D: test accuracy after each query, over Q_A or Q_t.

A curve is a step function: the accuracy measured after query k holds until query k+1 has
finished (its selection, its execution and its update), because only then does a new network exist.

Computation time CT (000 Table II) is the motivator's own: scoring U_s and choosing x* (000 Random:
8.14e-5 s). The robot's time (a live scene's set-up, rendering and the trial) and the network's update
are recorded beside it; Q_t adds CT to t per query, and the update only when asked (``count_update``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from graspal.core.artifacts import CURVE_SECONDS


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class LearningCurve:
    """One episode: accuracy after 0..Q queries and the measured times of each query."""

    accuracy: np.ndarray  # (Q+1,) test accuracy on novel objects; [0] = network on the initial L
    selection_s: np.ndarray  # (Q+1,) the motivator's scoring and choice of x* (CT); [0] is no query, ignored
    robot_s: np.ndarray  # (Q+1,) drawing U_s, U_e and answering x* (live: scene, rendering, trial); [0] ignored
    update_s: np.ndarray  # (Q+1,) seconds the network update took; [0] is no query and ignored

    def __post_init__(self) -> None:
        acc = np.asarray(self.accuracy, dtype=np.float64)
        times = {name: np.array(getattr(self, name), dtype=np.float64) for name in CURVE_SECONDS}
        if acc.ndim != 1 or acc.size == 0 or any(t.shape != acc.shape for t in times.values()):
            shapes = ", ".join(f"{name} {t.shape}" for name, t in times.items())
            raise ValueError(f"learning curve: expected four equal 1-d arrays of length Q+1 >= 1, got shapes "
                             f"accuracy {acc.shape}, {shapes}")
        if not np.all(np.isfinite(acc)) or acc.min() < 0.0 or acc.max() > 1.0:
            raise ValueError("learning curve: accuracy must be finite and within [0, 1]")
        for name, seconds in times.items():
            if not np.all(np.isfinite(seconds[1:])) or (seconds.size > 1 and seconds[1:].min() < 0.0):
                raise ValueError(f"learning curve: {name} of queries 1..Q must be finite and >= 0")
            seconds[0] = 0.0  # query 0 trains on the initial L: common to all motivators, not a query
        for name, value in (("accuracy", acc), *times.items()):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def queries(self) -> int:
        """Q, the number of queries made."""
        return int(self.accuracy.size - 1)

    def mean_s(self, name: str) -> float:
        """Mean seconds per query of ``name`` (selection_s: 000 Table II's CT; robot_s; update_s)."""
        if name not in CURVE_SECONDS:
            raise ValueError(f"learning curve: {name!r}: expected one of {', '.join(CURVE_SECONDS)}")
        if self.queries == 0:
            raise ValueError(f"learning curve: no queries, so no {name} per query")
        return float(getattr(self, name)[1:].mean())

    def with_selection_s(self, seconds: float) -> LearningCurve:
        """The same episode with every query's CT ``seconds`` (measured apart, e.g. another implementation's);
        its accuracy, robot time and update kept."""
        return replace(self, selection_s=np.full(self.accuracy.shape, seconds, dtype=np.float64))


@dataclass(frozen=True)
class Setting:
    """An x-axis of 000 §IV-D: Q_A (``t`` is None, x = number of queries) or Q_t."""

    t: float | None = None  # query (execution) time in seconds; None = Q_A
    # Q_t only: add the network's update to CT on the axis. 000's Q_t counts "query time + computation time";
    # graspal reads that CT as the motivator's alone, as Table II's 8e-5 s for R suggests.
    count_update: bool = False

    def __post_init__(self) -> None:
        if self.t is not None and not (math.isfinite(self.t) and self.t >= 0.0):
            raise ValueError(f"query time t={self.t!r}: expected a finite number of seconds >= 0")
        if self.t is None and self.count_update:
            raise ValueError("count_update=True: only a Q_t axis has time to add the update to; Q_A counts queries")

    @property
    def name(self) -> str:
        """``Q_A`` or ``Q_<t>`` (``Q_30``, ``Q_1``), as in 000 Tables I and II; ``Q_<t>+update`` when counted."""
        if self.t is None:
            return "Q_A"
        return f"Q_{self.t:g}" + ("+update" if self.count_update else "")

    @property
    def axis(self) -> str:
        """What x is, in words (figure labels, captions)."""
        if self.t is None:
            return "number of queries"
        return f"{self.t:g} s × queries + CT" + (" + update" if self.count_update else "") + " (s)"

    @property
    def unit(self) -> str:
        return "queries" if self.t is None else "s"

    def x(self, curve: LearningCurve) -> np.ndarray:
        """(Q+1,) where on this axis each query finished; x[0] = 0 for the initial network.

        Q_A: x_k = k. Q_t: x_k = t·k + Σ_{i≤k} CT_i, CT_i = selection_i (+ update_i when ``count_update``).
        """
        if self.t is None:
            return np.arange(curve.accuracy.size, dtype=np.float64)
        per_query = self.t + curve.selection_s + (curve.update_s if self.count_update else 0.0)
        per_query[0] = 0.0
        return np.cumsum(per_query)


def settings(query_times: Sequence[float], count_update: bool = False) -> list[Setting]:
    """Q_A followed by Q_t for each distinct t, in the given order."""
    out = [Setting()]
    for t in query_times:
        setting = Setting(float(t), count_update)
        if setting not in out:
            out.append(setting)
    return out


def step_value(x: np.ndarray, y: np.ndarray, at: np.ndarray | float) -> np.ndarray:
    """Value of the step curve through (x_k, y_k) at ``at``: y_k for the last x_k <= at."""
    at = np.asarray(at, dtype=np.float64)
    if np.any(at < x[0]):
        raise ValueError(f"step curve: asked for x < {x[0]}, before the curve starts")
    return y[np.searchsorted(x, at, side="right") - 1]


def mean_filter(y: np.ndarray, width: int = 5) -> np.ndarray:
    """Centred moving mean over ``width`` steps (000 Figs. 6–8), the window shrinking at the ends."""
    if width < 1 or width % 2 == 0:
        raise ValueError(f"mean filter width={width!r}: expected an odd positive integer")
    y = np.asarray(y, dtype=np.float64)
    half = width // 2
    csum = np.concatenate([[0.0], np.cumsum(y)])
    idx = np.arange(y.size)
    lo = np.maximum(idx - half, 0)
    hi = np.minimum(idx + half + 1, y.size)
    return (csum[hi] - csum[lo]) / (hi - lo)


def mean_curve(curves: Sequence[LearningCurve], setting: Setting) -> tuple[np.ndarray, np.ndarray]:
    """Mean accuracy over episodes of one motivator, at fixed x (000 Figs. 6–8, before filtering).

    The grid is the mean over episodes of where query k finished, so one grid step is one query on
    average; each episode's step curve is read at the grid, and only grid points that every episode
    has reached are kept (no extrapolation past an episode's end).
    """
    if not curves:
        raise ValueError("mean curve: expected at least one learning curve")
    if len({c.queries for c in curves}) != 1:
        raise ValueError("mean curve: all episodes must have the same number of queries")
    xs = [setting.x(c) for c in curves]
    grid = np.mean(xs, axis=0)
    grid = grid[grid <= min(x[-1] for x in xs)]
    values = [step_value(x, c.accuracy, grid) for x, c in zip(xs, curves)]
    return grid, np.mean(values, axis=0)
