"""A user's model, its pool and its motivator checked together before any scoring: what each motivator's
equation needs of the model (Takahashi et al. 2018 eqs. 3–7), one probe forward for K, then :class:`Checked`,
what is scored."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import torch
from torch import nn

from graspal.app.api.arguments import batch, first_line, integer, is_torch, pool
from graspal.app.api.named import GROUP, resolve
from graspal.core.errors import ConfigError, require
from graspal.core.pool import Candidates
from graspal.motivators.albl import ActiveLearningByLearning
from graspal.motivators.base import Motivator, QueryContext, UpdateRule
from graspal.motivators.entropy import InputNoise, MCDropout
from graspal.motivators.expected_error import ExpectedError, Hybrid
from graspal.motivators.predictions import OnProbabilities
from graspal.networks.base import kept_mode
from graspal.query.config import QueryConfig

DROPOUT = (nn.Dropout, nn.Dropout1d, nn.Dropout2d, nn.Dropout3d, nn.AlphaDropout, nn.FeatureAlphaDropout)
TWO_CLASSES = (ExpectedError, Hybrid)  # eqs. (5)–(7): Σ and max over γ ∈ {0, 1}, a look-ahead per label
PAPER = QueryConfig()  # Takahashi et al. 2018 §IV-B, §IV-D: B = 128, Adam at 1e-4, M_G = 1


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
