"""The report stage: curves, ALC tables and significance (Takahashi et al. 2018), training results (Wong et al.
2016). ``write_report`` (and matplotlib with it) is imported when first used, so ``graspal report --help``
starts without it."""

from typing import Any

from graspal.app.report.runs import expand_multirun, load_sweep

__all__ = ["expand_multirun", "load_sweep", "write_report"]


def __getattr__(name: str) -> Any:
    if name == "write_report":
        from graspal.app.report.writer import write_report

        return write_report
    raise AttributeError(f"module 'graspal.app.report' has no attribute {name!r}")
