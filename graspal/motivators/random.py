"""The baseline motivator R of 000 eq. (8)."""

from __future__ import annotations

from graspal.motivators import fast, reference
from graspal.motivators.common import Implemented
from graspal.motivators.config import ImplementedConfig


class Random(Implemented):
    """R, 000 eq. (8): x* = x_i*, i* ~ Uniform(1, |U|) over all of U."""

    subset = False
    uniform = True  # its x* is uniform over the candidates it scores (ALBL's importance weights count on it)
    Config = ImplementedConfig
    scorers = {"fast": fast.uniform, "reference": reference.uniform}  # "fast": the reference's one draw
