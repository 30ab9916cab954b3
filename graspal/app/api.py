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

import numbers
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import torch
from torch import nn
from torch.utils.data import Dataset, TensorDataset

from graspal.app.plugins import plugin_options
from graspal.app.schema import build, option_node
from graspal.core.errors import ConfigError, require
from graspal.core.pool import Candidates
from graspal.motivators.albl import ActiveLearningByLearning
from graspal.motivators.base import Motivator, QueryContext, UpdateRule
from graspal.motivators.entropy import InputNoise, MCDropout
from graspal.motivators.expected_error import ExpectedError, Hybrid
from graspal.motivators.predictions import HEURISTICS, ON_NETWORKS, OnProbabilities
from graspal.networks.base import kept_mode
from graspal.query.config import QueryConfig

GROUP = "motivator"  # the config group whose names ``motivator=`` takes ("me", "medo", …, a plugin's own)
DROPOUT = (nn.Dropout, nn.Dropout1d, nn.Dropout2d, nn.Dropout3d, nn.AlphaDropout, nn.FeatureAlphaDropout)
TWO_CLASSES = (ExpectedError, Hybrid)  # eqs. (5)–(7): Σ and max over γ ∈ {0, 1}, a look-ahead per label
PAPER = QueryConfig()  # Takahashi et al. 2018 §IV-B, §IV-D: B = 128, Adam at 1e-4, M_G = 1
ALBL = "graspal.motivators.albl.ActiveLearningByLearning"
SUM_TOLERANCE = 1e-3  # how far a row of predicted probabilities may sum from 1 (float16 rounding)


class Classifier(nn.Module):
    """A user's classifier as graspal's GraspNetwork: the trunk flattens x, the head is the model.

    Dropout masks come from the motivator's generator (the global RNG is forked and seeded from it), so
    the same ``seed`` gives the same scores. In training mode only the dropout layers are active (MC
    dropout, eq. 3); batch norm and every other layer stay in eval mode.
    """

    def __init__(self, model: nn.Module, shape: torch.Size, extras: int) -> None:
        super().__init__()
        self.model = model
        self.shape = shape  # one candidate's input shape
        self.extras = extras  # how many of (goals, head_angles) the model takes after x
        self.has_dropout = any(isinstance(m, DROPOUT) for m in model.modules())

    def trunk(self, z: torch.Tensor) -> torch.Tensor:
        return z.flatten(1)

    def head(self, features: torch.Tensor, g: torch.Tensor, s: torch.Tensor,
             generator: torch.Generator | None = None) -> torch.Tensor:
        args = (features.reshape(-1, *self.shape), g, s)[:1 + self.extras]
        if generator is None:
            return self.model(*args)
        seed = int(torch.randint(2**62, (1,), generator=generator, device=generator.device))
        with torch.random.fork_rng(devices=[features.device] if features.is_cuda else []):
            torch.manual_seed(seed)
            return self.model(*args)

    def forward(self, z: torch.Tensor, g: torch.Tensor, s: torch.Tensor,
                generator: torch.Generator | None = None) -> torch.Tensor:
        return self.head(self.trunk(z), g, s, generator)

    def train(self, mode: bool = True) -> "Classifier":
        self.training = mode
        for module in self.model.modules():
            module.training = mode and isinstance(module, DROPOUT)
        return self


def motivator_names() -> list[str]:
    """Every name ``motivator=`` takes: the config group's (graspal's and installed plugins') and the heuristics'."""
    return sorted({o.name for o in plugin_options() if o.group == GROUP} | set(ON_NETWORKS))


def motivator_named(name: str) -> Motivator:
    """The motivator ``name`` builds with its defaults (e.g. "medo": N = 30 passes; "bald": T = 30)."""
    for option in plugin_options():
        if option.group == GROUP and option.name == name:
            return build(option_node(option), GROUP)
    if name in ON_NETWORKS:
        return ON_NETWORKS[name]()
    raise ConfigError(f"{GROUP}={name!r}: expected one of {', '.join(motivator_names())}, or a Motivator instance")


