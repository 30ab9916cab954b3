"""Fast scorers of 000's current-uncertainty motivators, eqs. (2)–(4) and (8): the reference's scores, batched.

The conv trunk sees z alone and is deterministic (GraspNetwork), so it runs once per candidate, B at
a time; what eqs. (3)–(4) vary — dropout masks, goal noise ε_n — enters after it, in the head, which
runs once over all N (or N_ε) copies of the candidates' features. A network that splits its head
(networks.base.HeadSplit) also lifts each candidate's features once; what is repeated is the layers
from the dropout on (MEDO), and before them the goals' join where the goals are noisy (MEIN; ConvNet:
8 of the hidden layer's inputs instead of all). Each scorer draws from ``context.generator`` what the
reference draws, in the reference's order (see reference.py), so the
scores agree with the reference's to float rounding and leave the generator in the same state.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import torch

from graspal.core.pool import Candidates
from graspal.core.trial import GOAL_SIZE
from graspal.motivators import reference
from graspal.motivators.base import QueryContext
from graspal.motivators.common import entropy, require_dropout
from graspal.networks.base import GraspNetwork, kept_mode, offers_head_split

Head = Callable[..., torch.Tensor]  # network.head (features, g, s) or network.readout (h,), with generator=

MAX_ROWS = 8192  # rows per batched head call (bounds memory: N·|U_s| = 6000 rows at 000's sizes)

uniform = reference.uniform  # R, eq. (8): one draw, O(1) already


def rows(candidates: Candidates) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(z, g, s) of every candidate, in order."""
    return candidates.batch(torch.arange(len(candidates), device=candidates.index.device))


def goals(candidates: Candidates) -> tuple[torch.Tensor, torch.Tensor]:
    """(g, s) of every candidate, in order (z stays in the pool)."""
    return candidates.g[candidates.index], candidates.s[candidates.index]


def batch_sizes(n: int, batch_size: int) -> list[int]:
    """Rows of each of the M_F = ⌈n / B⌉ forwards the reference makes over n candidates."""
    return [min(batch_size, n - start) for start in range(0, n, batch_size)]


def features(network: GraspNetwork, candidates: Candidates, batch_size: int) -> torch.Tensor:
    """trunk(z) (n, F) of every candidate, B at a time, without grad, in the network's current mode."""
    with torch.no_grad():
        return torch.cat([network.trunk(z) for _, z, _, _ in candidates.batches(batch_size)])


def concatenates(head: Head, x: tuple[torch.Tensor, ...], generator: torch.Generator) -> bool:
    """Whether one ``head`` call over two rows draws what two one-row calls draw (masks included).

    A CPU generator's ``torch.rand`` draws element by element, so it does (graspal's dropout and
    TinyNetwork's draw so; ``torch.randn`` does not). Checked on a copy of ``generator``, which is left
    as it is, with rows of ones and twos shaped like ``x``'s (rows of real inputs may not show a mask:
    a ReLU off everywhere); the outputs may differ by rounding (a matrix product over one row or two).
    """
    probe = [torch.ones_like(t[:2]) * torch.tensor([[1.0], [2.0]], dtype=t.dtype, device=t.device) for t in x]
    copy = torch.Generator(device=generator.device)
    with torch.no_grad():
        copy.set_state(generator.get_state())
        together = head(*probe, generator=copy)
        copy.set_state(generator.get_state())
        apart = torch.cat([head(*(t[i:i + 1] for t in probe), generator=copy) for i in (0, 1)])
    return torch.allclose(together, apart, rtol=1e-4, atol=1e-6)


def head_in_draw_order(head: Head, x: tuple[torch.Tensor, ...], generator: torch.Generator,
                       sizes: Sequence[int]) -> torch.Tensor:
    """``head(*x)`` over rows that the reference forwards in calls of ``sizes`` rows, drawing the
    reference's dropout masks: in one call where draws concatenate, else call by call."""
    if len(sizes) > 1 and not concatenates(head, x, generator):
        return torch.cat([head(*part, generator=generator) for part in zip(*(t.split(list(sizes)) for t in x))])
    return head(*x, generator=generator)


