"""The API on predictions already made and the heuristics beside the motivators, checked against baal's and
modAL's formulas on the same arrays; batches with random ties; ActiveLoop, ALBL through it."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from torch import nn

from graspal import ActiveLoop, albl, choose, rank, score
from graspal.core.errors import InputError

RNG = np.random.default_rng(7)
P3 = RNG.dirichlet(np.full(4, 0.7), size=(40, 6)).transpose(0, 2, 1)  # (n, K, T): 40 candidates, 4 classes, 6 passes
P2 = P3[..., 0]  # (n, K): one pass


def entropy(p: np.ndarray) -> np.ndarray:
    return -np.sum(np.where(p > 0, p * np.log(np.where(p > 0, p, 1)), 0), axis=1)


def variation_ratio(p: np.ndarray) -> np.ndarray:
    """Freeman 1965 as Gal et al. 2017 write it: 1 − (passes voting the modal class)/T, row by row."""
    return np.array([1 - np.bincount(row.argmax(axis=0)).max() / p.shape[2] for row in p])


def baal():
    return pytest.importorskip("baal.active.heuristics", reason="baal is in the test extra")


@pytest.mark.parametrize("p", [P3, P2], ids=["n-K-T", "n-K"])
def test_entropy_margin_and_least_confidence_are_baals_on_the_same_array(p: np.ndarray) -> None:
    heuristics = baal()
    pairs = [("me", heuristics.Entropy(), lambda u: u), ("margin", heuristics.Margin(), lambda u: 1 - u),
             ("least_confidence", heuristics.Certainty(), lambda u: 1 - u)]  # baal ranks margin, certainty lowest first
    for name, heuristic, ours in pairs:
        ranks, uncertainties = heuristic.get_ranks(p)
        assert np.allclose(score(p, name), ours(uncertainties), atol=1e-5), name
        assert rank(p, name).tolist() == ranks.tolist(), name


def test_bald_and_mean_entropy_are_baals_on_the_same_array() -> None:
    heuristics = baal()
    ranks, bald = heuristics.BALD().get_ranks(P3)
    assert np.allclose(score(P3, "bald"), bald, atol=1e-5) and rank(P3, "bald").tolist() == ranks.tolist()
    # MEDO's (1/T) Σ_t H[P_t] (Takahashi et al. 2018 eq. 3) is baal's entropy of the mean less its BALD
    assert np.allclose(score(P3, "medo"), heuristics.Entropy().get_uncertainties(P3) - bald, atol=1e-5)


def test_textbook_formulas_modal_and_gal_write_on_the_same_array() -> None:
    """modAL's classifier_uncertainty 1 − max p and classifier_margin p_(1) − p_(2) of the mean prediction;
    the variation ratio of Gal et al. 2017; ME of eq. (2), MEIN's mean entropy of eq. (4)."""
    mean = P3.mean(axis=2)
    top = np.sort(mean, axis=1)
    assert np.allclose(score(P3, "least_confidence"), 1 - mean.max(axis=1), atol=1e-6)
    assert np.allclose(score(P3, "margin"), 1 - (top[:, -1] - top[:, -2]), atol=1e-6)
    assert np.allclose(score(P3, "variation_ratio"), variation_ratio(P3), atol=1e-6)
    assert np.array_equal(score(P3, "variance_ratio"), score(P3, "variation_ratio"))
    assert np.allclose(score(P3, "me"), entropy(mean), atol=1e-5)
    assert np.allclose(score(P3, "mein"), entropy(P3).mean(axis=1), atol=1e-5)


def test_any_framework_in_and_its_own_kind_out() -> None:
    as_list, as_torch = P3.tolist(), torch.tensor(P3, dtype=torch.float64)
    expected = score(P3, "bald")
    assert isinstance(score(as_list, "bald"), np.ndarray) and np.allclose(score(as_list, "bald"), expected)
    assert isinstance(score(as_torch, "bald"), torch.Tensor) and np.allclose(score(as_torch, "bald").numpy(), expected)
    assert isinstance(choose(P3, "bald"), int) and choose(P3, motivator="bald") == int(np.argmax(expected))


