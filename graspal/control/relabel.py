"""Re-derive a trial's outcome from its stored (φ, φ̇) traces with other ε1, ε2 (000 eq. 1, DESIGN §4).

The rule is the online one (graspal.control.basis.Termination): the program's last controller is
terminal at its first step, ``settle_s`` or more after it started, with |φ̇| ≤ ε1, and then
CONVERGED if |φ| ≤ ε2 else QUIESCENT. A trace with no such step ended before it settled (a safety
stop, the maximum duration, or, under an ε1 stricter than the recorded one, the recording's end):
QUIESCENT. A trace holding an UNDEFINED step is UNDEFINED. With the ε's the trial ran with, this
gives the recorded outcome exactly. Only the last controller is re-classified: the earlier ones
ran with their recorded ε's, and when the last one started is a fact of the recording.
"""

from __future__ import annotations

from graspal.control.basis import Termination
from graspal.control.primitive import SETTLE_S
from graspal.core.trial import ControllerState, Trace, Trial


def relabel_trace(trace: Trace, termination: Termination) -> ControllerState:
    """The terminal state of one controller's trace under ``termination``."""
    if not trace.t or ControllerState.UNDEFINED in trace.state:
        return ControllerState.UNDEFINED
    t0 = trace.t[0]
    for t, phi, phidot in zip(trace.t, trace.phi, trace.phidot):
        state = termination.state(t - t0, phi, phidot)
        if state.terminal:
            return state
    return ControllerState.QUIESCENT


def relabel(trial: Trial, eps1: float, eps2: float, settle_s: float = SETTLE_S) -> ControllerState:
    """The outcome ``trial`` would have had with thresholds ε1, ε2 (000 eq. 1) on its last controller."""
    if not trial.traces:
        return ControllerState.UNDEFINED
    last = list(trial.traces.values())[-1]
    return relabel_trace(last, Termination(eps1, eps2, settle_s))
