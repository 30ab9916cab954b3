"""Takahashi et al. 2018's motivators and the usual pool-based heuristics on any PyTorch classifier, or on
predictions already made: ``score``, ``rank``, ``choose``, and :class:`ActiveLoop` over a labelled/unlabelled
split.

In the manner of baal's heuristics and modAL's query strategies: give a model and the candidates' inputs,
or an (n, K) or (n, K, T) array of predicted probabilities (T: MC-dropout passes or noise draws; any
framework numpy reads), and a motivator; get each candidate's score, the candidates ranked most
informative first, or the k to query next (x* = argmax, Takahashi et al. 2018 eqs. 2–8; equal scores in
an order drawn from ``seed``). numpy in, numpy out; torch in, torch out.

The model maps a batch of inputs to logits (n, K): ``model(x)``, or ``model(x, goals)``, or
``model(x, goals, head_angles)`` where those are given (graspal's own x = (z, g, s)). It may have any
number of classes K ≥ 2 for ME, MEDO, MEIN, R and the heuristics of graspal.motivators.predictions
(BALD, margin, least confidence, variation ratio); EE and Hybrid (eqs. 5–7) look ahead on each of the
two labels γ ∈ {0, 1} and need K = 2. The model's weights and train/eval mode are left as they were.
Bad input is refused with one line (graspal.core.errors.InputError) naming the argument, before any work.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import torch
from torch import nn

from graspal.app.api.arguments import batch, flat, indices, is_torch, out, probabilities_of, seeded
from graspal.app.api.checked import PAPER, checked
from graspal.app.api.named import albl, heuristic_for
from graspal.core.errors import require
from graspal.motivators.albl import ActiveLearningByLearning
from graspal.motivators.base import Motivator, UpdateRule
from graspal.motivators.predictions import HEURISTICS

__all__ = ["score", "rank", "choose", "ActiveLoop", "albl"]



@dataclass
class Scoring:
    """A checked call: how many candidates, whether results go back as numpy, and its scorer."""

    n: int
    numpy: bool
    scores: Callable[[torch.Generator], torch.Tensor]


def scoring(model: Any, inputs: Any, motivator: Any, options: dict[str, Any]) -> Scoring:
    """A model's call (a Module) or predictions' (an array), checked before any work."""
    if isinstance(model, nn.Module):
        query = checked(model, inputs, motivator, **options)
        return Scoring(len(query.x), query.numpy, query.scores)
    require(not callable(model), "model", type(model).__name__,
            "a torch.nn.Module, or predicted probabilities (n, K[, T]) as an array")
    if isinstance(motivator, str) and motivator == "me" and (isinstance(inputs, str) or hasattr(inputs, "scores")):
        motivator, inputs = inputs, None  # rank(predictions, "bald"): predictions take no inputs
    require(inputs is None, "inputs", type(inputs).__name__, "no inputs with predictions (n, K[, T]): they are "
            "scored themselves, score(predictions, motivator); a model is a torch.nn.Module")
    for key in ("goals", "head_angles", "evaluation", "update"):
        require(options[key] is None, key, type(options[key]).__name__, "none with predictions: they are scored "
                "without a model")
    p = probabilities_of(model)
    name = heuristic_for(motivator, p)
    batch(options["k"], len(p), "the candidates")
    return Scoring(len(p), not is_torch(model), lambda generator: HEURISTICS[name].score(p, generator))


def prepared(model: Any, inputs: Any, motivator: Any, *, goals: Any = None, head_angles: Any = None,
             evaluation: Any = None, update: UpdateRule | None = None, batch_size: int = PAPER.batch_size,
             seed: int = 0, k: Any = None) -> tuple[Scoring, torch.Generator]:
    """The checked call of :func:`score`'s arguments (and a batch ``k``) and the generator its ``seed`` starts."""
    generator = seeded(seed)
    options = dict(goals=goals, head_angles=head_angles, evaluation=evaluation, update=update, batch_size=batch_size,
                   k=k)
    return scoring(model, inputs, motivator, options), generator


