"""ALBL, Active Learning by Learning (Hsu & Lin, AAAI 2015), over 000's motivators, for 000's Q_t.

Each query τ, EXP4.P (graspal.motivators.bandit, eqs. 1, 2, 7) takes every arm's advice over U_s
(``advice="all"``: each configured motivator scores U_s, and its x*_j is its advice) and queries
x_τ ~ q_τ: the drawn arm's x*_j, or with probability p_min a uniform candidate (curve.csv's arm column
then reads ``floor``). All the arms' scoring is in ALBL's CT, selection_s, which the Q_t axis counts.

*The estimate: test-then-train IW-ACC.* Hsu & Lin reward IW-ACC(f, τ) = 1/(nT)·Σ_{t≤τ} W_t·[y_t = f(x_t)],
W_t = 1/q_t(x_t), over the queried samples, f_τ included, which has just been trained on x_τ: an arm is
paid for fixing its own pick. Here each term scores only a network that has not seen its sample, as
prequential (test-then-train) evaluation does (Dawid 1984; Gama et al. 2013): on the sample x_{τ+1},
drawn after the update τ,

    â_{τ+1}(f) = W_{τ+1}·[f(x_{τ+1}) = y_{τ+1}] / |U_s|,    W_{τ+1} = 1/q_{τ+1}(x_{τ+1})         (3)

is unbiased for f's accuracy over U_s, f ∈ {f_τ, f_{τ−1}} fixed before the draw: its mean is
Σ_x q(x)·W(x)·[f(x) = y]/|U_s| = Σ_x [f(x) = y]/|U_s|, q(x) > 0 for every candidate. The query τ's gain is

    ĝ_τ = â_{τ+1}(f_τ) − â_{τ+1}(f_{τ−1}),      unbiased for acc(f_τ) − acc(f_{τ−1}).          (4)

Neither network was trained on x_{τ+1}, and x_τ itself is never scored, so no arm is credited for
what it has just taught. f_{τ−1} is kept as a copy of the weights (in the state), and query τ is paid
two queries later, when y_{τ+1} is known. A query whose sample got no label (a live trial without
one) leaves its predecessor unpaid; the network did not change, so its own gain is 0.

*The reward: a query's share of ALC(Q_t).* A query lifts the curve by its gain g for the rest of the
horizon R and delays every later query by its duration t + c, which at the episode's rate λ (accuracy
per second) costs λ·(t + c)·R: its contribution is R·(g − λ(t + c)), and t is the same for every arm
(Dinkelbach's 1967 form of the rate Σg/Σ(t + c)). EXP4.P's importance-weighted reward of arm j is

    r̂_j = ξ_j(x_τ)·ĝ_τ / q_τ(x_τ) − λ̂·c_j,       E[r̂_j] = g_j − λ̂·c_j,                        (5)

g_j the gain of arm j's advice, c_j its CT as the Q_t axis counts a lone motivator's (its scoring and
argmax, timed as graspal.query.loop times selection_s, measured each query and kept in the state), and

    λ̂ = max(0, Σ ĝ) / Σ (t + (1 − p_min)·Σ_j p_j·c_j)                                          (6)

over the queries paid so far: the estimated gain per second of the episode's queries (0 at t = ∞,
where ALBL plays for Q_A). With every arm run, ALBL's own query takes t + Σ_j c_j whichever arm is
drawn; the reward ranks the arms as each would fare as the lone motivator. The cost is subtracted whatever the gain's sign, so a costly arm's loss is
never shrunk. With ``advice="drawn"`` only the drawn arm runs (ALBL's CT is then about one arm's); the
other arms' advice is unknown and counted as not x_τ, so q_τ(x_τ) is underestimated where arms agree,
W overestimated (biased), and an arm's c_j is its CT when last drawn (0 before).

Every arm scores U_s: an arm that scores all of U (Random, eq. 8) picks from U_s, which, drawn
uniformly, leaves its choice uniform over U. All draws come from ``context.generator``; arms' costs are
wall times, so at finite t two runs of one seed can differ once the bandit weighs them.
"""

from __future__ import annotations

import copy
import dataclasses
from typing import Any, Mapping

import torch

