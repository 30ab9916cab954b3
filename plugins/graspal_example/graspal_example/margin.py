"""The least-margin motivator: the candidate whose two class probabilities are closest."""

from __future__ import annotations


import torch

from graspal.motivators.base import QueryContext
from graspal.networks.base import GraspNetwork
from graspal_example.options import LeastMarginConfig


class LeastMargin:
    """Scores −|P(γ=1|x) − P(γ=0|x)| over U_s; the argmax is the least confident candidate."""

    Config = LeastMarginConfig

    subset = True

    def __init__(self, config: Config) -> None:
        self.config = config

    @torch.no_grad()
    def scores(self, network: GraspNetwork, context: QueryContext) -> torch.Tensor:
        was_training = network.training  # type: ignore[attr-defined]
        network.eval()  # type: ignore[attr-defined]
        out = []
        rows = torch.arange(len(context.candidates))
        for chunk in rows.split(self.config.batch_size):
            z, g, s = context.candidates.batch(chunk)
            p = torch.softmax(network(z, g, s), dim=-1)
            out.append(-(p[:, 1] - p[:, 0]).abs())
        network.train(was_training)  # type: ignore[attr-defined]
        return torch.cat(out)