def test_a_model_scores_what_its_probabilities_score() -> None:
    """On a model, a heuristic scores softmax(model(x)): margin in eval mode; BALD over masks that drop
    nothing (Dropout(0)) is 0, as on T equal passes."""
    torch.manual_seed(0)
    model = nn.Sequential(nn.Linear(5, 16), nn.ReLU(), nn.Dropout(0.0), nn.Linear(16, 3))
    x = np.random.default_rng(0).random((30, 5), dtype=np.float32)
    with torch.no_grad():
        p = torch.softmax(model(torch.from_numpy(x)), dim=1).numpy()
    for name in ("me", "margin", "least_confidence"):
        assert np.allclose(score(model, x, name), score(p, name), atol=1e-6), name
    assert np.abs(score(model, x, "bald")).max() < 1e-6 and np.abs(score(model, x, "variation_ratio")).max() == 0
    model[2].p = 0.5
    bald = score(model, x, "bald", seed=1)
    assert bald.min() >= -1e-6 and bald.max() > 0.01 and np.array_equal(bald, score(model, x, "bald", seed=1))


@pytest.mark.parametrize("call, message", [
    (lambda: score(P3, "ee"), r"motivator='ee': expected a heuristic of predictions alone \(bald, .*need the model"),
    (lambda: score(P3, "albl"), r"motivator='albl': expected a heuristic of predictions alone"),
    (lambda: score(P2, "bald"), r"predictions=\(40, 4, 1\): expected \(n, K, T\) with T ≥ 2 passes: bald"),
    (lambda: score(P2, "variation_ratio"), r"predictions=\(40, 4, 1\): expected \(n, K, T\) with T ≥ 2"),
    (lambda: score(P3 * 2, "me"), r"predictions\[0\]=2.0: expected probabilities over the K classes .*softmax"),
    (lambda: score(np.log(P3), "me"), r"predictions\[0\]=-?\d.*: expected probabilities"),
    (lambda: score(np.where(np.arange(40)[:, None, None] == 5, np.nan, P3), "me"), r"predictions\[5\]=nan"),
    (lambda: score(P3[:, :1], "me"), r"predictions=\(40, 1, 6\): expected probabilities \(n, K\) or \(n, K, T\)"),
    (lambda: score(P3, np.zeros(3)), r"inputs='ndarray': expected no inputs with predictions"),
    (lambda: score(P3, goals=np.zeros((40, 7))), r"goals='ndarray': expected none with predictions"),
    (lambda: score(np.array(["a", "b"]), "me"), r"predictions=ndarray: expected an array of numbers"),
    (lambda: choose(P3, "me", k=41), r"k=41: expected a batch size k in 1..40"),
])
def test_bad_predictions_are_refused_in_one_line(call, message: str) -> None:
    with pytest.raises(InputError, match=message) as err:
        call()
    assert "\n" not in str(err.value)


def test_choose_k_breaks_ties_at_random_by_seed_and_never_across_scores() -> None:
    p = np.tile([[0.5, 0.5]], (12, 1))
    p[[2, 7]] = [0.9, 0.1]  # two rows less uncertain: last whatever the seed
    batches = [tuple(choose(p, "least_confidence", k=10, seed=seed)) for seed in range(20)]
    assert len(set(batches)) > 1 and batches[0] == tuple(choose(p, "least_confidence", k=10, seed=0))
    assert all(set(b) == set(range(12)) - {2, 7} for b in batches)
    assert set(rank(p, "least_confidence", seed=3)[10:]) == {2, 7}
    assert len({choose(p, "me", seed=seed) for seed in range(20)}) > 3  # choose alone: a random one of the maxima


class Net(nn.Module):
    """K classes over 6 features, with dropout."""

    def __init__(self, classes: int) -> None:
        super().__init__()
        torch.manual_seed(classes)
        self.net = nn.Sequential(nn.Linear(6, 16), nn.ReLU(), nn.Dropout(0.3), nn.Linear(16, classes))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x)


POOL = np.random.default_rng(3).random((25, 6), dtype=np.float32)