from graspal.core.clock import device_clock
from graspal.core.pool import Candidates
from graspal.motivators.bandit import Exp4
from graspal.motivators.base import Motivator, QueryContext, x_star
from graspal.motivators.common import picked, predict
from graspal.motivators.config import ALBLConfig, FLOOR
from graspal.networks.base import GraspNetwork



def iw_accuracy(right: bool, q: float, candidates: int) -> float:
    """One IW-ACC term of eq. (3): W·[f(x) = y]/|U_s| with W = 1/q(x)."""
    return float(right) / (q * candidates)


@dataclasses.dataclass
class Round:
    """One query τ as its reward needs it: x_τ's ξ_j(x_τ) and q_τ(x_τ), the p_j and c_j it was drawn with."""

    hits: list[float]  # ξ_j(x_τ) of every arm
    q: float  # q_τ(x_τ)
    candidates: int  # |U_s|
    p: list[float]  # p_j at τ
    costs: list[float]  # c_j at τ, seconds
    labelled: int  # |L| before the query: x_τ was answered when L has grown
    after: int | None = None  # f_{τ−1}(x_τ): with ``before``, eq. (4) for query τ−1 on x_τ
    before: int | None = None  # f_{τ−2}(x_τ)


class Rewards:
    """The bandit and its test-then-train rewards, as plain numbers (eqs. 3–6; the bandit 1, 2, 7)."""

    def __init__(self, arms: int, p_min: float, query_time: float) -> None:
        self.bandit = Exp4(arms, p_min)
        self.query_time = query_time
        self.rounds: list[Round] = []  # the last two queries: the older is paid on the newer's sample
        self.gained = 0.0  # Σ ĝ of the queries paid
        self.spent = 0.0  # Σ (t + (1 − p_min)·Σ_j p_j c_j) of the queries paid, seconds

    def rate(self) -> float:
        """λ̂ of eq. (6)."""
        return max(0.0, self.gained) / self.spent if self.spent > 0 else 0.0

    def round(self, hits: list[float], candidates: int, costs: list[float], labelled: int) -> Round:
        """Query τ with the bandit's present p_j (those it was drawn with) and q_τ(x_τ) (eq. 1)."""
        return Round(hits, self.bandit.queried(hits, candidates), candidates, self.bandit.probabilities(),
                     list(costs), labelled)

    def pay(self, query: Round, gain: float) -> None:
        """Credit every arm r̂_j of eq. (5) for ``query`` with its gain ĝ (eq. 4), then λ̂ (eq. 6)."""
        rate = self.rate()
        self.bandit.update([h * gain / query.q - rate * c for h, c in zip(query.hits, query.costs)], query.p)
        self.gained += gain
        self.spent += self.query_time + (1.0 - self.bandit.p_min) * sum(p * c for p, c in zip(query.p, query.costs))

    def settle(self, labelled: int, label: int) -> None:
        """Pay the older round on the newer's sample x (eq. 4) if x was answered (|L| = ``labelled``, y = ``label``)."""
        *older, newest = self.rounds
        if labelled > newest.labelled and older and newest.after is not None:
            q, n = newest.q, newest.candidates
            self.pay(older[0], iw_accuracy(newest.after == label, q, n) - iw_accuracy(newest.before == label, q, n))
        self.rounds = [newest]

    def state_dict(self) -> dict[str, Any]:
        return {"bandit": self.bandit.state_dict(), "rounds": [dataclasses.asdict(r) for r in self.rounds],
                "gained": self.gained, "spent": self.spent}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.bandit.load_state_dict(state["bandit"])
        self.rounds = [Round(**r) for r in state["rounds"]]
        self.gained, self.spent = float(state["gained"]), float(state["spent"])


def _rows(candidates: Candidates, rows: torch.Tensor) -> Candidates:
    """The candidates at positions ``rows``, still indexed lazily into their pool."""
    z_index = None if candidates.z_index is None else candidates.z_index[rows]
    return Candidates(candidates.z, candidates.g, candidates.s, candidates.index[rows], z_index)


