"""The example's plugin options, registered with graspal through the entry point ``graspal.configs``.

graspal imports this module when its command starts, so it imports neither torch nor the plugin classes:
each option names its class by dotted path and holds the class's Config, declared here.
"""

from __future__ import annotations

from dataclasses import dataclass

from graspal.core.errors import require
from graspal.core.options import PluginOption, option


@dataclass
class LeastMarginConfig:
    """LeastMargin's options."""

    batch_size: int = option(128, "forward batch size B")

    def __post_init__(self) -> None:
        require(self.batch_size > 0, "batch_size", self.batch_size, "a positive integer")


@dataclass
class PooledMLPConfig:
    """PooledMLP's input, pooling and head."""

    input_height: int = option(120, "depth image rows")
    input_width: int = option(160, "depth image columns")
    pool: int = option(8, "average-pooling window and stride")
    hidden: int = option(64, "hidden units of the head")
    max_depth: float = option(4.0, "depth in metres mapped to 1; missing depth (NaN) reads as max_depth")

    def __post_init__(self) -> None:
        require(self.pool > 0, "pool", self.pool, "a positive integer")
        require(self.hidden > 0, "hidden", self.hidden, "a positive integer")
        require(self.max_depth > 0, "max_depth", self.max_depth, "a positive depth in metres")


OPTIONS = [
    PluginOption("motivator", "margin", "graspal_example.margin.LeastMargin", LeastMarginConfig,
                 "least margin: x* = argmin_{x∈U_s} |P(γ=1|x) − P(γ=0|x)| (uncertainty sampling, Settles 2009)"),
    PluginOption("network", "pooled_mlp", "graspal_example.pooled_mlp.PooledMLP", PooledMLPConfig,
                 "a small baseline: depth average-pooled, then an MLP joined with g and s"),
]
