"""The `graspal` command: a Hydra app running the pipeline, `graspal report DIR…`, `graspal learnability RUN` and
`graspal evaluate TRAINED NOVEL`.

Exit status: 0 done; 2 bad input (one line naming the key or file, before any work); 130 interrupted
by SIGINT, 143 by SIGTERM (finished work is kept: rerunning the same command resumes it).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import hydra
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from graspal import __version__
from graspal.atomic import disk_error
from graspal.config import root_config, store
from graspal.errors import InputError
from graspal.help import options_text, plugins_text
from graspal.plugins import PLUGIN_GROUPS, PRIMARY_CONFIG, plugin_options, stages
from graspal.job_dirs import check_job_dir, check_output_dirs, write_record
from graspal.schema import store_options
from graspal.signals import Interrupted, raise_interrupted

STAGES = stages()  # graspal's and third parties', in pipeline order
OPTIONS = plugin_options()  # likewise: every option of the plugin groups
store(STAGES)
store_options(OPTIONS)


def options_help(*, _root_: DictConfig) -> str:
    """--help's list of every option of the composed config, with its value and description."""
    cfg = OmegaConf.to_container(_root_, resolve=False)
    choices = cfg.pop("hydra")["runtime"]["choices"]  # type: ignore[union-attr]
    text = options_text(root_config(STAGES), cfg, choices, PLUGIN_GROUPS, OPTIONS)  # type: ignore[arg-type]
    return text.replace("$", "$$")  # Hydra fills its help template with string.Template


# For --help's template (conf/app/config.yaml).
OmegaConf.register_new_resolver("graspal_stages", lambda: " → ".join(STAGES), replace=True)
OmegaConf.register_new_resolver("graspal_plugins", lambda: plugins_text(OPTIONS).replace("$", "$$"),
                                replace=True)
OmegaConf.register_new_resolver("graspal_options", options_help, replace=True)


def backend_options() -> list[str]:
    """The backend options on Hydra's search path (built-in and third parties')."""
    return sorted(GlobalHydra.instance().config_loader().get_group_options("backend"))


@hydra.main(version_base="1.3", config_path=PRIMARY_CONFIG, config_name="config")
def app(cfg: DictConfig) -> dict[str, Any] | None:
    """Run the chosen stages into this job's output directory."""
    from graspal.orchestrator import run_pipeline

    hc = HydraConfig.get()
    root = Path(hc.runtime.output_dir)
    multirun = hc.mode == RunMode.MULTIRUN
    try:
        options = {g: c for g, c in hc.runtime.choices.items() if g in PLUGIN_GROUPS and isinstance(c, str)}
        check_job_dir(root, Path(hc.sweep.dir) if multirun else None)
        results = run_pipeline(cfg, root, STAGES, backend_options(), options=options,
                               overrides=list(hc.overrides.task), record_failure=multirun,
                               on_planned=lambda: write_record(cfg, hc, root))
    except (InputError, OSError) as err:
        err = disk_error(root, err) if isinstance(err, OSError) else err
        if multirun or not isinstance(err, InputError):
            raise err  # a sweep's launcher records this job as failed and goes on with the others
        print(f"graspal: {err}", file=sys.stderr)
        sys.exit(2)
    except Interrupted as stop:
        print(f"graspal: interrupted by {stop.name}; finished work is kept in {root}: rerun the same command"
              " to resume", file=sys.stderr)
        sys.exit(128 + stop.signum)
    print(f"graspal: results in {root}")
    for stage, metrics in results.items():
        shown = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                          for k, v in metrics.items() if k != "warnings")
        print(f"  {stage}: {shown}")
        for warning in metrics.get("warnings", []):  # e.g. train's "the network has learned nothing"
            print(f"  {stage}: WARNING: {warning}")
    return results


def _subcommand(run: Any, argv: list[str]) -> int:
    try:
        return int(run(argv))
    except (InputError, OSError) as err:
        print(f"graspal {sys.argv[1]}: {disk_error(Path('.'), err) if isinstance(err, OSError) else err}",
              file=sys.stderr)
        return 2


def main() -> None:
    """Entry point: `graspal report …` goes to the report writer, anything else to the Hydra app."""
    raise_interrupted()
    try:
        if sys.argv[1:] in (["--version"], ["-V"]):  # graspal's, not Hydra's (Hydra's --version names Hydra)
            print(f"graspal {__version__} (Hydra {hydra.__version__})")
            sys.exit(0)
        if len(sys.argv) > 1 and sys.argv[1] == "report":
            from graspal.report.cli import main as report_main

            sys.exit(_subcommand(report_main, sys.argv[2:]))
        if len(sys.argv) > 1 and sys.argv[1] == "learnability":
            from graspal.diagnostics.cli import main as learnability_main

            sys.exit(_subcommand(learnability_main, sys.argv[2:]))
        if len(sys.argv) > 1 and sys.argv[1] == "evaluate":
            from graspal.training.cli import main as evaluate_main

            sys.exit(_subcommand(evaluate_main, sys.argv[2:]))
        try:
            check_output_dirs(sys.argv[1:])
        except InputError as err:
            print(f"graspal: {err}", file=sys.stderr)
            sys.exit(2)
        app()
    except Interrupted as stop:  # outside a job (composing the config, a report): nothing to resume
        print(f"graspal: interrupted by {stop.name}", file=sys.stderr)
        sys.exit(128 + stop.signum)
