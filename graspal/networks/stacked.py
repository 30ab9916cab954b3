"""E ConvNets of one architecture as one module, so that E episodes learn in one pass (DESIGN §9: batching).

Every parameter of the E networks is stacked along a new first axis, in ConvNet's own parameter order, so
parameter j of episode e is ``parameters[j][e]`` and an elementwise optimiser (Adam, RMSprop) over the
stack steps each network exactly as it would alone. The trunk runs the convolutions after the first grouped
(groups = E); the first runs episode by episode on per-episode inputs (E, B, H, W), or, where every network
sees the same images (a test pass), as one convolution with E × 16 filters; the head is a batched matrix
product (bmm). Dropout draws each episode's masks from its own generator, in the order one network draws
them, so episode e's minibatches, masks and updates are those it has alone, up to float rounding.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch
from torch import nn
from torch.nn import functional as F

from graspal.core.errors import require
from graspal.networks.config import CONV_STACK
from graspal.networks.conv import ConvNet
from graspal.networks.layers import normalise_depth


class StackedConvNet(nn.Module):
    """The networks ``networks`` (ConvNets of one config, without goal probes) stacked: f_e(z, g, s) for all e."""

    def __init__(self, networks: Sequence[ConvNet]) -> None:
        super().__init__()
        require(len(networks) >= 1, "networks", len(networks), "at least one network to stack")
        first = networks[0]
        for network in networks:
            require(isinstance(network, ConvNet) and network.signature() == first.signature(), "network",
                    type(network).__name__, f"ConvNets of one architecture ({first.signature()['architecture']})")
        require(first.probes is None, "network.probes.enabled", True,
                "false: episodes in lockstep stack the plain conv trunk (000's network)")
        self.config, self.count = first.config, len(networks)
        self.names = [name for name, _ in first.named_parameters()]  # ConvNet's parameter order
        with torch.no_grad():
            self.stack = nn.ParameterList(
                [nn.Parameter(torch.stack([dict(n.named_parameters())[name].detach() for n in networks]))
                 for name in self.names])
        self.register_buffer("goal_offset", first.goal_offset.clone(), persistent=False)
        self.register_buffer("goal_scale", first.goal_scale.clone(), persistent=False)

    def trunk(self, z: torch.Tensor) -> torch.Tensor:
        """Depth (E, B, H, W), each episode its own images, or (B, H, W) shared by all → features (E, B, F).

        On per-episode images the first convolution (one input channel) runs episode by episode: grouped, its
        weight gradient is not ConvNet's to the last bit; the later ones run grouped, and agree.
        """
        c, e = self.config, self.count
        x = normalise_depth(z, c.depth_fill, c.depth_min, c.depth_max)
        for i, (_, _, stride) in enumerate(CONV_STACK[: c.conv_layers]):
            weight, bias = self.stack[2 * i], self.stack[2 * i + 1]
            if i > 0:
                x = F.conv2d(x, weight.flatten(0, 1), bias.flatten(), stride, groups=e)
            elif z.dim() == 3:  # shared images: one convolution with every episode's filters
                x = F.conv2d(x.unsqueeze(1), weight.flatten(0, 1), bias.flatten(), stride)
            else:
                x = torch.cat([F.conv2d(x[k].unsqueeze(1), weight[k], bias[k], stride) for k in range(e)], dim=1)
            x = torch.relu(x)
        return x.reshape(x.shape[0], e, -1).transpose(0, 1)  # channels are episode-major: e·C + c

    def head(self, features: torch.Tensor, g: torch.Tensor, s: torch.Tensor,
             generators: Sequence[torch.Generator] | None = None) -> torch.Tensor:
        """Features (E, B, F), goals (E, B, 7) or (B, 7), head angles likewise → logits (E, B, 2).

        In training mode each episode's dropout mask comes from ``generators[e]``, drawn as ConvNet draws it.
        """
        c = self.config
        hidden_weight, hidden_bias, output_weight, output_bias = self.stack[-4:]
        scaled = torch.cat([(g - self.goal_offset) / self.goal_scale, (s - c.head_offset) / c.head_scale], dim=-1)
        joined = torch.cat([features, scaled.expand(self.count, *scaled.shape[-2:])], dim=-1)
        h = torch.relu(torch.baddbmm(hidden_bias.unsqueeze(1), joined, hidden_weight.transpose(1, 2)))
        if self.training and c.dropout > 0.0:
            require(generators is not None and len(generators) == self.count, "generators", generators,
                    f"one dropout generator per episode ({self.count})")
            keep = torch.stack([torch.rand(h.shape[1:], generator=gen, device=gen.device) >= c.dropout
                                for gen in generators])
            h = h * keep.to(device=h.device, dtype=h.dtype) / (1.0 - c.dropout)
        return torch.baddbmm(output_bias.unsqueeze(1), h, output_weight.transpose(1, 2))

    def forward(self, z: torch.Tensor, g: torch.Tensor, s: torch.Tensor,
                generators: Sequence[torch.Generator] | None = None) -> torch.Tensor:
        return self.head(self.trunk(z), g, s, generators)

    @torch.no_grad()
    def unstack_into(self, networks: Sequence[ConvNet]) -> None:
        """Copy episode e's weights into ``networks[e]`` (the network its motivator scores with)."""
        for e, network in enumerate(networks):
            own = dict(network.named_parameters())
            for name, stacked in zip(self.names, self.stack):
                own[name].copy_(stacked[e])


def episode_optimizer_state(state: dict[str, Any], e: int) -> dict[str, Any]:
    """Episode e's share of a stacked optimiser's state_dict, as its optimiser alone would save it."""
    return {"state": {j: {k: (v[e].clone() if torch.is_tensor(v) and v.dim() > 0 else v) for k, v in entry.items()}
                      for j, entry in state["state"].items()},
            "param_groups": state["param_groups"]}


def stacked_optimizer_state(states: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The stacked optimiser's state_dict from each episode's alone (inverse of episode_optimizer_state)."""
    first = states[0]
    for key in first["state"]:
        for k, v in first["state"][key].items():
            if torch.is_tensor(v) and v.dim() == 0:
                require(all(torch.equal(s["state"][key][k], v) for s in states), "update.state", k,
                        "the same optimiser step count in every episode of a lockstep batch")
    return {"state": {j: {k: (torch.stack([s["state"][j][k] for s in states]) if torch.is_tensor(v) and v.dim() > 0
                              else v) for k, v in entry.items()} for j, entry in first["state"].items()},
            "param_groups": first["param_groups"]}
