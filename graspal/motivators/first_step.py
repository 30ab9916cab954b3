"""A fresh optimiser's first step in closed form, and a linear layer's outputs after it (000 eq. 6, M_G = 1).

Adam (and RMSprop without momentum) take, on their first step from a fresh state, Δθ = −s·φ(∇θ)
elementwise, φ(u) = u/(|u| + ε'). For one sample on an nn.Linear, ∇W = d·xᵀ (d the gradient at the
layer's output, x its input), so its step is ΔW_jk = −s·φ(d_j·x_k): not of low rank, because φ is not
linear. :func:`stepped_outputs` still avoids forming ΔW for each pair. Where |d_j·x_k| ≫ ε', φ is
nearly a sign:

    φ(d_j·x_k) = sign(d_j)·sign(x_k)·(1 − c_jk),   c_jk = r/(1 + r) = r − r² + r³ − …,   r = ε'/|d_j·x_k|,

and every term of that series is a product of a function of row j and one of column k. So on U_e,
ΔW_j·x' = −s·sign(d_j)·Σ_q a_jq·b_q(x') is a handful of vectors b_q shared by all rows. The series is
used only where it converges fast (r ≤ RATIO on every column of the row but the pair's SMALL_COLUMNS
of least nonzero |x_k|); the rest is summed entry by entry: those small columns, and the moving rows
whose |d_j| is too small for the series (for a confident network's likely label, most of them).
"""

from __future__ import annotations

import math

import torch

from graspal.motivators.base import UpdateRule
from graspal.training.step import optimizer

RATIO = 0.01  # the series runs on rows where r = ε'/|d_j·x_k| ≤ RATIO for every column it covers
TAIL = 1e-8  # its terms stop when r^(q+1) ≤ TAIL: each entry's φ is then exact to TAIL, below float32's 6e-8
SMALL_COLUMNS = 16  # per pair, the columns of least nonzero |x_k|, summed exactly (they would bound r)
ENTRY_FLOATS = 1 << 22  # pairs × rows × in of one entry-by-entry block (bounds memory: 16 MB of floats)


def first_step(rule: UpdateRule) -> tuple[float, float] | None:
    """(s, ε') such that a fresh optimiser's first step on gradient g is Δθ = −s·g/(|g| + ε'), elementwise.

    Adam's bias correction makes m̂ = g, v̂ = g² on step 1: (lr, eps). RMSprop's v = (1 − α)·g²:
    (lr, eps)/√(1 − α). None for settings that break this (weight decay, momentum, AMSGrad, centring).
    """
    opt = optimizer(rule.optimizer, rule.lr, [torch.zeros(1, requires_grad=True)])
    h = opt.param_groups[0]
    if h.get("weight_decay", 0.0) or h.get("maximize", False) or not h.get("eps", 0.0) > 0:
        return None
    if isinstance(opt, torch.optim.Adam) and not h["amsgrad"]:
        return float(h["lr"]), float(h["eps"])
    if isinstance(opt, torch.optim.RMSprop) and not h["momentum"] and not h["centered"]:
        c = math.sqrt(1.0 - h["alpha"])
        return float(h["lr"]) / c, float(h["eps"]) / c
    return None


def phi(u: torch.Tensor, eps: float) -> torch.Tensor:
    """φ(u) = u/(|u| + ε'), elementwise."""
    return u / (u.abs() + eps)


def step(grad: torch.Tensor, s: float, eps: float) -> torch.Tensor:
    """Δθ = −s·φ(g), the first step of :func:`first_step`."""
    return -s * phi(grad, eps)


