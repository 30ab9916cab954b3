"""report: this run's curves, tables and figures (the same writer as `graspal report DIR`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from graspal.config import ReportConfig
from graspal.orchestrator import StageContext
from graspal.report import write_report


class Report:
    """The report stage: a one-run report of whatever this run's query and train stages recorded."""

    name = "report"
    sections = ("report",)
    inputs = ()
    optional_inputs = ("train", "query")  # a rerun after either changed writes the report anew
    derived = True  # made from the recorded runs alone: rewritten, never refused
    needs_backend = False
    Config = ReportConfig

    def run(self, ctx: StageContext) -> dict[str, Any]:
        settings: ReportConfig = ctx.settings
        runs = sorted({str(path.parent) for path in ctx.inputs.values()}) or [str(ctx.run.root)]
        path = write_report([Path(r) for r in runs], ctx.out, settings.query_times, test=settings.test,
                            count_update=settings.count_update)
        return {"report": str(path)}