class ActiveLearningByLearning:
    """ALBL (Hsu & Lin 2015, Alg. 1) over configured motivators, rewarded by its share of 000's ALC(Q_t)."""

    subset = True  # every arm scores U_s (module docstring)
    Config = ALBLConfig  # its plugin_options: Config.arms holds plugin nodes, built by whoever builds ALBL

    def __init__(self, config: Config, arms: Mapping[str, Motivator]) -> None:
        self.config = config
        self.names = list(arms)
        self.arms: list[Motivator] = list(arms.values())
        self.uniform = [bool(getattr(arm, "uniform", False)) for arm in self.arms]  # ξ_j = 1/|U_s| (Random)
        self.rewards = Rewards(len(self.arms), config.p_min, config.query_time)
        self.costs = [0.0] * len(self.arms)  # c_j: each arm's CT when it last ran, seconds
        self.previous: dict[str, torch.Tensor] | None = None  # f_{τ−1}'s weights while f_τ is queried
        self.model: torch.nn.Module | None = None  # a copy of the network that runs ``previous``
        self.last = ""  # curve.csv's arm column of the last query: an arm's name or FLOOR

    def check(self, network: GraspNetwork) -> None:
        """Refuse, before any work, a network an arm cannot use (MEDO's dropout)."""
        for arm in self.arms:
            check = getattr(arm, "check", None)
            if check is not None:
                check(network)

    def scores(self, network: GraspNetwork, context: QueryContext) -> torch.Tensor:
        """Pay the query two back, draw x_τ from every arm's advice, and return scores whose argmax is x_τ."""
        if context.labelled is None or context.labels is None:
            raise RuntimeError("motivator albl: QueryContext.labelled and .labels (L and its γ) are needed")
        if self.rewards.rounds:
            self.rewards.settle(len(context.labelled), int(context.labels[-1]))
        n = len(context.candidates.index)
        k = self.rewards.bandit.draw(context.generator)
        picks = self._advice(network, context, k)
        x, hits = self.rewards.bandit.choose(k, picks, self.uniform, n, context.generator)
        query = self.rewards.round(hits, n, self.costs, len(context.labelled))
        if self.previous is not None:  # eq. (4)'s two networks on x_τ, before the update τ
            chosen = _rows(context.candidates, torch.tensor([x], device=context.candidates.index.device))
            query.after = int(predict(network, chosen, 1).argmax(dim=1))
            query.before = int(predict(self._previous(network), chosen, 1).argmax(dim=1))
        self.rewards.rounds.append(query)
        self.previous = {key: value.detach().clone() for key, value in network.state_dict().items()}
        self.last = self.names[k] if k < len(self.arms) else FLOOR
        return picked(n, x, context.candidates.index.device)

    def _advice(self, network: GraspNetwork, context: QueryContext, k: int) -> list[int | None]:
        """x*_j of every arm that runs (all, or the drawn k alone), timing each into c_j as selection_s is timed."""
        device = context.candidates.index.device
        picks: list[int | None] = [None] * len(self.arms)
        for j, arm in enumerate(self.arms):
            if self.config.advice == "drawn" and j != k:
                continue
            start = device_clock(device)
            picks[j] = x_star(arm.scores(network, context), len(context.candidates.index), f"albl.arms.{self.names[j]}")
            self.costs[j] = device_clock(device) - start
        return picks

    def _previous(self, network: GraspNetwork) -> torch.nn.Module:
        """A copy of ``network`` holding f_{τ−1}'s weights."""
        if self.model is None:
            self.model = copy.deepcopy(network)
        self.model.load_state_dict(self.previous)
        return self.model

    def notes(self) -> dict[str, str]:
        """What curve.csv records of the last query beside its times: the arm that chose x* (or the floor)."""
        return {"arm": self.last}

    def state_dict(self) -> dict[str, Any]:
        """The bandit, the rounds still to be paid, the arms' costs and f_{τ−1}'s weights."""
        return {"rewards": self.rewards.state_dict(), "costs": list(self.costs), "previous": self.previous,
                "last": self.last,
                "arms": {n: arm.state_dict() for n, arm in zip(self.names, self.arms) if hasattr(arm, "state_dict")}}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.rewards.load_state_dict(state["rewards"])
        self.costs = [float(c) for c in state["costs"]]
        self.previous = state["previous"]
        self.last = str(state["last"])
        for name, arm in zip(self.names, self.arms):
            if hasattr(arm, "load_state_dict"):
                arm.load_state_dict(state["arms"][name])