def resolve(motivator: Any) -> tuple[str, Motivator]:
    """(its name in messages, the motivator) of a name or a Motivator instance."""
    if isinstance(motivator, str):
        return motivator, motivator_named(motivator)
    require(callable(getattr(motivator, "scores", None)) and hasattr(motivator, "subset"), GROUP, motivator,
            f"one of {', '.join(motivator_names())}, or a Motivator instance (subset, scores(network, context))")
    return type(motivator).__name__, motivator


def albl(*arms: str, **options: Any) -> ActiveLearningByLearning:
    """ALBL (Hsu & Lin 2015) over the motivators named ``arms`` (default: ME, MEDO, MEIN, Hybrid, Random),
    for :class:`ActiveLoop`. ``options``: ALBL's (query_time, p_min, advice; graspal.motivators.config.ALBLConfig)."""
    return build({"_target_": ALBL, "arms": {name: arm_node(name) for name in arms}, **options}, GROUP)


def arm_node(name: str) -> dict[str, Any]:
    """The plugin node of the motivator ``name``, as ALBL's arms are given."""
    for option in plugin_options():
        if option.group == GROUP and option.name == name and option.target != ALBL:
            return option_node(option)
    names = ", ".join(n for n in motivator_names() if n != "albl")
    require(name in ON_NETWORKS, "arms", name, f"motivator names: {names}")
    return {"_target_": f"{ON_NETWORKS[name].__module__}.{ON_NETWORKS[name].__qualname__}"}


def integer(value: Any, key: str, low: int, expected: str) -> int:
    """``value`` as an int ≥ ``low`` (Python's or numpy's integers, never bool), else refused."""
    ok = isinstance(value, numbers.Integral) and not isinstance(value, bool) and low <= int(value) < 2**63
    require(ok, key, value, expected)
    return int(value)


def is_torch(value: Any) -> bool:
    """Whether results go back as torch tensors: torch in, torch out; anything else gets numpy."""
    return isinstance(value, (torch.Tensor, TensorDataset))


def as_tensor(value: Any, key: str) -> torch.Tensor:
    """``value`` as float32: a tensor, a TensorDataset's first tensor, or anything numpy reads (lists, JAX…)."""
    if isinstance(value, TensorDataset):
        value = value.tensors[0]
    require(not isinstance(value, Dataset), key, type(value).__name__,
            "a tensor or an array (n, …), or a TensorDataset (stack a Dataset's inputs first)")
    if not isinstance(value, torch.Tensor):
        try:
            value = torch.from_numpy(np.asarray(value))
        except (TypeError, ValueError, RuntimeError) as err:
            raise ConfigError(f"{key}={type(value).__name__}: expected an array of numbers "
                              f"({first_line(err)})") from None
    require(not value.dtype.is_complex, key, str(value.dtype), "real numbers")
    return value.detach().to(torch.float32)


def first_line(err: BaseException) -> str:
    return (str(err).strip().splitlines() or [type(err).__name__])[0]


def require_finite(t: torch.Tensor, key: str) -> None:
    """Refuse a non-finite (NaN, ±inf) row of ``t``, naming the first of them."""
    bad = ~torch.isfinite(t.reshape(len(t), -1))
    rows = bad.any(dim=1).nonzero().flatten().tolist()
    if rows:
        value = float(t.reshape(len(t), -1)[rows[0]][bad[rows[0]]][0])
        require(False, f"{key}[{rows[0]}]", value, f"finite numbers in every row ({len(rows)} row(s) are not; "
                "replace missing values first, e.g. with torch.nan_to_num)")


def rows_of(value: Any, n: int, key: str) -> torch.Tensor:
    """Per-candidate values (n, width): (n,) becomes (n, 1); finite."""
    t = as_tensor(value, key)
    t = t.reshape(-1, 1) if t.ndim == 1 else t
    require(t.ndim == 2 and len(t) == n, key, tuple(t.shape), f"({n}, width): one row per candidate")
    require_finite(t, key)
    return t


def flat(value: Any) -> np.ndarray:
    """A sequence, array or tensor (an int too) as a 1-D numpy array."""
    return np.asarray(value.cpu() if isinstance(value, torch.Tensor) else value).reshape(-1)


