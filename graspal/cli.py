"""The `graspal` command: a Hydra app running the pipeline, `graspal report DIR…` and `graspal learnability RUN`."""

from __future__ import annotations

import logging
import sys
from pathlib import Path
from typing import Any

import hydra
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from graspal.config import root_config, store
from graspal.errors import InputError
from graspal.help import options_text, plugins_text
from graspal.plugins import PLUGIN_GROUPS, PRIMARY_CONFIG, plugin_options, stages
from graspal.schema import store_options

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

    for name in ("lightning.pytorch", "lightning.fabric"):  # their INFO lines (GPU available: …) are noise here
        logging.getLogger(name).setLevel(logging.WARNING)
    hc = HydraConfig.get()
    root = Path(hc.runtime.output_dir)
    try:
        options = {g: c for g, c in hc.runtime.choices.items() if g in PLUGIN_GROUPS and isinstance(c, str)}
        results = run_pipeline(cfg, root, STAGES, backend_options(), options=options,
                               overrides=list(hc.overrides.task))
    except InputError as err:
        if hc.mode == RunMode.MULTIRUN:
            raise  # the launcher records this job as failed and goes on with the others
        print(f"graspal: {err}", file=sys.stderr)
        sys.exit(2)
    print(f"graspal: results in {root}")
    for stage, metrics in results.items():
        shown = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                          for k, v in metrics.items() if k != "warnings")
        print(f"  {stage}: {shown}")
        for warning in metrics.get("warnings", []):  # e.g. train's "the network has learned nothing"
            print(f"  {stage}: WARNING: {warning}")
    return results


def main() -> None:
    """Entry point: `graspal report …` goes to the report writer, anything else to the Hydra app."""
    if len(sys.argv) > 1 and sys.argv[1] == "report":
        from graspal.report.cli import main as report_main

        sys.exit(report_main(sys.argv[2:]))
    if len(sys.argv) > 1 and sys.argv[1] == "learnability":
        from graspal.diagnostics.cli import main as learnability_main

        sys.exit(learnability_main(sys.argv[2:]))
    app()