def test_active_loop_queries_u_only_and_teach_moves_rows_into_l() -> None:
    model = Net(3)
    loop = ActiveLoop(model, POOL, "margin", labelled=[0, 1], labels=[2, 0], seed=0)
    first = loop.query()
    u = np.setdiff1d(np.arange(25), [0, 1])
    assert first == int(u[choose(model, POOL[u], "margin")])  # the best of U, in the pool's rows
    batch = loop.query(4)
    assert isinstance(batch, np.ndarray) and batch[0] == first and not set(batch) & {0, 1}
    loop.teach(batch, [0, 1, 2, 1])
    assert loop.labelled.tolist() == [0, 1, *batch.tolist()] and loop.labels.tolist() == [2, 0, 0, 1, 2, 1]
    assert len(loop.unlabelled) == 19 and not set(loop.query(19)) & set(loop.labelled.tolist())

    def queries(seed: int) -> list[list[int]]:
        loop = ActiveLoop(model, POOL, "bald", seed=seed)
        return [loop.query(3).tolist() for _ in range(2)]

    assert queries(5) == queries(5)  # a loop replays by its seed


@pytest.mark.parametrize("act, message", [
    (lambda loop: loop.teach([3], [0]), r"rows=\[3\]: expected distinct unlabelled rows of inputs \(taught already: "
                                        r"\[3\]\)"),
    (lambda loop: loop.teach([4, 4], [0, 0]), r"rows=\[4, 4\]: expected distinct unlabelled rows"),
    (lambda loop: loop.teach([25], [0]), r"rows=\[25\]: expected rows of inputs \(integers 0 to 24\)"),
    (lambda loop: loop.teach([4], [3]), r"labels=\[3\]: expected 1 integer label\(s\) γ in 0..2"),
    (lambda loop: loop.teach([4, 5], [1]), r"labels=\[1\]: expected 2 integer label\(s\)"),
    (lambda loop: loop.teach([4], [0.5]), r"labels=\[0.5\]: expected 1 integer label"),
    (lambda loop: loop.query(25), r"k=25: expected a batch size k in 1..24 \(the unlabelled rows\)"),
    (lambda loop: ActiveLoop(Net(3), POOL, labelled=[1], labels=[]), r"labels=\[\]: expected 1 integer label"),
    (lambda loop: ActiveLoop(Net(3), POOL, "albl"), r"goals=None: expected \(25, 7\): MEIN .*motivator albl.arms.mein"),
    (lambda loop: ActiveLoop(Net(3), POOL, albl("me", "hybrid")),
     r"motivator='ActiveLearningByLearning.arms.hybrid': expected a motivator for K = 3 classes"),
    (lambda loop: albl("me", "nope"), r"arms='nope': expected motivator names: bald, ee"),
    (lambda loop: ActiveLoop(Net(2), POOL, albl("me", "random")).query(2), r"k=2: expected 1: ALBL"),
])
def test_the_loop_refuses_bad_teaching_in_one_line(act, message: str) -> None:
    loop = ActiveLoop(Net(3), POOL, "me", labelled=[3], labels=[1])
    with pytest.raises(InputError, match=message) as err:
        act(loop)
    assert "\n" not in str(err.value) and loop.labelled.tolist() == [3]  # nothing taught is lost


def test_albl_runs_through_the_loop_on_l_and_its_labels() -> None:
    """ALBL (Hsu & Lin 2015) over ME, margin, BALD and Random: each query one row of U by one arm (or its
    floor), and the bandit paid once labels arrive (its spent time grows only in Rewards.pay)."""
    model = Net(2)
    motivator = albl("me", "margin", "bald", "random", query_time=1.0)
    loop = ActiveLoop(model, torch.from_numpy(POOL), motivator, labelled=[0, 1], labels=[0, 1], seed=2)
    arms = []
    for _ in range(5):
        row = loop.query()
        assert isinstance(row, int) and row in loop.unlabelled.tolist()
        arms.append(motivator.last)
        loop.teach([row], [row % 2])
    assert set(arms) <= {"me", "margin", "bald", "random", "floor"} and isinstance(loop.labelled, torch.Tensor)
    assert motivator.rewards.spent > 0  # queries were paid on the labels taught after them
