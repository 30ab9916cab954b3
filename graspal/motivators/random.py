"""The baseline motivator R of 000 eq. (8)."""

from __future__ import annotations

from dataclasses import dataclass

from graspal.motivators import fast, reference
from graspal.motivators.common import Implemented, ImplementedConfig


class Random(Implemented):
    """R, 000 eq. (8): x* = x_i*, i* ~ Uniform(1, |U|) over all of U."""

    subset = False

    @dataclass
    class Config(ImplementedConfig):
        implementations = {"fast": fast.uniform, "reference": reference.uniform}  # "fast": the reference's one draw
