"""graspal: self-supervised, intrinsically motivated learning of grasp affordances.

Implements Wong, Takahashi & Grupen (Control Basis self-labelling, 1/3/5-conv predictors) and
Takahashi et al. (intrinsic motivators for active learning, ALC under Q_A and Q_t).

``from graspal import score, rank, choose, ActiveLoop``: the motivators and the usual heuristics (BALD,
margin, least confidence, variation ratio) on any PyTorch classifier or on predicted probabilities, and
a loop over a labelled/unlabelled split (graspal.api; ``albl`` builds ALBL over chosen motivators).
"""

from importlib.metadata import version
from typing import Any

__version__ = version("graspal")  # pyproject.toml's, the one place it is written
__all__ = ["score", "rank", "choose", "ActiveLoop", "albl"]


def __getattr__(name: str) -> Any:
    """graspal.api's functions and ActiveLoop, imported on first use: ``import graspal`` (which every Hydra app's
    plugin scan does, through hydra_plugins) stays free of torch."""
    if name in __all__:
        from graspal import api

        return getattr(api, name)
    raise AttributeError(f"module 'graspal' has no attribute {name!r}")