def indices(value: Any, n: int, key: str) -> torch.Tensor:
    """Rows of a pool of n (a sequence, array or tensor of integers), as a long tensor."""
    array = flat(value)
    ok = array.size == 0 or (np.issubdtype(array.dtype, np.integer) and bool(((array >= 0) & (array < n)).all()))
    require(ok, key, array.tolist(), f"rows of inputs (integers 0 to {n - 1})")
    return torch.as_tensor(array.astype(np.int64))


def pool(inputs: Any, goals: Any, head_angles: Any,
         evaluation: Any) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """Checked (x, g, s, U_e's rows); absent goals and head angles are (n, 0)."""
    x = as_tensor(inputs, "inputs")
    require(x.ndim >= 2 and len(x) > 0, "inputs", tuple(x.shape),
            "(n, …): one row per candidate, n ≥ 1, each of at least one number (one candidate: inputs[None])")
    require_finite(x, "inputs")
    n = len(x)
    require(head_angles is None or goals is not None, "goals", None, "goals with head_angles: the model is called "
            "as model(x, goals, head_angles)")
    g = rows_of(goals, n, "goals") if goals is not None else torch.zeros(n, 0)
    s = rows_of(head_angles, n, "head_angles") if head_angles is not None else torch.zeros(n, 0)
    rows = torch.arange(n) if evaluation is None else indices(evaluation, n, "evaluation")
    require(len(rows) > 0, "evaluation", [], f"rows of inputs (0 to {n - 1}) forming U_e")
    return x, g, s, rows


def parts(name: str, motivator: Motivator) -> list[tuple[str, Motivator]]:
    """The motivator and, for ALBL, each of its arms, with the name each goes by in messages."""
    arms = zip(motivator.names, motivator.arms) if isinstance(motivator, ActiveLearningByLearning) else ()
    return [(name, motivator), *((f"{name}.arms.{arm}", m) for arm, m in arms)]


def dropout_use(motivator: Motivator) -> str | None:
    """What the motivator does with dropout masks, if it needs them (MEDO, eq. 3; T > 1 passes of a heuristic)."""
    if isinstance(motivator, MCDropout):
        return "MEDO (Takahashi et al. 2018 eq. 3) averages entropy over dropout masks"
    if isinstance(motivator, OnProbabilities) and motivator.needs_dropout:
        return f"{motivator.heuristic} compares {motivator.config.passes} passes' dropout masks"
    return None


def refuse_unusable(motivator: list[tuple[str, Motivator]], network: Classifier, g: torch.Tensor,
                    given_goals: bool) -> None:
    """Refuse, before the model runs, what a motivator's equation cannot use: MEIN without goals of its
    r_i's width (eq. 4), dropout masks without dropout (MEDO, eq. 3; BALD…), and a plugin's own ``check``."""
    for name, part in motivator:
        if isinstance(part, InputNoise):
            width = len(part.config.radius)
            require(g.shape[1] == width, "goals", tuple(g.shape) if given_goals else None,
                    f"({len(g)}, {width}): MEIN (Takahashi et al. 2018 eq. 4; {GROUP} {name}) adds noise ε_i ~ "
                    f"U(0, r_i) to each of the goals' {width} elements")
        use = dropout_use(part)
        require(use is None or network.has_dropout, "model", type(network.model).__name__,
                f"a model with a dropout layer (torch.nn.Dropout…): {use}; add one or choose another motivator")
    check = getattr(motivator[0][1], "check", None)
    if check is not None:
        check(network)


def require_float32(model: nn.Module) -> None:
    """The motivators compute in float32: refuse a .half() or .double() model before it runs."""
    dtypes = sorted({str(t.dtype) for t in [*model.parameters(), *model.buffers()] if t.is_floating_point()})
    require(dtypes in ([], ["torch.float32"]), "model", type(model).__name__,
            f"float32 parameters, not {', '.join(dtypes)}: the motivators compute in float32 (call model.float())")


