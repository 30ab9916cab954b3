"""Takahashi et al. 2018's motivators on any PyTorch classifier and pool: ``score``, ``rank``, ``choose``.

In the manner of baal's heuristics and modAL's query strategies: give a model, the candidates' inputs
and a motivator; get each candidate's score, the candidates ranked most informative first, or the one
to query next, x* = argmax (Takahashi et al. 2018 eqs. 2–8; ties: the lowest row, as graspal's query
stage takes them).

The model maps a batch of inputs to logits (n, K): ``model(x)``, or ``model(x, goals)``, or
``model(x, goals, head_angles)`` where those are given (graspal's own x = (z, g, s)). It may have any
number of classes K ≥ 2 for ME, MEDO, MEIN and R (eqs. 2–4, 8: entropies and draws over any label set
Γ); EE and Hybrid (eqs. 5–7) look ahead on each of the two labels γ ∈ {0, 1} and need K = 2. The
model's weights and train/eval mode are left as they were.
"""

from __future__ import annotations

from typing import Any, Sequence

import torch
from torch import nn

from graspal.errors import ConfigError, require
from graspal.motivators.base import Motivator, QueryContext, UpdateRule
from graspal.motivators.entropy import InputNoise, MCDropout
from graspal.motivators.expected_error import ExpectedError, Hybrid
from graspal.networks.base import kept_mode
from graspal.plugins import plugin_options
from graspal.pool import Candidates
from graspal.query.config import QueryConfig
from graspal.query.loop import choose as argmax
from graspal.schema import build, option_node

GROUP = "motivator"  # the config group whose names ``motivator=`` takes ("me", "medo", …, a plugin's own)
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


def motivator_names() -> list[str]:
    """Every name of the motivator config group, graspal's and installed plugins'."""
    return sorted(o.name for o in plugin_options() if o.group == GROUP)


def motivator_named(name: str) -> Motivator:
    """The motivator ``motivator=name`` builds, with its option's defaults (e.g. "medo": N = 30 passes)."""
    for option in plugin_options():
        if option.group == GROUP and option.name == name:
            return build(option_node(option), GROUP)
    raise ConfigError(f"{GROUP}={name!r}: expected one of {', '.join(motivator_names())}, or a Motivator instance")


def _rows(value: Any, n: int, key: str) -> torch.Tensor:
    t = torch.as_tensor(value, dtype=torch.float32)
    t = t.reshape(-1, 1) if t.ndim == 1 else t
    require(t.ndim == 2 and len(t) == n, key, tuple(t.shape), f"({n}, width): one row per candidate")
    return t


def pool(inputs: Any, goals: Any, head_angles: Any,
         evaluation: Any) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """Checked (x, g, s, U_e's rows); absent goals and head angles are (n, 0)."""
    x = torch.as_tensor(inputs, dtype=torch.float32)
    require(x.ndim >= 1 and len(x) > 0, "inputs", tuple(x.shape), "(n, …) with at least one candidate")
    n = len(x)
    require(head_angles is None or goals is not None, "goals", None, "goals with head_angles: the model is called "
            "as model(x, goals, head_angles)")
    g = _rows(goals, n, "goals") if goals is not None else torch.zeros(n, 0)
    s = _rows(head_angles, n, "head_angles") if head_angles is not None else torch.zeros(n, 0)
    rows = torch.arange(n) if evaluation is None else torch.as_tensor(evaluation, dtype=torch.long).reshape(-1)
    require(len(rows) > 0 and bool(((rows >= 0) & (rows < n)).all()), "evaluation", rows.tolist(),
            f"rows of inputs (0 to {n - 1}) forming U_e")
    return x, g, s, rows


def refuse_unusable(motivator: Motivator, network: Classifier, g: torch.Tensor, given_goals: bool) -> None:
    """Refuse, before the model runs, what the motivator's equation cannot use: MEIN without goals of
    its r_i's width (eq. 4), MEDO without dropout (eq. 3), and a plugin's own ``check``."""
    if isinstance(motivator, InputNoise):
        width = len(motivator.config.radius)
        require(g.shape[1] == width, "goals", tuple(g.shape) if given_goals else None,
                f"({len(g)}, {width}): MEIN (Takahashi et al. 2018 eq. 4) adds noise ε_i ~ U(0, r_i) to each of "
                f"the goals' {width} elements")
    if isinstance(motivator, MCDropout):
        require(network.has_dropout, "model", type(network.model).__name__,
                "a model with a dropout layer (torch.nn.Dropout…): MEDO (Takahashi et al. 2018 eq. 3) averages "
                "entropy over dropout masks; add one or choose another motivator")
    check = getattr(motivator, "check", None)
    if check is not None:
        check(network)


