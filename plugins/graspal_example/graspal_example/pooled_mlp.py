"""A pooled-depth MLP grasp-outcome network: a cheap baseline beside 001's conv nets."""

from __future__ import annotations


import torch
from torch import nn

from graspal_example.options import PooledMLPConfig


class PooledMLP(nn.Module):
    """Depth → average pool → flatten (trunk); [features, g, s] → hidden ReLU → 2 logits (head)."""

    Config = PooledMLPConfig

    has_dropout = False

    def __init__(self, config: Config, *, seed: int = 0) -> None:
        super().__init__()
        self.config = config
        self.input_size = (config.input_height, config.input_width)
        self.pool = nn.AvgPool2d(config.pool)
        features = (config.input_height // config.pool) * (config.input_width // config.pool)
        self.layers = nn.Sequential(nn.Linear(features + 8, config.hidden), nn.ReLU(), nn.Linear(config.hidden, 2))
        generator = torch.Generator().manual_seed(seed)  # the same seed, the same initial weights
        for layer in (self.layers[0], self.layers[2]):
            bound = layer.in_features ** -0.5
            nn.init.uniform_(layer.weight, -bound, bound, generator=generator)
            nn.init.zeros_(layer.bias)

    def trunk(self, z: torch.Tensor) -> torch.Tensor:
        depth = torch.nan_to_num(z, nan=self.config.max_depth).clamp(0, self.config.max_depth) / self.config.max_depth
        return self.pool(depth.unsqueeze(1)).flatten(1)

    def head(
        self, features: torch.Tensor, g: torch.Tensor, s: torch.Tensor, generator: torch.Generator | None = None
    ) -> torch.Tensor:
        return self.layers(torch.cat([features, g, s], dim=1))  # no dropout: `generator` is unused

    def forward(
        self, z: torch.Tensor, g: torch.Tensor, s: torch.Tensor, generator: torch.Generator | None = None
    ) -> torch.Tensor:
        return self.head(self.trunk(z), g, s, generator)

    def signature(self) -> dict:
        return {"network": "pooled_mlp", "input_size": list(self.input_size), "pool": self.config.pool}
