"""Motivators by name, as ``motivator=`` takes them: the config group's (graspal's and installed plugins'),
the heuristics of graspal.motivators.predictions, and ALBL (Hsu & Lin 2015) over named arms."""

from __future__ import annotations

from typing import Any

import torch

from graspal.app.plugins import plugin_options
from graspal.app.schema import build, option_node
from graspal.core.errors import ConfigError, require
from graspal.motivators.albl import ActiveLearningByLearning
from graspal.motivators.base import Motivator
from graspal.motivators.predictions import HEURISTICS, ON_NETWORKS

GROUP = "motivator"  # the config group whose names ``motivator=`` takes ("me", "medo", …, a plugin's own)
ALBL = "graspal.motivators.albl.ActiveLearningByLearning"


def motivator_names() -> list[str]:
    """Every name ``motivator=`` takes: the config group's (graspal's and installed plugins') and the heuristics'."""
    return sorted({o.name for o in plugin_options() if o.group == GROUP} | set(ON_NETWORKS))


def motivator_named(name: str) -> Motivator:
    """The motivator ``name`` builds with its defaults (e.g. "medo": N = 30 passes; "bald": T = 30)."""
    for option in plugin_options():
        if option.group == GROUP and option.name == name:
            return build(option_node(option), GROUP)
    if name in ON_NETWORKS:
        return ON_NETWORKS[name]()
    raise ConfigError(f"{GROUP}={name!r}: expected one of {', '.join(motivator_names())}, or a Motivator instance")


def resolve(motivator: Any) -> tuple[str, Motivator]:
    """(its name in messages, the motivator) of a name or a Motivator instance."""
    if isinstance(motivator, str):
        return motivator, motivator_named(motivator)
    require(callable(getattr(motivator, "scores", None)) and hasattr(motivator, "subset"), GROUP, motivator,
            f"one of {', '.join(motivator_names())}, or a Motivator instance (subset, scores(network, context))")
    return type(motivator).__name__, motivator


def albl(*arms: str, **options: Any) -> ActiveLearningByLearning:
    """ALBL (Hsu & Lin 2015) over the motivators named ``arms`` (default: ME, MEDO, MEIN, Hybrid, Random),
    for :class:`ActiveLoop`. ``options``: ALBL's (query_time, p_min, advice; graspal.motivators.config.ALBLConfig)."""
    return build({"_target_": ALBL, "arms": {name: arm_node(name) for name in arms}, **options}, GROUP)


def arm_node(name: str) -> dict[str, Any]:
    """The plugin node of the motivator ``name``, as ALBL's arms are given."""
    for option in plugin_options():
        if option.group == GROUP and option.name == name and option.target != ALBL:
            return option_node(option)
    names = ", ".join(n for n in motivator_names() if n != "albl")
    require(name in ON_NETWORKS, "arms", name, f"motivator names: {names}")
    return {"_target_": f"{ON_NETWORKS[name].__module__}.{ON_NETWORKS[name].__qualname__}"}


def heuristic_for(motivator: Any, p: torch.Tensor) -> str:
    """The name of the heuristic that scores ``p`` alone, refusing those that need the model."""
    names = ", ".join(sorted(HEURISTICS))
    label = motivator if isinstance(motivator, str) else type(motivator).__name__
    require(isinstance(motivator, str) and motivator in HEURISTICS, GROUP, label,
            f"a heuristic of predictions alone ({names}): EE, Hybrid (Takahashi et al. 2018 eqs. 5–7), ALBL and "
            "Motivator instances need the model: score(model, inputs, motivator)")
    draws = HEURISTICS[motivator].draws
    require(p.shape[2] >= draws, "predictions", tuple(p.shape),
            f"(n, K, T) with T ≥ {draws} passes: {motivator} compares the predictions of several passes")
    return motivator
