"""ALBL, Active Learning by Learning (Hsu & Lin, AAAI 2015), over 000's motivators and 000's query time.

Each query, a bandit draws one arm, a configured motivator, and that arm's x* is queried. Its
reward is the accuracy the query gained per unit of the time it cost, so the bandit learns which
motivator pays at the query time t of the Q_t a user cares about (Takahashi et al. 2018 §IV-D: Q_t
puts a query at t seconds of robot time plus its computation time; §V: ME wins at Q_1, costlier
motivators at Q_30).

Hsu & Lin's ALBL, and what this module does in its place:

- *Query strategies* are the arms (Hsu & Lin's RAND is among them: Random).
- *EXP4.P* (Alg. 1): every strategy advises a distribution over samples each round, so all of them
  run. Here only the drawn arm runs (a query costs one arm's computation, which is what Q_t counts),
  so the bandit is EXP3 over arms with ALBL's floor p_min (graspal.motivators.bandit).
- *IW-ACC* (the reward of Alg. 1): IW-ACC(f, τ) = 1/(nT) Σ_{t≤τ} W_t·[y_{i_t} = f(x_{i_t})] over the
  queried samples, W_t = 1/q_t(x_{i_t}) the inverse probability that x_{i_t} was queried, an estimate
  of f's accuracy over the pool. Here q_t(x) = Σ_j p_j·π_j(x) over the arms, π_j(x) = 1/|U_s| for an
  arm whose choice is uniform over U_s (Random: ``uniform``) and 1 for the drawn arm's own x*
  otherwise; another arm's would-be x* is not computed (that would need every arm to run), so it
  counts as not x*. The uniform arm's picks thus weigh |U_s| times more than an argmax's, and carry
  the estimate, as RAND's do in ALBL. The normaliser is Σ_t W_t in place of ALBL's constant nT (a
  self-normalised estimate), so IW-ACC is a weighted accuracy in [0, 1] at every τ. Only labels of L
  enter it, never the test set's (QueryContext holds no test sample).
- *Reward*: ALBL rewards IW-ACC(f_τ, τ) itself. Here the reward is what the query gained,
  Δ = IW-ACC(f_τ, τ) − IW-ACC(f_{τ−1}, τ) (both networks on the same queried samples), per unit of
  the time it cost, t + c_k (t = ``query_time``, c_k the arm's computation time), in units of t:
  r = Δ·t/(t + c_k) ∈ [−1, 1]. t = ∞ gives the per-query gain Δ.

c_k, ``arm_cost``: "model" (the default) is the arm's FLOPs on its first query in the episode
(torch.utils.flop_counter: every matmul and convolution it ran, i.e. its network passes × their
FLOPs) ÷ ``flops_per_second``, the same for every run of the same seed and config; "measured" is the
wall time of the arm's scoring at that query, which differs run to run. Either is kept in the state,
so a resumed episode continues as the uninterrupted one would. ALBL's own work is not in c_k but is
in its measured CT (selection_s): the reward's forward of the queried samples each query, and the
FLOP counter's overhead on each arm's first query.

Every arm scores U_s: an arm that scores all of U (Random, eq. 8) picks from U_s, which, drawn
uniformly, leaves its choice uniform over U. All draws come from ``context.generator``.
"""

from __future__ import annotations

import math
import time
from typing import Any, Mapping

import torch
from torch.utils.flop_counter import FlopCounterMode

from graspal.motivators.base import Motivator, QueryContext
from graspal.motivators.bandit import Exp3
from graspal.motivators.common import predict
from graspal.motivators.config import ALBLConfig
from graspal.networks.base import GraspNetwork
from graspal.pool import Candidates


def _clock(device: torch.device) -> float:
    """time.perf_counter after the device's queued work is done (CUDA runs asynchronously)."""
    if device.type == "cuda":
        torch.cuda.synchronize(device)
    return time.perf_counter()


def _rows(candidates: Candidates, rows: torch.Tensor) -> Candidates:
    """The candidates at positions ``rows``, still indexed lazily into their pool."""
    z_index = None if candidates.z_index is None else candidates.z_index[rows]
    return Candidates(candidates.z, candidates.g, candidates.s, candidates.index[rows], z_index)