def probe(network: Classifier, row: tuple[torch.Tensor, ...], shape: tuple[int, ...]) -> torch.Tensor:
    """The logits of one candidate, the only forward before scoring; the model's own error in one line."""
    call = f"model({', '.join(['inputs[:1]', 'goals[:1]', 'head_angles[:1]'][:1 + network.extras])})"
    with kept_mode(network), torch.no_grad():
        network.eval()
        try:
            out = network(*row)
        except Exception as err:  # the user's model: whatever it raises, the inputs it was given are named
            raise ConfigError(f"inputs={shape}: expected rows the model takes; {call} raised "
                              f"{type(err).__name__}: {first_line(err)}") from None
    require(isinstance(out, torch.Tensor), "model", type(network.model).__name__,
            f"a model whose forward returns logits (n, K) as one tensor, not a {type(out).__name__} (wrap it in a "
            "module that returns the logits)")
    return out


def check_classes(motivator: list[tuple[str, Motivator]], network: Classifier, row: tuple[torch.Tensor, ...],
                  shape: tuple[int, ...]) -> int:
    """K from the logits of one candidate: refused unless K ≥ 2, logits (not probabilities), and K = 2
    for EE and Hybrid (eqs. 5–7)."""
    logits = probe(network, row, shape)
    require(logits.ndim == 2 and logits.shape[0] == 1 and logits.shape[1] >= 2, "model", tuple(logits.shape),
            "logits (n, K) over K ≥ 2 classes for n candidates")
    probabilities = bool((logits >= 0).all()) and abs(float(logits.sum()) - 1) < 1e-5
    require(not probabilities, "model", type(network.model).__name__,
            "logits, not probabilities: its output on inputs[0] sums to 1 (a Softmax at the end?); drop the "
            "Softmax, or score the probabilities themselves: score(probabilities, motivator)")
    k = int(logits.shape[1])
    for name, part in motivator:
        require(k == 2 or not isinstance(part, TWO_CLASSES), GROUP, name,
                f"a motivator for K = {k} classes: {type(part).__name__} (Takahashi et al. 2018 eqs. 5–7) looks "
                "ahead on each of the two labels γ ∈ {0, 1}; use ME, MEDO, MEIN, Random or a heuristic (bald…)")
    return k


@dataclass
class Checked:
    """A model, its pool and its motivator, checked, on the model's device: what is scored."""

    name: str
    motivator: Motivator
    network: Classifier
    x: torch.Tensor
    g: torch.Tensor
    s: torch.Tensor
    evaluation: torch.Tensor  # U_e's rows
    classes: int  # K
    update: UpdateRule
    batch_size: int
    numpy: bool  # the results go back as numpy arrays

    def candidates(self, rows: torch.Tensor) -> Candidates:
        return Candidates(self.x, self.g, self.s, rows.to(self.x.device))

    def scores(self, generator: torch.Generator, rows: torch.Tensor | None = None,
               evaluation: torch.Tensor | None = None, labelled: torch.Tensor | None = None,
               labels: torch.Tensor | None = None) -> torch.Tensor:
        """The motivator's scores of ``rows`` (default: all), U_e = ``evaluation`` (default: the call's),
        L = ``labelled`` with ``labels`` where the loop has them; refused unless one finite score per row."""
        rows = torch.arange(len(self.x)) if rows is None else rows
        context = QueryContext(
            candidates=self.candidates(rows),
            evaluation=self.candidates(self.evaluation if evaluation is None else evaluation),
            update=self.update, batch_size=self.batch_size, generator=generator,
            labelled=None if labelled is None else self.candidates(labelled),
            labels=None if labels is None else labels.to(self.x.device),
        )
        scores = self.motivator.scores(self.network, context)
        require(isinstance(scores, torch.Tensor) and tuple(scores.shape) == (len(rows),), GROUP, self.name,
                f"a motivator giving one score per candidate, ({len(rows)},), not {getattr(scores, 'shape', scores)}")
        bad = (~torch.isfinite(scores)).nonzero().flatten().tolist()
        require(not bad, "model", type(self.network.model).__name__, "finite logits on finite inputs: "
                f"{len(bad)} score(s) are not finite, the first of inputs[{int(rows[bad[0]]) if bad else 0}]")
        return scores


