"""Fast EE and Hybrid, 000 eqs. (5)–(7): Ĥ_θ|(x,γ) of eq. (6) for all 2·|U_s| pairs (x, γ) at once.

The reference copies the network for each pair, takes M_G optimiser steps on (x, γ) alone and
forwards U_e through the copy. For M_G = 1 (000 §IV-D) this module instead

1. runs the head once, in training mode, over all pairs, rows in the reference's order (candidate by
   candidate, γ = 0 then 1), so the dropout masks are the reference's (fast.head_in_draw_order). Rows
   are independent, so for each nn.Linear the gradient of the summed loss at its output (row p) and
   its input (row p, masks included) make pair p's weight gradient, their outer product. Lookahead
   "full" adds the trunk's per-pair gradient: the VJP of the trunk at x with the gradient at its
   features (torch.func.vjp, vmapped over candidates);
2. takes a fresh optimiser's first step in closed form, Δθ = −s·φ(g), φ(u) = u/(|u| + ε')
   (first_step.first_step);
3. forwards U_e through every updated copy: "full" by torch.func (vmap of functional_call over pairs:
   2·|U_s|·|U_e| trunk forwards, the reference's own FLOP floor, less its copies, optimisers and
   backward passes); "head" in closed form (:func:`head_entropies`): U_e's features are fixed, only
   the head runs; its first layer's step is applied mostly without forming it, as a few vectors
   shared by every row (first_step.stepped_outputs), and the second layer takes the rows the step did
   not move from U_e's own outputs.

This needs a head that is an MLP on its first layer's input (nn.Linear layers with ReLU between them
in eval mode, every head parameter in them: ConvNet's, PooledMLP's, TinyNetwork's). Where it is not,
or M_G > 1, or the optimiser has no closed first step, the reference's loop runs: same scores, slower.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import torch
import torch.nn.functional as F
from torch import nn
from torch.func import functional_call, vjp, vmap

from graspal.motivators import reference
from graspal.motivators.base import QueryContext
from graspal.motivators.common import entropy
from graspal.motivators.fast import features, goals, head_in_draw_order, rows
from graspal.motivators.first_step import first_step, step, stepped_outputs
from graspal.networks.base import GraspNetwork, kept_mode

# Work per batched call, in floats of its largest intermediate; measured best on conv3, 120×160, 2 threads.
HEAD_FLOATS = 1 << 21  # pairs × max(out·|U_e|, 8·in) floats per closed-form chunk (conv3: 128 pairs, cache-sized)
TRUNK_FLOATS = 1 << 23  # candidates × 16·H·W activations per vmapped trunk VJP (27 candidates)
FULL_FLOATS = 1 << 22  # pairs × |U_e|·H·W depth per vmapped forward of U_e ("full": 3 pairs; more is slower)

Call = tuple[nn.Linear, torch.Tensor, torch.Tensor]  # (layer, input, output) of one nn.Linear call


@contextmanager
def linear_calls(network: nn.Module) -> Iterator[list[Call]]:
    """Every call of an nn.Linear inside ``network`` during the block, in call order."""
    calls: list[Call] = []
    handles = [m.register_forward_hook(lambda m, args, out: calls.append((m, args[0], out)))
               for m in network.modules() if isinstance(m, nn.Linear)]
    try:
        yield calls
    finally:
        for handle in handles:
            handle.remove()


class Method(nn.Module):
    """``module.<name>(...)`` as a forward, so torch.func.functional_call can swap its weights."""

    def __init__(self, module: nn.Module, name: str) -> None:
        super().__init__()
        self.module = module
        self.name = name

    def forward(self, *args: torch.Tensor) -> torch.Tensor:
        return getattr(self.module, self.name)(*args)


@dataclass
class Pairs:
    """The training pass over all pairs p = 2i + γ: the factors of each head layer's per-pair gradient."""

    inputs: list[torch.Tensor]  # per layer, (P, in): its input in the pass, dropout masks included
    grads: list[torch.Tensor]  # per layer, (P, out): ∂L_p/∂(its output)
    feature_grads: torch.Tensor | None  # (P, F): ∂L_p/∂trunk(x), for lookahead "full"

    def weight(self, layer: int, rows: slice) -> torch.Tensor:
        """Per-pair weight gradients (p, out, in) of ``layer``: outer products."""
        return self.grads[layer][rows, :, None] * self.inputs[layer][rows, None, :]


