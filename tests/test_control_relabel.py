"""Relabelling from stored (φ, φ̇) traces: the online rule replayed, on hand-made and on real trials."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from graspal.backends.pybullet.backend import PybulletBackend
from graspal.control.basis import Termination
from graspal.control.compress import Compress
from graspal.control.goals import mirrored_goal
from graspal.control.programs import Grasp
from graspal.control.relabel import relabel, relabel_trace
from graspal.core.trial import ControllerState, Trace
from graspal.recording import ShardWriter, read_trials

C, Q, T, U = (ControllerState.CONVERGED, ControllerState.QUIESCENT, ControllerState.TRANSIENT,
              ControllerState.UNDEFINED)


def trace(phi: list[float], phidot: list[float], dt: float = 0.05) -> Trace:
    tr = Trace()
    for i, (a, b) in enumerate(zip(phi, phidot)):
        tr.append(1.0 + i * dt, a, b, T)
    return tr


def test_the_first_settled_step_decides() -> None:
    rule = Termination(eps1=0.1, eps2=0.05, settle_s=0.1)
    tr = trace([1.0, 0.5, 0.3, 0.04, 0.04], [0.0, -5.0, -0.05, -0.5, 0.0])
    assert relabel_trace(tr, rule) is Q  # step 2: settled with |φ| = 0.3 > ε2
    assert relabel_trace(tr, Termination(eps1=0.01, eps2=0.05, settle_s=0.1)) is C  # step 4
    assert relabel_trace(tr, Termination(eps1=0.1, eps2=0.5, settle_s=0.1)) is C
    early = trace([1.0, 1.0, 1.0], [0.0, 0.0, 0.0])
    assert relabel_trace(early, Termination(0.1, 0.05, settle_s=0.0)) is Q  # step 0 already settled
    assert relabel_trace(early, Termination(0.1, 0.05, settle_s=0.2)) is Q  # never settled: stopped


def test_a_trace_that_never_settles_is_quiescent_and_undefined_stays_undefined() -> None:
    rule = Termination(eps1=0.1, eps2=0.05, settle_s=0.0)
    assert relabel_trace(trace([1.0, 0.8, 0.6], [-4.0, -4.0, -4.0]), rule) is Q
    broken = trace([1.0, 0.8], [-4.0, -4.0])
    broken.append(1.2, float("nan"), float("nan"), U)
    assert relabel_trace(broken, rule) is U
    assert relabel_trace(Trace(), rule) is U


@pytest.fixture(scope="module")
def trials(tmp_path_factory):
    """Real GRASP trials over training and novel scenes, written to a shard and read back."""
    backend = PybulletBackend(PybulletBackend.Config())
    backend.start(0)
    grasp, rng, out = Grasp(Grasp.Config()), np.random.default_rng(3), []
    for seed in range(16):
        backend.new_scene(seed, "train" if seed % 4 else "test")
        goal = backend.sample_goal(rng) if seed != 5 else mirrored_goal(1.5, 0.3, 0.2, 10.0)  # unreachable
        out.append(backend.execute(goal, grasp, seed))
    backend.stop()
    path = tmp_path_factory.mktemp("shard") / "shard-0.mcap"
    with ShardWriter(path, config="controller: grasp\n") as writer:
        for t in out:
            writer.write(t)
    return out, list(read_trials(path))


def test_relabel_with_the_recorded_eps_gives_the_recorded_outcome(trials) -> None:
    live, stored = trials
    c = Compress.Config()
    outcomes = Counter(t.outcome for t in live)
    assert outcomes[C] and outcomes[Q] and outcomes[U]  # the check covers every kind of ending
    for online, back in zip(live, stored):
        assert relabel(online, c.eps1, c.eps2, c.settle_s) is online.outcome, online.reason
        assert relabel(back, c.eps1, c.eps2, c.settle_s) is online.outcome, online.reason


def test_relabel_with_other_eps_moves_labels_the_expected_way(trials) -> None:
    live, _ = trials
    c = Compress.Config()
    lenient = [relabel(t, c.eps1, 10.0, c.settle_s) for t in live]  # any settled φ counts as reached
    strict = [relabel(t, c.eps1, 1e-12, c.settle_s) for t in live]
    for t, a, b in zip(live, lenient, strict):
        if t.outcome is C:
            assert a is C
        if t.outcome is U:
            assert a is U and b is U
        else:
            assert b is Q
    assert sum(a is C for a in lenient) >= sum(t.outcome is C for t in live)
