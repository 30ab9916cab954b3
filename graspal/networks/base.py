"""The network plugin kind: f_γ(z, g, s) → logits of P(γ | x) for the grasp controller (000 §III-A).

The conv trunk sees only the depth image z; goals g and head angle s join after it (graspal's layout:
000 §IV-B leaves it to its Fig. 3, which the text does not give).
Splitting ``trunk`` from ``head`` lets motivators run the deterministic trunk once and repeat only
the head (MC dropout, input noise on g). A network may split its head further (:class:`HeadSplit`):
the share of the features, once per candidate; the goals' join; the layers from the first dropout on.
MC dropout (000 eq. 3) and input noise (eq. 4) then repeat only what their draws change.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Protocol, TypeGuard, runtime_checkable

import torch


class GraspNetwork(Protocol):
    """A ``torch.nn.Module`` predicting the terminal state of φ_GRASP, Φ = {φ_GRASP} as in both papers.

    Built as ``cls(config, seed=seed)``: the same seed gives the same initial weights, drawn from its
    own generator (never the global RNG).
    """

    input_size: tuple[int, int]  # (H, W) of the depth image, 120×160 by default
    has_dropout: bool  # True when the head holds a dropout layer (needed by MEDO)

    def trunk(self, z: torch.Tensor) -> torch.Tensor:
        """Depth (B, H, W) in metres, NaN missing → features (B, F); deterministic, normalisation included."""

    def head(
        self, features: torch.Tensor, g: torch.Tensor, s: torch.Tensor, generator: torch.Generator | None = None
    ) -> torch.Tensor:
        """Features (B, F), goals (B, 7), head angle (B, 1) → logits (B, 2) over γ ∈ {0, 1}.

        Dropout in the head is active exactly when the module is in training mode; its masks
        come from ``generator``, never from the global RNG.
        """

    def forward(
        self, z: torch.Tensor, g: torch.Tensor, s: torch.Tensor, generator: torch.Generator | None = None
    ) -> torch.Tensor:
        """head(trunk(z), g, s, generator)."""

    def signature(self) -> dict:
        """Architecture name and input size, stored with checkpoints to refuse mismatched loads."""


@runtime_checkable
class HeadSplit(Protocol):
    """Optional: ``head(f, g, s, generator) = readout(join(lift(f), g, s), generator)`` up to rounding.

    ``lift`` sees the features alone and ``join`` adds the goals and head angle; both are deterministic
    in either mode. All of the head's randomness is in ``readout``, which starts at its first dropout.
    """

    def lift(self, features: torch.Tensor) -> torch.Tensor:
        """Features (B, F) → what of the head depends on them alone (B, U)."""

    def join(self, u: torch.Tensor, g: torch.Tensor, s: torch.Tensor) -> torch.Tensor:
        """lift(features) (B, U), goals (B, 7), head angle (B, 1) → the first dropout layer's input (B, J)."""

    def readout(self, h: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
        """The first dropout layer's input (B, J) → logits (B, 2), dropout drawn as ``head`` draws it."""


def offers_head_split(network: GraspNetwork) -> TypeGuard[HeadSplit]:
    """Whether ``network`` has the methods of :class:`HeadSplit`."""
    return isinstance(network, HeadSplit)


@contextmanager
def kept_mode(network: torch.nn.Module) -> Iterator[None]:
    """Restore every submodule's train/eval flag on leaving the block."""
    modes = [(module, module.training) for module in network.modules()]
    try:
        yield
    finally:
        for module, training in modes:
            module.training = training
