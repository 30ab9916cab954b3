"""Small pieces the grasp networks share: input scaling, valid-convolution arithmetic, seeded dropout."""

from __future__ import annotations

import torch


def normalise_depth(z: torch.Tensor, fill: float, low: float, high: float) -> torch.Tensor:
    """Depth in metres → [0, 1]: NaN (missing) becomes ``fill``, then clipped to [low, high] and scaled."""
    return torch.nan_to_num(z, nan=fill).clamp(low, high).sub_(low).div_(high - low)


def dropout(x: torch.Tensor, p: float, generator: torch.Generator) -> torch.Tensor:
    """Inverted dropout whose mask comes from ``generator`` (never the global RNG).

    The mask is drawn on the generator's device and moved to ``x``'s, so a CPU generator gives
    the same masks whichever device the network runs on.
    """
    keep = torch.rand(x.shape, generator=generator, device=generator.device) >= p
    return x * keep.to(device=x.device, dtype=x.dtype) / (1.0 - p)
