"""The Control Basis core shared by every primitive controller φ|σ_τ (001 §II-A, 000 §III-A).

- :func:`descend`: one step Δu_τ = −k J# φ(σ), J# the (damped) Moore–Penrose pseudoinverse.
- :class:`PotentialRate`: φ̇ from successive φ, low-pass filtered.
- :class:`Termination`: when a controller's state γ^t is terminal (000 eq. 1 after a settling time),
  the one rule the online controllers and the offline relabelling (graspal.control.relabel) share.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from graspal.core.trial import ControllerState, classify


def pseudoinverse(J: np.ndarray, damping: float = 0.0) -> np.ndarray:
    """J# of an (m, n) Jacobian: Moore–Penrose (``damping`` = 0) or damped least squares.

    Damped: J# = Jᵀ (J Jᵀ + λ² I)⁻¹. It equals the Moore–Penrose pseudoinverse away from
    singularities (λ ≪ the smallest singular value) and bounds |Δu| ≤ |φ| / (2λ) near them, where
    the plain pseudoinverse of a stretched arm asks for arbitrarily large joint steps.
    """
    J = np.atleast_2d(np.asarray(J, dtype=float))
    if damping <= 0.0:
        return np.linalg.pinv(J)
    return J.T @ np.linalg.inv(J @ J.T + damping**2 * np.eye(J.shape[0]))


def descend(phi: np.ndarray, J: np.ndarray, gain: float, damping: float = 0.0) -> np.ndarray:
    """Δu_τ = −k J# φ(σ): the motor-reference change that removes a fraction k of φ to first order.

    ``phi`` is the potential's error vector (m,) and ``J`` = ∂φ/∂u_τ (m, n).
    """
    return -gain * (pseudoinverse(J, damping) @ np.asarray(phi, dtype=float))


class PotentialRate:
    """φ̇ from successive φ: a finite difference passed through a first-order low-pass filter.

    φ̇_t = a (φ_t − φ_{t−1}) / dt + (1 − a) φ̇_{t−1}, a = dt / (τ + dt), φ̇_0 = 0. The filter's time
    constant τ smooths the step-to-step jitter of measured forces and positions while still
    following the potential's real motion within a few control periods.
    """

    def __init__(self, tau: float, dt: float) -> None:
        self.alpha = dt / (tau + dt) if tau > 0 else 1.0
        self.dt = dt
        self.previous: float | None = None
        self.rate = 0.0

    def update(self, phi: float) -> float:
        if self.previous is not None and math.isfinite(phi) and math.isfinite(self.previous):
            self.rate = self.alpha * (phi - self.previous) / self.dt + (1.0 - self.alpha) * self.rate
        self.previous = phi
        return self.rate


@dataclass(frozen=True)
class Termination:
    """γ^t of one controller at ``elapsed`` seconds after it started (000 eq. 1).

    A controller is TRANSIENT for its first ``settle_s`` seconds (φ̇ has no history yet and the
    motors are still starting), then classified by eq. (1) with ε1 on |φ̇| and ε2 on |φ|.
    """

    eps1: float
    eps2: float
    settle_s: float

    def state(self, elapsed: float, phi: float, phidot: float) -> ControllerState:
        if elapsed < self.settle_s:
            return ControllerState.TRANSIENT
        return classify(phi, phidot, self.eps1, self.eps2)
