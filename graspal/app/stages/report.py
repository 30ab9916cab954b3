"""report: this run's curves, tables and figures (the same writer as `graspal report DIR`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from graspal.app.stage import Stage, StageContext
from graspal.core.errors import require
from graspal.core.options import option
from graspal.evaluation.significance import TESTS


@dataclass
class ReportConfig:
    """report: curves, ALC tables and significance of this run (or of a sweep with `graspal report`)."""

    query_times: list[float] = option([30.0, 1.0], "t of Q_t in seconds (Takahashi et al. 2018: 30, 1)")
    test: str = option(
        "unpaired", "Table I's test: \"unpaired\" (Takahashi et al. 2018's randomization test) or \"paired\" (sign flips over seeds)")
    count_update: bool = option(
        False, "Q_t adds the network's update to CT (named Q_t+update; Takahashi et al. 2018's Q_t does not)")

    def __post_init__(self) -> None:
        for t in self.query_times:
            require(t >= 0, "query_times", self.query_times, "non-negative seconds per query")
        require(self.test in TESTS, "test", self.test, f"one of {', '.join(TESTS)}")


class Report(Stage):
    """The report stage: a one-run report of whatever this run's query and train stages recorded."""

    name = "report"
    after = ("query",)
    sections = ("report",)
    optional_inputs = ("train", "query")  # a rerun after either changed writes the report anew
    derived = True  # made from the recorded runs alone: rewritten, never refused
    Config = ReportConfig

    def run(self, ctx: StageContext) -> dict[str, Any]:
        from graspal.app.report import write_report  # matplotlib: loaded when the stage runs

        settings: ReportConfig = ctx.settings
        made = ctx.inputs.get("query", ctx.inputs.get("train"))  # the query's run (its train may be from_run's)
        run = made.parent if made is not None else ctx.run.root
        path = write_report([run], ctx.out, settings.query_times, test=settings.test,
                            count_update=settings.count_update)
        return {"report": str(path)}
