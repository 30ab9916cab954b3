"""The Trainer section's numbers, checked without Lightning: the checks a refused command makes at once.

Lightning's own judgement of the section (its argument names, a Trainer built from them) needs Lightning
loaded, four seconds here; graspal.app.trainer_groups makes it last in the plan, once everything cheap is
checked, so that a command refused for anything else is refused before Lightning loads.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

from graspal.core.errors import ConfigError, require

INT_MAX = 2**63 - 1  # what torch and Lightning hold in an integer
MAX_EPOCHS = 10**6


def _count(value: Any) -> bool:
    """A positive int (not a bool: ``trainer.max_epochs=true`` is no number of epochs)."""
    return isinstance(value, int) and not isinstance(value, bool) and value > 0


def check_trainer_numbers(options: Mapping[str, Any] | None) -> None:
    """Refuse a missing section, a non-finite float, an integer beyond int64 and an epoch or logging count
    that is no positive number."""
    if options is None:
        raise ConfigError("trainer: missing; expected the trainer group's options (trainer=default)")
    for key, value in options.items():
        numbers = value if isinstance(value, (list, tuple)) else [value]
        require(all(math.isfinite(v) for v in numbers if isinstance(v, float)), f"trainer.{key}", value,
                "finite numbers")
        require(all(abs(v) <= INT_MAX for v in numbers if isinstance(v, int)), f"trainer.{key}", value,
                f"integers of at most {INT_MAX}")
    epochs, steps = options.get("max_epochs"), options.get("log_every_n_steps", 50)
    require(_count(epochs) and epochs <= MAX_EPOCHS, "trainer.max_epochs", epochs,
            f"a positive number of epochs, at most {MAX_EPOCHS:,}")
    require(_count(steps), "trainer.log_every_n_steps", steps, "a positive integer")