def checked(model: nn.Module, inputs: Any, motivator: Any, *, goals: Any, head_angles: Any, evaluation: Any,
            update: UpdateRule | None, batch_size: Any, k: Any = None, loop: bool = False) -> Checked:
    """Every input of a model's call checked, in one line each, before the one probe forward and any scoring:
    ``k`` a batch of the candidates; ALBL only in a ``loop`` (:class:`ActiveLoop`), which has L's labels."""
    name, motivator = resolve(motivator)
    require(loop or not isinstance(motivator, ActiveLearningByLearning), GROUP, name,
            "a motivator that needs no labels: ALBL (Hsu & Lin 2015) learns from L and its labels across "
            "queries; query it through graspal.ActiveLoop(model, inputs, 'albl')")
    batch_size = integer(batch_size, "batch_size", 1, "a positive number B of candidates per forward")
    require_float32(model)
    x, g, s, rows = pool(inputs, goals, head_angles, evaluation)
    batch(k, len(x), "the candidates")
    network = Classifier(model, x.shape[1:], (goals is not None) + (head_angles is not None))
    motivators = parts(name, motivator)
    refuse_unusable(motivators, network, g, given_goals=goals is not None)
    device = next((p.device for p in model.parameters()), torch.device("cpu"))
    x, g, s, rows = x.to(device), g.to(device), s.to(device), rows.to(device)
    classes = check_classes(motivators, network, (x[:1], g[:1], s[:1]), tuple(x.shape))
    return Checked(name, motivator, network, x, g, s, rows, classes,
                   update or UpdateRule(PAPER.optimizer, PAPER.lr, PAPER.lookahead_steps), batch_size,
                   numpy=not is_torch(inputs))


def probabilities_of(predictions: Any) -> torch.Tensor:
    """Checked predictions (n, K[, T]) as P (n, K, T): finite, ≥ 0, each pass's row summing to 1."""
    p = as_tensor(predictions, "predictions")
    require(p.ndim in (2, 3) and p.numel() > 0 and p.shape[1] >= 2, "predictions", tuple(p.shape),
            "probabilities (n, K) or (n, K, T): n ≥ 1 candidates, K ≥ 2 classes on axis 1, T ≥ 1 passes")
    p = p[..., None] if p.ndim == 2 else p
    require_finite(p, "predictions")
    sums = p.sum(dim=1)
    bad = ((p < 0).any(dim=1) | ((sums - 1).abs() > SUM_TOLERANCE)).nonzero().tolist()  # (row, pass) pairs
    row, t = bad[0] if bad else (0, 0)
    require(not bad, f"predictions[{row}]", round(float(sums[row, t]), 6), "probabilities over the K classes of "
            "axis 1, each ≥ 0 and summing to 1 (logits? apply softmax first)")
    return p


def heuristic_for(motivator: Any, p: torch.Tensor) -> str:
    """The name of the heuristic that scores ``p`` alone, refusing those that need the model."""
    names = ", ".join(sorted(HEURISTICS))
    label = motivator if isinstance(motivator, str) else type(motivator).__name__
    require(isinstance(motivator, str) and motivator in HEURISTICS, GROUP, label,
            f"a heuristic of predictions alone ({names}): EE, Hybrid (Takahashi et al. 2018 eqs. 5–7), ALBL and "
            "Motivator instances need the model: score(model, inputs, motivator)")
    draws = HEURISTICS[motivator].draws
    require(p.shape[2] >= draws, "predictions", tuple(p.shape),
            f"(n, K, T) with T ≥ {draws} passes: {motivator} compares the predictions of several passes")
    return motivator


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


def batch(k: Any, n: int, what: str) -> int:
    """A batch size k ∈ 1..n of ``what`` (None: 1), else refused."""
    size = integer(1 if k is None else k, "k", 1, f"a batch size k in 1..{n} ({what})")
    require(size <= n, "k", size, f"a batch size k in 1..{n} ({what})")
    return size


def seeded(seed: Any) -> torch.Generator:
    return torch.Generator().manual_seed(integer(seed, "seed", 0, "an integer seed in 0..2**63 - 1"))


def out(t: torch.Tensor, numpy: bool) -> Any:
    return t.detach().cpu().numpy() if numpy else t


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