def order(scores: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
    """Positions by score, highest first; equal scores in a uniformly random order drawn from ``generator``."""
    shuffled = torch.randperm(len(scores), generator=generator)
    ranked = shuffled[torch.sort(scores.detach().cpu()[shuffled], descending=True, stable=True).indices]
    return ranked.to(scores.device)


def score(
    model: Any,
    inputs: Any = None,
    motivator: str | Motivator = "me",
    *,
    goals: Any = None,
    head_angles: Any = None,
    evaluation: Any = None,
    update: UpdateRule | None = None,
    batch_size: int = PAPER.batch_size,
    seed: int = 0,
) -> Any:
    """Each candidate's informativeness (n,): the motivator's score, x* = argmax (eqs. 2–8).

    ``model``: a torch.nn.Module giving logits, with ``inputs`` (n, …), the candidates' x (U_s, or all
    of U for Random); or predicted probabilities (n, K) or (n, K, T), without inputs
    (``score(probabilities, "bald")``). ``goals`` (n, G) and ``head_angles`` (n,) or (n, 1), where given,
    are passed to the model after x. ``motivator``: a name of graspal's motivator config group ("me" eq.
    2, "medo" eq. 3, "mein" eq. 4, "ee" eqs. 5–6, "hybrid" eq. 7, "random" eq. 8, an installed
    plugin's), a heuristic ("bald", "margin", "least_confidence", "variation_ratio";
    graspal.motivators.predictions), or a Motivator instance, e.g. ``MCDropout(MCDropout.Config(passes=10))``.
    ``evaluation``: rows of ``inputs`` forming U_e, over which EE and Hybrid average the future entropy of
    eq. (6) (default: all). ``update``: the look-ahead step of eq. (6) (default: Adam, α = 1e-4, M_G = 1,
    §IV-D). ``seed`` (an integer, numpy's too) fixes dropout masks, noise ε_n, Random's draw and the order
    of ties. numpy in, numpy out; torch in, torch out.
    """
    call, generator = prepared(model, inputs, motivator, goals=goals, head_angles=head_angles, evaluation=evaluation,
                               update=update, batch_size=batch_size, seed=seed)
    return out(call.scores(generator), call.numpy)


def ranked(model: Any, inputs: Any, motivator: Any, k: Any, options: dict[str, Any]) -> tuple[torch.Tensor, bool]:
    """The first ``k`` (all: None) rows, most informative first, ties in the seed's random order."""
    call, generator = prepared(model, inputs, motivator, k=k, **options)
    return order(call.scores(generator), generator)[:k], call.numpy


def rank(model: Any, inputs: Any = None, motivator: str | Motivator = "me", **options: Any) -> Any:
    """Rows (n,), most informative first (baal's ranks): by :func:`score`, descending, equal scores in a
    uniformly random order drawn from ``seed``, so Random (eq. 8) ranks a uniform permutation.
    ``options``: :func:`score`'s."""
    rows, numpy = ranked(model, inputs, motivator, None, options)
    return out(rows, numpy)


def choose(model: Any, inputs: Any = None, motivator: str | Motivator = "me", *, k: int | None = None,
           **options: Any) -> Any:
    """x*, the row to query next (modAL's query): the argmax of :func:`score`, a random one of equal maxima
    (by ``seed``); with ``k``, the batch of the k best rows, ``rank(…)[:k]``. ``options``: :func:`score`'s."""
    rows, numpy = ranked(model, inputs, motivator, 1 if k is None else k, options)
    return int(rows[0]) if k is None else out(rows, numpy)


class ActiveLoop:
    """Pool-based active learning over a labelled/unlabelled split of ``inputs`` (modAL's ActiveLearner
    ``query``/``teach``, baal's ``ActiveLearningDataset.label``).

    ``query(k)`` ranks the unlabelled rows U with the motivator and gives the k to label next (one row,
    an int, without k); ``teach(rows, labels)`` moves them into L with their labels γ. Training the model
    on ``inputs[loop.labelled]`` and ``loop.labels`` between queries is the caller's. Every query draws
    from one generator seeded by ``seed``, so a loop replays by its seed. EE and Hybrid average eq. (6)'s
    future entropy over U_e = U. ALBL (Hsu & Lin 2015; ``"albl"`` or :func:`albl`) runs here: it learns
    from L and its labels across queries, one row per query, paid on the label taught after it.
    ``labelled``/``labels``: an initial L; other arguments as :func:`score`'s.
    """

    def __init__(self, model: nn.Module, inputs: Any, motivator: str | Motivator = "me", *, goals: Any = None,
                 head_angles: Any = None, labelled: Any = (), labels: Any = (), update: UpdateRule | None = None,
                 batch_size: int = PAPER.batch_size, seed: int = 0) -> None:
        require(isinstance(model, nn.Module), "model", type(model).__name__,
                "a torch.nn.Module: the loop scores U with the model as it learns")
        generator = seeded(seed)
        self._call = checked(model, inputs, motivator, goals=goals, head_angles=head_angles, evaluation=None,
                             update=update, batch_size=batch_size, loop=True)
        self._generator = generator
        self._labelled = torch.zeros(0, dtype=torch.long)
        self._labels = torch.zeros(0, dtype=torch.long)
        if len(flat(labelled)) or len(flat(labels)):
            self.teach(labelled, labels, key="labelled")

    @property
    def labelled(self) -> Any:
        """L: rows of ``inputs``, in the order they were taught."""
        return out(self._labelled, self._call.numpy)

    @property
    def labels(self) -> Any:
        """γ of each row of :attr:`labelled`."""
        return out(self._labels, self._call.numpy)

    @property
    def unlabelled(self) -> Any:
        """U: the rows of ``inputs`` not yet taught, ascending."""
        return out(self._unlabelled(), self._call.numpy)

    def _unlabelled(self) -> torch.Tensor:
        free = torch.ones(len(self._call.x), dtype=torch.bool)
        free[self._labelled] = False
        return free.nonzero().flatten()

    def query(self, k: int | None = None) -> Any:
        """The row of U to label next (an int), or with ``k`` the k best rows of U; ties at random."""
        pool = self._unlabelled()
        require(len(pool) > 0, "k", k, "an unlabelled row to query: every row of inputs is labelled")
        size = batch(k, len(pool), "the unlabelled rows")
        one = isinstance(self._call.motivator, ActiveLearningByLearning)
        require(size == 1 or not one, "k", size, "1: ALBL (Hsu & Lin 2015) queries one row at a time")
        scores = self._call.scores(self._generator, rows=pool, evaluation=pool, labelled=self._labelled,
                                   labels=self._labels)
        rows = pool[order(scores, self._generator).cpu()][:size]
        return int(rows[0]) if k is None else out(rows, self._call.numpy)

    def teach(self, rows: Any, labels: Any, *, key: str = "rows") -> None:
        """Move ``rows`` (an int or rows of ``inputs``, unlabelled) into L with their ``labels`` γ ∈ 0..K−1."""
        rows = indices(rows, len(self._call.x), key)
        free = set(self._unlabelled().tolist())
        taught = [r for r in rows.tolist() if r not in free]
        require(len(rows) > 0 and not taught and len(set(rows.tolist())) == len(rows), key, rows.tolist(),
                f"distinct unlabelled rows of inputs (taught already: {sorted(set(taught))})")
        gamma = flat(labels)
        k = self._call.classes
        ok = len(gamma) == len(rows) and (np.issubdtype(gamma.dtype, np.integer) or gamma.dtype == bool)
        require(ok and bool(((gamma >= 0) & (gamma < k)).all()), "labels", gamma.tolist(),
                f"{len(rows)} integer label(s) γ in 0..{k - 1}, one per row")
        self._labelled = torch.cat([self._labelled, rows])
        self._labels = torch.cat([self._labels, torch.as_tensor(gamma.astype(np.int64))])