def packed(mask: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(columns (p, w), valid (p, w)): each row's True columns first, padded to the most any row has."""
    width = int(mask.sum(dim=1).max()) if mask.numel() else 0
    order = torch.argsort((~mask).to(torch.int8), dim=1, stable=True)[:, :width]
    return order, mask.gather(1, order)


def stepped_outputs(out_e: torch.Tensor, x_e: torch.Tensor, d: torch.Tensor, x: torch.Tensor, bias: bool,
                    s: float, eps: float) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(rows (p, r), before (p, r, E), after (p, r, E)): a linear layer's outputs on U_e before and after
    each pair's first step, ΔW = −s·φ(d·xᵀ), Δb = −s·φ(d), on the rows the step moves (d_j ≠ 0), padded
    with unmoved rows (before = after there).

    ``out_e`` (E, out), ``x_e`` (E, in): its outputs and inputs on U_e before the step; ``d`` (p, out),
    ``x`` (p, in): each pair's gradient at its output and its input. Rows with d_j = 0 (ReLU off,
    dropped) keep ``out_e``. Exact to TAIL in every entry's φ (module docstring).
    """
    rows, valid = packed(d != 0)
    d = d.gather(1, rows) * valid  # padding rows: d_j = 0, no step
    ax = x.abs()
    if x.shape[1] > SMALL_COLUMNS:
        least = ax.masked_fill(ax == 0, math.inf).topk(SMALL_COLUMNS + 1, dim=1, largest=False)
        small, t = least.indices[:, :SMALL_COLUMNS], least.values[:, -1]  # t: the least |x_k| left to the series
    else:
        small = torch.arange(x.shape[1], device=x.device).expand(len(x), -1)
        t = torch.full_like(x[:, 0], math.inf)
    ad = d.abs()
    far = (ad > 0) & (ad * t[:, None] >= eps / RATIO)  # r ≤ RATIO on every column left to the series
    # Far rows: sign(d_j)·Σ_q (−ρ_j)^q·Σ_k sign(x_k)·(t/|x_k|)^q·x'_k over the series' columns, ρ_j = ε'/(|d_j|·t)
    # ≤ RATIO (q = 0 is the sign term, q ≥ 1 the series of −c_jk); t/|x_k| ≤ 1 keeps every factor in range.
    rho = torch.where(far, eps / (ad * t[:, None]), 0.0)
    r_max = float(rho.max()) if bool(far.any()) else 0.0
    terms = max(1, math.ceil(math.log(TAIL) / math.log(r_max))) if r_max > 0 else 1
    column = x.sign().scatter_(1, small, 0.0)
    basis = [column @ x_e.T]  # (p, E) per term
    if terms > 1:
        ratio = (torch.where(torch.isfinite(t), t, 0.0)[:, None] / ax).masked_fill_(ax == 0, 0.0).scatter_(1, small, 0.0)
        for _ in range(1, terms):
            column = column * ratio
            basis.append(column @ x_e.T)
    coefficients = (d.sign() * far)[:, :, None] * (-rho[:, :, None]) ** torch.arange(terms, device=d.device)
    if bias:  # Δb_j = −s·φ(d_j): one more term, of ones
        basis.append(torch.ones_like(basis[0]))
        coefficients = torch.cat([coefficients, phi(d, eps)[:, :, None]], dim=2)
    before = out_e.T[rows]  # (p, r, E)
    after = torch.baddbmm(before, coefficients, torch.stack(basis, dim=1), alpha=-s)
    # Entry by entry: the small columns of far rows, and every column of the other moving rows.
    after.baddbmm_(phi((d * far)[:, :, None] * x.gather(1, small)[:, None, :], eps), x_e.T[small], alpha=-s)
    near, valid = packed((ad > 0) & ~far)
    block = max(1, ENTRY_FLOATS // max(1, near.shape[1] * x.shape[1]))
    for i in range(0, len(x) if near.shape[1] else 0, block):
        b = slice(i, i + block)
        slow = phi((d[b].gather(1, near[b]) * valid[b])[:, :, None] * x[b, None, :], eps) @ x_e.T
        after[b].scatter_add_(1, near[b, :, None].expand_as(slow), -s * slow)
    return rows, before, after