def check_classes(motivator: Motivator, name: str, network: Classifier, row: tuple[torch.Tensor, ...]) -> None:
    """K from the logits of one candidate (the only forward before scoring): refused unless K ≥ 2, and K = 2 for EE and Hybrid (eqs. 5–7)."""
    with kept_mode(network), torch.no_grad():
        network.eval()
        probe = network(*row)
    require(probe.ndim == 2 and probe.shape[0] == 1 and probe.shape[1] >= 2, "model", tuple(probe.shape),
            "logits (n, K) over K ≥ 2 classes for n candidates")
    k = int(probe.shape[1])
    require(k == 2 or not isinstance(motivator, TWO_CLASSES), GROUP, name,
            f"a motivator for K = {k} classes: {type(motivator).__name__} (Takahashi et al. 2018 eqs. 5–7) looks "
            "ahead on each of the two labels γ ∈ {0, 1}; use ME, MEDO, MEIN or Random")


def score(
    model: nn.Module,
    inputs: Any,
    motivator: str | Motivator = "me",
    *,
    goals: Any = None,
    head_angles: Any = None,
    evaluation: Sequence[int] | torch.Tensor | None = None,
    update: UpdateRule | None = None,
    batch_size: int = PAPER.batch_size,
    seed: int = 0,
) -> torch.Tensor:
    """Each candidate's informativeness (n,): the motivator's score, x* = argmax (eqs. 2–8).

    ``inputs`` (n, …) are the candidates' x (U_s, or all of U for Random); ``goals`` (n, G) and
    ``head_angles`` (n,) or (n, 1), where given, are passed to the model after x. ``motivator`` is a
    name of graspal's motivator config group ("me" eq. 2, "medo" eq. 3, "mein" eq. 4, "ee" eqs. 5–6,
    "hybrid" eq. 7, "random" eq. 8, or an installed plugin's) or a Motivator instance, e.g.
    ``MCDropout(MCDropout.Config(passes=10))``. ``evaluation``: rows of ``inputs`` forming U_e, over
    which EE and Hybrid average the future entropy of eq. (6) (default: all). ``update``: the look-ahead
    step of eq. (6) (default: Adam, α = 1e-4, M_G = 1, §IV-D). ``seed`` fixes dropout masks, noise ε_n
    and Random's draw. Bad input is refused with one line (graspal.errors.InputError) before any work.
    """
    name = motivator if isinstance(motivator, str) else type(motivator).__name__
    if isinstance(motivator, str):
        motivator = motivator_named(motivator)
    require(batch_size > 0, "batch_size", batch_size, "a positive number B of candidates per forward")
    x, g, s, rows = pool(inputs, goals, head_angles, evaluation)
    network = Classifier(model, x.shape[1:], (goals is not None) + (head_angles is not None))
    refuse_unusable(motivator, network, g, given_goals=goals is not None)
    device = next((p.device for p in model.parameters()), torch.device("cpu"))
    x, g, s, rows = x.to(device), g.to(device), s.to(device), rows.to(device)
    check_classes(motivator, name, network, (x[:1], g[:1], s[:1]))
    context = QueryContext(
        candidates=Candidates(x, g, s, torch.arange(len(x), device=device)),
        evaluation=Candidates(x, g, s, rows),
        update=update or UpdateRule(PAPER.optimizer, PAPER.lr, PAPER.lookahead_steps),
        batch_size=batch_size,
        generator=torch.Generator().manual_seed(seed),
    )
    return motivator.scores(network, context)


def rank(model: nn.Module, inputs: Any, motivator: str | Motivator = "me", **options: Any) -> torch.Tensor:
    """Rows of ``inputs`` (n,), most informative first (baal's ranks): by :func:`score`, descending,
    equal scores by row. Random (eq. 8) scores one uniform draw 1 and the rest 0: past its first row,
    the order is the rows'. ``options``: :func:`score`'s."""
    return torch.sort(score(model, inputs, motivator, **options), descending=True, stable=True).indices


def choose(model: nn.Module, inputs: Any, motivator: str | Motivator = "me", **options: Any) -> int:
    """x*, the row of ``inputs`` to query next (modAL's query): argmax of :func:`score`, the first of
    equal maxima. ``options``: :func:`score`'s."""
    scores = score(model, inputs, motivator, **options)
    return argmax(scores, len(scores), motivator if isinstance(motivator, str) else type(motivator).__name__)