def mlp(network: GraspNetwork, f: torch.Tensor, g: torch.Tensor,
        s: torch.Tensor) -> tuple[list[nn.Linear], torch.Tensor] | None:
    """(layers, logits) when the head, in eval mode, is an MLP on its first layer's input — each nn.Linear
    called once, each next input ReLU of the last output, the logits the last output — whose weights
    are all its parameters and all train; else None. Draws nothing."""
    with torch.enable_grad(), linear_calls(network) as calls:
        logits = network.head(f, g, s)
    layers = [m for m, _, _ in calls]
    if not layers or len({id(m) for m in layers}) != len(layers) or not torch.equal(calls[-1][2], logits):
        return None
    if any(not torch.equal(torch.relu(out), nxt) for (_, _, out), (_, nxt, _) in itertools.pairwise(calls)):
        return None
    own = {id(p) for m in layers for p in m.parameters()}
    if not all(p.requires_grad for m in layers for p in m.parameters()):
        return None
    others = [p for p in network.parameters() if id(p) not in own and p.requires_grad]
    if others and any(grad is not None for grad in torch.autograd.grad(logits.sum(), others, allow_unused=True)):
        return None
    return layers, logits.detach()


def train_pass(network: GraspNetwork, layers: list[nn.Linear], f: torch.Tensor, g: torch.Tensor, s: torch.Tensor,
               generator: torch.Generator, full: bool) -> Pairs:
    """One training-mode head pass over every pair (x_i, γ), rows 2i + γ, with the reference's masks."""
    n = len(f)
    pick = torch.arange(n, device=f.device).repeat_interleave(2)
    labels = torch.tensor([0, 1], device=f.device).repeat(n)
    fp = f[pick].requires_grad_(full)
    with kept_mode(network), torch.enable_grad(), linear_calls(network) as calls:
        network.train()
        logits = head_in_draw_order(network.head, (fp, g[pick], s[pick]), generator, [1] * len(pick))
        loss = F.cross_entropy(logits, labels, reduction="sum")
    calls = [call for call in calls if call[2].requires_grad]  # not fast.concatenates's probe
    grads = torch.autograd.grad(loss, [out for _, _, out in calls] + ([fp] if full else []))
    per_layer = [[k for k, (m, _, _) in enumerate(calls) if m is layer] for layer in layers]
    return Pairs(inputs=[torch.cat([calls[k][1].detach() for k in ks]) for ks in per_layer],
                 grads=[torch.cat([grads[k] for k in ks]) for ks in per_layer],
                 feature_grads=grads[-1] if full else None)