def is_split(network: GraspNetwork, f: torch.Tensor, g: torch.Tensor, s: torch.Tensor) -> bool:
    """Whether ``network`` splits its head (networks.base.HeadSplit) and, in eval mode on these rows,
    readout(join(lift(f), g, s)) is its head: a subclass that overrides ``head`` but inherits the split is
    not taken at its word."""
    if not offers_head_split(network):
        return False
    with kept_mode(network), torch.no_grad():
        network.eval()
        split = network.readout(network.join(network.lift(f), g, s))
        return torch.allclose(split, network.head(f, g, s), rtol=1e-5, atol=1e-6)


def split_head(network: GraspNetwork) -> Head:
    """readout(join(u, g, s)) of a HeadSplit network: its head on lifted features u = lift(f)."""

    def head(u: torch.Tensor, g: torch.Tensor, s: torch.Tensor, generator: torch.Generator | None = None):
        return network.readout(network.join(u, g, s), generator)

    return head


def repeated_heads(network: GraspNetwork, context: QueryContext, copies: int, noise: torch.Tensor | None = None,
                   generator: torch.Generator | None = None) -> torch.Tensor:
    """Entropies (copies, n) of the head over ``copies`` repeats of the candidates' trunk features.

    Copy c is one pass of the reference over U_s (B rows per forward): ``noise`` (copies·n, 7) is added
    to its goals (eq. 4); ``generator`` draws its dropout masks (eq. 3), pass by pass, in order. A network
    that splits its head (HeadSplit) lifts the features once and repeats only the goals' join (with
    noise) and the readout.
    """
    candidates = context.candidates
    n = len(candidates)
    if n == 0:
        return torch.zeros(copies, 0, device=candidates.index.device)
    g, s = goals(candidates)
    with torch.no_grad():
        f = features(network, candidates, context.batch_size)
        head, once = network.head, (f, g, s)
        if is_split(network, f[:2], g[:2], s[:2]):  # noise on g: lift once; else join once too
            head, once = ((split_head(network), (network.lift(f), g, s)) if noise is not None
                          else (network.readout, (network.join(network.lift(f), g, s),)))
        per_call = max(1, MAX_ROWS // n)  # whole passes per head call, so draws stay in order
        out = []
        for first in range(0, copies, per_call):
            count = min(per_call, copies - first)
            x = [t.repeat(count, 1) for t in once]
            if noise is not None:
                x[1] = x[1] + noise[first * n:(first + count) * n]
            if generator is None:
                logits = head(*x)
            else:
                logits = head_in_draw_order(head, tuple(x), generator, batch_sizes(n, context.batch_size) * count)
            out.append(entropy(logits).view(count, n))
    return torch.cat(out)


def max_entropy(network: GraspNetwork, context: QueryContext) -> torch.Tensor:
    """ME, eq. (2): H_θ[Γ|x] for x ∈ U_s (eval mode)."""
    with kept_mode(network):
        network.eval()
        return repeated_heads(network, context, 1)[0]


def mc_dropout(network: GraspNetwork, context: QueryContext, passes: int) -> torch.Tensor:
    """MEDO, eq. (3): (1/N) Σ_n H_θ̂n[Γ|x]; trunk once, the head over N copies with their dropout masks."""
    require_dropout(network)
    with kept_mode(network):
        network.train()
        return repeated_heads(network, context, passes, generator=context.generator).sum(dim=0) / passes


def input_noise(network: GraspNetwork, context: QueryContext, samples: int, radius: list[float]) -> torch.Tensor:
    """MEIN, eq. (4): (1/N_ε) Σ_n H_θ[Γ|(z, g + ε_n, s)]; ε_n drawn as the reference draws them, pass by
    pass, then the trunk once and the head over N_ε copies."""
    candidates = context.candidates
    gen = context.generator
    r = torch.tensor(radius, dtype=candidates.g.dtype, device=gen.device)
    eps = torch.cat([torch.rand(len(candidates), GOAL_SIZE, generator=gen, device=gen.device) * r
                     for _ in range(samples)])
    with kept_mode(network):
        network.eval()
        return repeated_heads(network, context, samples, noise=eps.to(candidates.g.device)).sum(dim=0) / samples
