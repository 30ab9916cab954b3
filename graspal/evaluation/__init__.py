"""Evaluation maths of 000 §IV-D and §V: learning curves, ALC, randomization tests (unpaired, paired)."""

from graspal.evaluation.alc import ALC_RULE, HORIZON_RULE, alc, area, shared_horizon
from graspal.evaluation.curves import LearningCurve, Setting, mean_curve, mean_filter, settings, step_value
from graspal.evaluation.significance import (
    SIGNIFICANCE_RULES,
    TESTS,
    RandomizationResult,
    paired_test,
    randomization_test,
)
from graspal.evaluation.sweep import SettingResult, evaluate_setting, mean_std, pairwise

__all__ = [
    "ALC_RULE",
    "HORIZON_RULE",
    "SIGNIFICANCE_RULES",
    "TESTS",
    "LearningCurve",
    "RandomizationResult",
    "Setting",
    "SettingResult",
    "alc",
    "area",
    "evaluate_setting",
    "mean_curve",
    "mean_filter",
    "mean_std",
    "paired_test",
    "pairwise",
    "randomization_test",
    "settings",
    "shared_horizon",
    "step_value",
]