def head_entropies(layers: list[nn.Linear], pairs: Pairs, x_e: torch.Tensor, out_e: torch.Tensor,
                   s: float, eps: float) -> torch.Tensor:
    """Ĥ (P,) of eq. (6), lookahead "head": mean entropy over U_e of each pair's stepped MLP head.

    ``x_e``, ``out_e``: the first layer's input and output on U_e in eval mode (shared by all pairs).
    The first layer's step moves only some of its rows (first_step.stepped_outputs); the second layer
    takes the unmoved rows from ``out_e``, shared by every pair, and only the moved ones pair by pair.
    """
    first = layers[0]
    chunk = max(1, HEAD_FLOATS // max(first.out_features * len(x_e), 8 * first.in_features))
    out = []
    for start in range(0, len(pairs.grads[0]), chunk):
        part = slice(start, start + chunk)
        rows, before, after = stepped_outputs(out_e, x_e, pairs.grads[0][part], pairs.inputs[0][part],
                                              first.bias is not None, s, eps)
        if len(layers) == 1:
            h = out_e.T[None].repeat(len(rows), 1, 1).scatter_(1, rows[:, :, None].expand_as(after), after)
        else:
            second = layers[1]
            weight = second.weight.detach() + step(pairs.weight(1, part), s, eps)  # (p, out₂, out₁)
            change = torch.relu(after) - torch.relu(before)
            h = weight @ torch.relu(out_e).T + weight.gather(2, rows[:, None, :].expand(-1, len(weight[0]), -1)) @ change
            if second.bias is not None:
                h = h + (second.bias.detach() + step(pairs.grads[1][part], s, eps))[:, :, None]
        for k, layer in enumerate(layers[2:], start=2):
            weight = layer.weight.detach() + step(pairs.weight(k, part), s, eps)
            h = weight @ torch.relu(h)
            if layer.bias is not None:
                h = h + (layer.bias.detach() + step(pairs.grads[k][part], s, eps))[:, :, None]
        out.append(entropy(h.transpose(1, 2)).mean(dim=1))
    return torch.cat(out)


def trunk_grads(network: GraspNetwork, z: torch.Tensor, cotangents: torch.Tensor,
                names: list[str]) -> dict[str, torch.Tensor]:
    """Per-pair gradients {name: (P, *shape)} of the trunk's weights ``names``: for each candidate, the
    VJP of z ↦ trunk(z) with the gradients at its features for γ = 0 and 1 (torch.func, vmapped)."""
    trunk = Method(network, "trunk")
    weights = {name: p.detach() for name, p in network.named_parameters() if name in names}

    def per_candidate(z1: torch.Tensor, c: torch.Tensor) -> dict[str, torch.Tensor]:
        _, pull = vjp(lambda w: functional_call(trunk, {f"module.{k}": v for k, v in w.items()}, (z1[None],))[0],
                      weights)
        return vmap(pull)(c)[0]

    c = cotangents.view(len(z), 2, -1)
    chunk = max(1, TRUNK_FLOATS // (16 * z[0].numel()))
    parts = [vmap(per_candidate)(z[i:i + chunk], c[i:i + chunk]) for i in range(0, len(z), chunk)]
    return {name: torch.cat([part[name] for part in parts]).flatten(0, 1) for name in weights}


def full_entropies(network: GraspNetwork, layers: list[nn.Linear], pairs: Pairs, z: torch.Tensor,
                   context: QueryContext, s: float, eps: float) -> torch.Tensor:
    """Ĥ (P,) of eq. (6), lookahead "full": U_e through each pair's network, every layer stepped."""
    names = {id(m): name for name, m in network.named_modules()}
    linear = {f"{names[id(m)]}.{kind}": (k, kind) for k, m in enumerate(layers) for kind in ("weight", "bias")
              if getattr(m, kind) is not None}
    trunk = [name for name, p in network.named_parameters() if name not in linear and p.requires_grad]
    grads = trunk_grads(network, z, pairs.feature_grads, trunk) if trunk else {}
    z_e, g_e, s_e = rows(context.evaluation)
    batches = [slice(i, i + context.batch_size) for i in range(0, len(z_e), context.batch_size)]

    def mean_entropy(weights: dict) -> torch.Tensor:
        logits = [functional_call(network, weights, (z_e[b], g_e[b], s_e[b])) for b in batches]
        return entropy(torch.cat(logits)).mean()

    chunk = max(1, FULL_FLOATS // (len(z_e) * z_e[0].numel()))
    out = []
    with kept_mode(network), torch.no_grad():
        network.eval()
        for start in range(0, len(pairs.grads[0]), chunk):
            part = slice(start, start + chunk)
            weights = {}
            for name, p in network.named_parameters():
                if name in linear:
                    k, kind = linear[name]
                    grad = pairs.weight(k, part) if kind == "weight" else pairs.grads[k][part]
                elif name in grads:
                    grad = grads[name][part]
                else:
                    continue
                weights[name] = p.detach() + step(grad, s, eps)
            out.append(vmap(mean_entropy)(weights))
    return torch.cat(out)


def future_entropies(network: GraspNetwork, context: QueryContext,
                     lookahead: str) -> tuple[torch.Tensor, torch.Tensor] | None:
    """(logits (n, 2) of P_θ(γ|x) on U_s, Ĥ_θ|(x,γ) (n, 2) of eq. (6) for γ = 0, 1), or None where the
    closed form does not apply (nothing drawn then: the reference runs instead)."""
    rule = context.update
    first = first_step(rule)
    candidates = context.candidates
    if rule.steps != 1 or first is None or len(candidates) == 0:
        return None
    s, eps = first
    g, sa = goals(candidates)
    with kept_mode(network):
        network.eval()
        f = features(network, candidates, context.batch_size)
        found = mlp(network, f, g, sa)
        if found is None:
            return None
        layers, logits = found
        pairs = train_pass(network, layers, f, g, sa, context.generator, lookahead == "full")
        if lookahead == "full":
            future = full_entropies(network, layers, pairs, rows(candidates)[0], context, s, eps)
        else:
            g_e, s_e = goals(context.evaluation)
            with torch.no_grad(), linear_calls(network) as calls:
                network.head(features(network, context.evaluation, context.batch_size), g_e, s_e)
            future = head_entropies(layers, pairs, calls[0][1], calls[0][2], s, eps)
    return logits, future.view(-1, 2)


def expected_reduction(logits: torch.Tensor, future: torch.Tensor) -> torch.Tensor:
    """−max_γ P(γ|θ, x)·Ĥ_θ|(x,γ), eq. (5)."""
    return -(torch.softmax(logits, dim=-1) * future).max(dim=-1).values


def expected_error(network: GraspNetwork, context: QueryContext, lookahead: str = "full") -> torch.Tensor:
    """EE, eq. (5): −max_γ P(γ|θ, x)·Ĥ_θ|(x,γ) for x ∈ U_s, all pairs batched."""
    found = future_entropies(network, context, lookahead)
    if found is None:
        return reference.expected_error(network, context, lookahead)
    return expected_reduction(*found)


def hybrid(network: GraspNetwork, context: QueryContext, lookahead: str = "full") -> torch.Tensor:
    """H, eq. (7): H_θ[Γ|x] − max_γ P(γ|θ, x)·Ĥ_θ|(x,γ) for x ∈ U_s, all pairs batched."""
    found = future_entropies(network, context, lookahead)
    if found is None:
        return reference.hybrid(network, context, lookahead)
    logits, future = found
    return entropy(logits) + expected_reduction(logits, future)