class ActiveLearningByLearning:
    """ALBL (Hsu & Lin 2015, Alg. 1) over configured motivators, rewarded per unit of 000's Q_t time."""

    subset = True  # every arm scores U_s (module docstring)
    Config = ALBLConfig

    plugin_options = ("arms",)  # Config.arms holds plugin nodes: whoever builds ALBL builds them (graspal.schema)

    def __init__(self, config: Config, arms: Mapping[str, Motivator]) -> None:
        self.config = config
        self.names = list(arms)
        self.arms: list[Motivator] = list(arms.values())
        self.bandit = Exp3(len(self.arms), config.p_min, config.learning_rate)
        self.flops: dict[str, int] = {}  # arm -> FLOPs of its first query (arm_cost=model)
        self.queried: dict[str, list] = {"rows": [], "labels": [], "weights": []}  # x_{i_t}, y_{i_t}, W_t
        self.before: list[int] = []  # f_{τ−1}'s predictions on the queried samples and on the pending x*
        self.pending: dict[str, Any] | None = None  # the last query's arm, p_k, c_k and |L| before it
        self.last = ""  # the arm of the last query (curve.csv's arm column)

    def check(self, network: GraspNetwork) -> None:
        """Refuse, before any work, a network an arm cannot use (MEDO's dropout)."""
        for arm in self.arms:
            check = getattr(arm, "check", None)
            if check is not None:
                check(network)

    def scores(self, network: GraspNetwork, context: QueryContext) -> torch.Tensor:
        """Reward the last query's arm, draw this query's arm, and return that arm's scores of U_s."""
        if context.labelled is None or context.labels is None:
            raise RuntimeError("motivator albl: QueryContext.labelled and .labels (L and its γ) are needed")
        self._reward(network, context)
        k, p = self.bandit.draw(context.generator)
        arm, name = self.arms[k], self.names[k]
        q = self._queried_probability(k, len(context.candidates.index))
        device = context.candidates.index.device
        start = _clock(device)
        if self.config.arm_cost == "model" and name not in self.flops:
            with FlopCounterMode(display=False) as counter:
                scores = arm.scores(network, context)
            self.flops[name] = int(counter.get_total_flops())
        else:
            scores = arm.scores(network, context)
        cost = (_clock(device) - start if self.config.arm_cost == "measured"
                else self.flops[name] / self.config.flops_per_second)
        choice = torch.tensor([int(torch.argmax(scores))], device=device)  # x*, as the query loop takes it
        self.before.append(int(predict(network, _rows(context.candidates, choice), 1).argmax(dim=1)))
        self.pending = {"arm": k, "p": p, "q": q, "cost_s": cost, "labelled": len(context.labelled)}
        self.last = name
        return scores

    def _queried_probability(self, k: int, candidates: int) -> float:
        """q_t(x*) of the arm k's x* among ``candidates`` (module docstring): Σ_j p_j·π_j(x*)."""
        p = self.bandit.probabilities().tolist()
        uniform = [bool(getattr(arm, "uniform", False)) for arm in self.arms]
        return (p[k] * (1.0 / candidates if uniform[k] else 1.0)
                + sum(pj / candidates for j, (pj, u) in enumerate(zip(p, uniform)) if u and j != k))

    def _reward(self, network: GraspNetwork, context: QueryContext) -> None:
        """r = Δ·t/(t + c_k) for the last query (module docstring); Δ on f_τ = ``network`` against f_{τ−1}."""
        pending = self.pending
        if pending is None:
            return
        labelled = context.labelled
        before = self.before
        if len(labelled) > pending["labelled"]:  # x* was answered: the last of L
            self.queried["rows"].append(int(labelled.index[-1]))
            self.queried["labels"].append(int(context.labels[-1]))
            self.queried["weights"].append(1.0 / pending["q"])
        else:  # a live trial that gave no label: nothing learned, nothing to weigh
            before = before[:-1]
        rows = torch.tensor(self.queried["rows"], dtype=torch.long, device=labelled.index.device)
        history = Candidates(labelled.z, labelled.g, labelled.s, rows)
        after = predict(network, history, context.batch_size).argmax(dim=1).cpu()
        labels = torch.tensor(self.queried["labels"], dtype=torch.long)
        weights = torch.tensor(self.queried["weights"], dtype=torch.float64)
        gained = ((after == labels).double() - (torch.tensor(before, dtype=torch.long) == labels).double()) @ weights
        delta = float(gained / weights.sum()) if len(weights) else 0.0
        t = self.config.query_time
        reward = delta if math.isinf(t) else delta * t / (t + pending["cost_s"])
        self.bandit.update(pending["arm"], reward, pending["p"])
        self.before = [int(a) for a in after]

    def notes(self) -> dict[str, str]:
        """What curve.csv records of the last query beside its times: the arm that chose x*."""
        return {"arm": self.last}

    def state_dict(self) -> dict[str, Any]:
        """The bandit's weights and everything its next reward needs, as plain data."""
        return {"bandit": self.bandit.state_dict(), "flops": dict(self.flops),
                "queried": {k: list(v) for k, v in self.queried.items()},
                "before": list(self.before), "pending": self.pending, "last": self.last,
                "arms": {n: arm.state_dict() for n, arm in zip(self.names, self.arms) if hasattr(arm, "state_dict")}}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.bandit.load_state_dict(state["bandit"])
        self.flops = {str(k): int(v) for k, v in state["flops"].items()}
        self.queried = {k: list(v) for k, v in state["queried"].items()}
        self.before = [int(b) for b in state["before"]]
        self.pending = state["pending"]
        self.last = str(state["last"])
        for name, arm in zip(self.names, self.arms):
            if hasattr(arm, "load_state_dict"):
                arm.load_state_dict(state["arms"][name])
