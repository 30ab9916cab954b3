"""One gradient step on labelled samples: the query's update after each query and EE's look-ahead (000 §IV-D).

Both build their optimiser here, by the names both papers use ("adam" of 000 §IV-B, "rmsprop" of
001 §II-D), as the train stage builds it (:func:`build_optimizer`).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import torch
import torch.nn.functional as F

from graspal.core.errors import ConfigError, require
from graspal.networks.base import GraspNetwork, kept_mode
from graspal.training.config import PAPER_LR, OptimizerConfig


class Diverged(ConfigError):
    """Training made the network's weights or outputs non-finite; its learning rate is the likely cause."""

    def __init__(self, stage: str, when: str, key: str, lr: float) -> None:
        super().__init__(f"{stage}: the network's weights or outputs went non-finite {when}; lower {key}={lr:g},"
                         " the likely cause (or scale the inputs: network.goal_scale, network.head_scale)")


def require_finite_weights(network: torch.nn.Module, stage: str, when: str, key: str, lr: float) -> None:
    """Raise :class:`Diverged` unless every weight of ``network`` is finite (one device sync)."""
    if not bool(torch.stack([p.isfinite().all() for p in network.parameters()]).all()):
        raise Diverged(stage, when, key, lr)


def build_optimizer(params: Iterable[torch.nn.Parameter], config: OptimizerConfig) -> torch.optim.Optimizer:
    """The torch optimiser ``config`` names, over ``params``."""
    if config.name == "rmsprop":
        return torch.optim.RMSprop(params, lr=config.learning_rate, alpha=config.alpha, eps=config.eps,
                                   weight_decay=config.weight_decay)
    return torch.optim.Adam(params, lr=config.learning_rate, eps=config.eps, weight_decay=config.weight_decay)


def optimizer(name: str, lr: float, parameters: Any) -> torch.optim.Optimizer:
    """The optimiser ``name`` ("adam" of 000 §IV-B, "rmsprop" of 001) at rate ``lr``, as training builds it."""
    require(name in PAPER_LR, "optimizer", name, f"one of {', '.join(PAPER_LR)}")
    return build_optimizer(parameters, OptimizerConfig(name=name, lr=lr))


def train_step(
    network: GraspNetwork,
    opt: torch.optim.Optimizer,
    x: tuple[torch.Tensor, torch.Tensor, torch.Tensor],
    y: torch.Tensor,
    generator: torch.Generator,
    *,
    head_only: bool = False,
) -> None:
    """One gradient step on the cross-entropy of P_θ(γ|x) against labels y, in training mode, mode restored.

    ``head_only``: the trunk's features are detached, so the trunk's weights get no gradient and the
    optimiser leaves them as they are (EE's look-ahead "head").
    """
    z, g, s = x
    with kept_mode(network), torch.enable_grad():
        network.train()
        if head_only:
            logits = network.head(network.trunk(z).detach(), g, s, generator=generator)
        else:
            logits = network(z, g, s, generator=generator)
        loss = F.cross_entropy(logits, y)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
