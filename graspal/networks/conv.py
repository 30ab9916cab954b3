"""The 1-, 3- and 5-conv grasp networks of 001 §II-D / Fig. 9, with the multi-input head of 000 §IV-B.

Trunk (depth z only), 001 Fig. 9: the first ``conv_layers`` of

    16 filters 8×8 stride 4 → 32 4×4 stride 2 → 32 4×4 stride 2 → 32 2×2 stride 1 → 32 2×2 stride 1,

each a valid (unpadded) convolution followed by a ReLU (Lasagne's ``Conv2DLayer`` defaults, which 001
used). conv1 stacks one, conv3 three (001's choice), conv5 all five.

Shapes on 120×160: a valid 8×8 stride-4 convolution gives 29×39×16; 001 prints "38×29×16". We follow
the arithmetic, ⌊(160 − 8)/4⌋ + 1 = 39: 38 is what (160 − 8)/4 gives without the +1, yet the same text
applies the +1 to the other side (⌊(120 − 8)/4⌋ + 1 = 29), and its next shape, 18×13×32, follows from
39 (and from 38) with 4×4 stride 2. So: 29×39×16 → 13×18×32 → 5×8×32 → 4×7×32 → 3×6×32.

Head, 000 §IV-B (its Fig. 3 is not in our text, so this join is our design): the flattened trunk
features are concatenated with the scaled goals g (7) and head angle s (1), then a 256-unit ReLU layer
(001 §II-D), an optional dropout layer (for MC dropout, 000 eq. 3), and a linear layer to two logits,
whose softmax is P(γ | x) over Φ = {φ_GRASP}. Joining g and s before the 256 layer lets them interact
with every image feature while the trunk stays a function of z alone (motivators reuse it, DESIGN §9).

With ``probes.enabled`` (graspal's, not the papers'; graspal.networks.probes) the trunk also passes on
the depth image at half resolution, and the 256 layer sees, beside the features, g' and s', the goal
probes: the depth seen at points on the paddles' goal pose against their own depth. They have no
weights, so the head is still one hidden layer on its input (the fast motivators' closed forms hold).
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F
from torch.nn.utils import skip_init

from graspal.core.trial import GOAL_SIZE
from graspal.networks.config import CONV_STACK, ConvNetConfig, trunk_shapes
from graspal.networks.layers import dropout, normalise_depth
from graspal.networks.probes import GoalProbes, depth_map, depth_map_size

class ConvNet(nn.Module):
    """f_γ(z, g, s) → logits of P(γ | x): 001's conv trunk on depth, 000's goals and head angle after it."""

    Config = ConvNetConfig

    def __init__(self, config: Config, *, seed: int = 0) -> None:
        """Weights drawn from a ``torch.Generator`` seeded by ``seed`` (Glorot-uniform, zero bias: Lasagne's)."""
        super().__init__()
        self.config = config
        self.input_size = (config.input_height, config.input_width)
        self.has_dropout = config.dropout > 0.0
        # skip_init: layers are allocated without touching the global RNG; reset_parameters fills them.
        layers: list[nn.Module] = []
        channels = 1
        for filters, kernel, stride in CONV_STACK[: config.conv_layers]:
            layers += [skip_init(nn.Conv2d, channels, filters, kernel, stride), nn.ReLU()]
            channels = filters
        self.convs = nn.Sequential(*layers)
        self.features = int(np.prod(trunk_shapes(config.conv_layers, *self.input_size)[-1]))
        self.probes = GoalProbes(config.probes, self.input_size) if config.probes.enabled else None
        self.hidden = skip_init(nn.Linear, self.features + config.probes.count + GOAL_SIZE + 1, config.hidden)
        self.output = skip_init(nn.Linear, config.hidden, 2)
        self.register_buffer("goal_offset", torch.tensor(config.goal_offset), persistent=False)
        self.register_buffer("goal_scale", torch.tensor(config.goal_scale), persistent=False)
        init, masks = np.random.SeedSequence(seed).spawn(2)
        self.reset_parameters(torch.Generator().manual_seed(int(init.generate_state(1)[0])))
        # Dropout masks when a caller passes no generator of its own (see ``head``).
        self.generator = torch.Generator().manual_seed(int(masks.generate_state(1)[0]))

    def reset_parameters(self, generator: torch.Generator) -> None:
        """Glorot-uniform weights and zero biases, as Lasagne (001's library) initialises its layers."""
        for module in self.modules():
            if isinstance(module, (nn.Conv2d, nn.Linear)):
                nn.init.xavier_uniform_(module.weight, generator=generator)
                nn.init.zeros_(module.bias)

    def trunk(self, z: torch.Tensor) -> torch.Tensor:
        """Depth (B, H, W) in metres, NaN missing → features (B, F), then with probes the depth map the probes
        sample (metres, clipped and filled as the convolutions see it; graspal.networks.probes.depth_map)."""
        if z.dim() != 3 or tuple(z.shape[1:]) != self.input_size:
            raise ValueError(f"depth z: expected shape (B, {self.input_size[0]}, {self.input_size[1]}), "
                             f"got {tuple(z.shape)}")
        c = self.config
        x = normalise_depth(z, c.depth_fill, c.depth_min, c.depth_max)
        features = self.convs(x.unsqueeze(1)).flatten(1)
        if self.probes is None:
            return features
        return torch.cat([features, c.depth_min + (c.depth_max - c.depth_min) * depth_map(x, *self.input_size)], 1)

    def scaled(self, g: torch.Tensor, s: torch.Tensor) -> torch.Tensor:
        """[g', s'] (B, 8): goals and head angle scaled as Config says, the head's inputs beside the features."""
        return torch.cat([(g - self.goal_offset) / self.goal_scale,
                          (s - self.config.head_offset) / self.config.head_scale], dim=1)

    def beside(self, depth: torch.Tensor, g: torch.Tensor, s: torch.Tensor) -> torch.Tensor:
        """The hidden layer's inputs after the features (B, probes + 8): the probes on ``depth``, g', s'."""
        scaled = self.scaled(g, s)
        return scaled if self.probes is None else torch.cat([self.probes(depth, g, s), scaled], dim=1)

    def lift(self, features: torch.Tensor) -> torch.Tensor:
        """Trunk output (B, F [+ depth map]) → W_f·f + b, the features' share of the hidden layer's
        pre-activation (B, hidden), with the depth map after it where the probes need it."""
        u = F.linear(features[:, :self.features], self.hidden.weight[:, :self.features], self.hidden.bias)
        return u if self.probes is None else torch.cat([u, features[:, self.features:]], dim=1)

    def join(self, u: torch.Tensor, g: torch.Tensor, s: torch.Tensor) -> torch.Tensor:
        """lift(f), goals (B, 7), head angle (B, 1) → the hidden layer's ReLU output (B, hidden)."""
        hidden = self.config.hidden
        return torch.relu(u[:, :hidden] + F.linear(self.beside(u[:, hidden:], g, s),
                                                    self.hidden.weight[:, self.features:]))

    def readout(self, h: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
        """The hidden layer's output (B, hidden) → logits (B, 2): dropout (training mode only), output layer."""
        if self.training and self.has_dropout:
            h = dropout(h, self.config.dropout, generator or self.generator)
        return self.output(h)

    def head(self, features: torch.Tensor, g: torch.Tensor, s: torch.Tensor,
             generator: torch.Generator | None = None) -> torch.Tensor:
        """Features (B, F), goals (B, 7), head angle (B, 1) → logits (B, 2) over γ ∈ {0, 1}.

        Dropout is active exactly in training mode; its masks come from ``generator``, or from the
        network's own seeded generator when none is given. The same function as
        readout(join(lift(features), g, s)) up to rounding, computed as one hidden layer (HeadSplit).
        """
        joined = torch.cat([features[:, :self.features], self.beside(features[:, self.features:], g, s)], dim=1)
        return self.readout(torch.relu(self.hidden(joined)), generator)

    def forward(self, z: torch.Tensor, g: torch.Tensor, s: torch.Tensor,
                generator: torch.Generator | None = None) -> torch.Tensor:
        """head(trunk(z), g, s)."""
        return self.head(self.trunk(z), g, s, generator)

    def layer_shapes(self) -> list[tuple[str, tuple[int, ...]]]:
        """(name, per-sample output shape) of every layer, from the arithmetic alone."""
        convs = trunk_shapes(self.config.conv_layers, *self.input_size)
        probes = [] if self.probes is None else [("depth_map", depth_map_size(*self.input_size)),
                                                   ("probes", (self.probes.count,))]
        return [(f"conv{i + 1}", shape) for i, shape in enumerate(convs)] + [
            ("features", (self.features,)),
            *probes,
            ("joined", (self.hidden.in_features,)),
            ("hidden", (self.config.hidden,)),
            ("output", (2,)),
        ]

    def flops(self) -> int:
        """Forward FLOPs per sample (2 per multiply-add) of the convolutions and dense layers."""
        total, channels = 0, 1
        for (filters, kernel, _), (_, h, w) in zip(CONV_STACK, trunk_shapes(self.config.conv_layers, *self.input_size)):
            total += 2 * kernel * kernel * channels * filters * h * w
            channels = filters
        return total + 2 * (self.hidden.in_features * self.hidden.out_features
                            + self.output.in_features * self.output.out_features)

    def signature(self) -> dict:
        """Everything a checkpoint's weights depend on: architecture, input size and input scaling."""
        c = asdict(self.config)
        return {
            "architecture": f"conv{self.config.conv_layers}" + ("+probes" if self.probes is not None else ""),
            "input_size": list(self.input_size),
            "hidden": c.pop("hidden"),
            "dropout": c.pop("dropout"),
            "inputs": {k: v for k, v in c.items() if k not in ("conv_layers", "input_height", "input_width")},
        }
