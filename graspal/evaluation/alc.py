"""Area under the learning curve (000 §IV-D, Table II), normalised by the x-range to lie in [0, 1]."""

from __future__ import annotations

from typing import Literal, Sequence

import numpy as np

Rule = Literal["step", "linear"]

ALC_RULE = (
    "ALC is the exact area under the step curve (accuracy after query k holds until query k+1 "
    "has finished; the left-rectangle rule, which is the trapezoid rule over the staircase's "
    "corners) from x = 0 to the horizon, divided by the horizon, so it lies in [0, 1]."
)

HORIZON_RULE = (
    "All runs compared in one setting share one horizon: the shortest total x among them "
    "(for Q_A the common number of queries; for Q_t the smallest t·Q + total computation time). "
    "Every curve is cut there, so each ALC is measured on the same window, on data every run "
    "actually has: no curve is extended past its end, and a fast motivator is neither credited "
    "nor penalised for the accuracy it reached after the slowest comparable run would stop being "
    "comparable. This asks what Takahashi et al. 2018's Q_t asks: which motivator learns most in the same time."
)


def area(x: np.ndarray, y: np.ndarray, horizon: float, rule: Rule = "step") -> float:
    """Area under the curve through (x_k, y_k) over [x_0, horizon].

    ``step``: y_k holds on [x_k, x_{k+1}) (exact for a curve measured after each query).
    ``linear``: the trapezoid rule between the points, interpolated linearly at the horizon.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if x.ndim != 1 or x.shape != y.shape or x.size == 0:
        raise ValueError(f"area: expected equal 1-d x and y, got shapes {x.shape} and {y.shape}")
    if np.any(np.diff(x) < 0):
        raise ValueError("area: x must be non-decreasing")
    if not x[0] <= horizon <= x[-1]:
        raise ValueError(f"area: horizon {horizon!r} outside the curve's x-range [{x[0]}, {x[-1]}]")
    if rule == "step":
        edges = np.minimum(np.append(x, horizon), horizon)
        return float(np.sum(y * np.diff(edges)))
    if rule == "linear":
        inside = x <= horizon
        xs = np.append(x[inside], horizon)
        ys = np.append(y[inside], np.interp(horizon, x, y))
        return float(np.trapezoid(ys, xs))
    raise ValueError(f"area: rule={rule!r}: expected 'step' or 'linear'")


def alc(x: np.ndarray, y: np.ndarray, horizon: float, rule: Rule = "step") -> float:
    """ALC: :func:`area` over [x_0, horizon] divided by the x-range (horizon − x_0)."""
    x = np.asarray(x, dtype=np.float64)
    width = horizon - x[0]
    if not width > 0:
        raise ValueError(f"alc: the x-range [{x[0]}, {horizon}] is empty; ALC is undefined")
    return area(x, y, horizon, rule) / width


def shared_horizon(ends: Sequence[float]) -> tuple[float, int]:
    """The horizon of :data:`HORIZON_RULE` for runs ending at ``ends``, and which run sets it."""
    if len(ends) == 0:
        raise ValueError("shared horizon: expected at least one run")
    which = int(np.argmin(ends))
    return float(ends[which]), which
