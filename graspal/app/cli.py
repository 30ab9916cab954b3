"""The Hydra app of the `graspal` command: it runs the pipeline (graspal.__main__ runs the subcommands).

Exit status: 0 done; 2 bad input (one line naming the key or file, before any work; Hydra's own refusals
of an override included); 130 interrupted by SIGINT, 143 by SIGTERM (finished work is kept: rerunning the
same command resumes it).
"""

from __future__ import annotations

import os
import string
import sys
from pathlib import Path
from typing import Any

import hydra
from hydra import compose, initialize_config_module
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from hydra.core.object_type import ObjectType
from hydra.errors import HydraException
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from graspal.app.config import config_error, root_config, store
from graspal.app.help import groups_text, options_text, plugins_text, subcommands_text
from graspal.app.job_dirs import check_job_dir, check_output_dirs, discard, write_record
from graspal.app.plugins import PLUGIN_GROUPS, PRIMARY_CONFIG, plugin_options, stages
from graspal.app.schema import store_options
from graspal.core.atomic import disk_error
from graspal.core.errors import ConfigError, InputError
from graspal.core.signals import Interrupted, raise_interrupted

STAGES = stages()  # graspal's and third parties', in pipeline order
OPTIONS = plugin_options()  # likewise: every option of the plugin groups
store(STAGES)
store_options(OPTIONS)
HELP_FLAGS = ("--help", "-h")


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
OmegaConf.register_new_resolver("graspal_subcommands", subcommands_text, replace=True)


def backend_options() -> list[str]:
    """The backend options on Hydra's search path (built-in and third parties')."""
    return sorted(GlobalHydra.instance().config_loader().get_group_options("backend"))


def config_groups() -> dict[str, list[str]]:
    """Every config group but Hydra's own, with its options, read from Hydra's repository of configs as it is
    (Hydra's --help copies the whole repository for each group it lists, seconds in all)."""
    loader = GlobalHydra.instance().config_loader()
    repo = getattr(loader, "repository", loader)

    def walk(parent: str) -> dict[str, list[str]]:
        found: dict[str, list[str]] = {}
        for child in repo.get_group_options(parent, ObjectType.GROUP):
            group = f"{parent}/{child}" if parent else child
            if group != "hydra":
                found.update({group: options} if (options := repo.get_group_options(group, ObjectType.CONFIG))
                             else {})
                found.update(walk(group))
        return found

    return walk("")


def help_text(overrides: list[str]) -> str:
    """What `graspal --help` prints (the config's hydra.help.template), composed with ``overrides``."""
    with initialize_config_module(PRIMARY_CONFIG.removeprefix("pkg://"), version_base="1.3"):
        cfg = compose("config", overrides=overrides, return_hydra_config=True)
        groups = config_groups()
    template = string.Template(str(OmegaConf.select(cfg, "hydra.help.template")))
    return template.safe_substitute(APP_CONFIG_GROUPS=groups_text(groups))


@hydra.main(version_base="1.3", config_path=PRIMARY_CONFIG, config_name="config")
def app(cfg: DictConfig) -> dict[str, Any] | None:
    """Run the chosen stages into this job's output directory."""
    from graspal.app.orchestrator import run_pipeline

    raise_interrupted()
    hc = HydraConfig.get()
    root = Path(hc.runtime.output_dir)
    multirun = hc.mode == RunMode.MULTIRUN
    planned: list[bool] = []

    def accepted() -> None:
        planned.append(True)
        write_record(cfg, hc, root)

    try:
        options = {g: c for g, c in hc.runtime.choices.items() if g in PLUGIN_GROUPS and isinstance(c, str)}
        check_job_dir(root, Path(hc.sweep.dir) if multirun else None)
        results = run_pipeline(cfg, root, STAGES, backend_options(), options=options,
                               overrides=list(hc.overrides.task), record_failure=multirun, on_planned=accepted)
    except (InputError, OSError) as err:
        err = disk_error(root, err) if isinstance(err, OSError) else err
        if multirun or not isinstance(err, InputError):
            raise err  # a sweep's launcher records this job as failed and goes on with the others
        if not planned:
            discard(root)  # refused before any work: the directory is left as it was found
        print(f"graspal: {err}", file=sys.stderr)
        sys.exit(2)
    except Interrupted as stop:
        if planned:
            print(f"graspal: interrupted by {stop.name}; finished work is kept in {root}: rerun the same command"
                  " to resume", file=sys.stderr)
        else:  # while the plan was checked: no work began, nothing to resume
            if not multirun:
                discard(root)
            print(f"graspal: interrupted by {stop.name}", file=sys.stderr)
        sys.exit(128 + stop.signum)
    print(f"graspal: results in {root}")
    for stage, metrics in results.items():
        shown = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                          for k, v in metrics.items() if k != "warnings")
        print(f"  {stage}: {shown}")
        for warning in metrics.get("warnings", []):  # e.g. train's "the network has learned nothing"
            print(f"  {stage}: WARNING: {warning}")
    return results


def _compose_and_run(argv: list[str]) -> None:
    """`graspal --help` (a command of overrides alone) or the app, Hydra's refusals raised as ConfigError."""
    if any(a in HELP_FLAGS for a in argv) and not any(a.startswith("-") and a not in HELP_FLAGS for a in argv):
        try:
            print(help_text([a for a in argv if a not in HELP_FLAGS]))
        except (HydraException, OmegaConfBaseException) as err:
            raise config_error(err) from None
        return
    if os.environ.get("HYDRA_FULL_ERROR") == "1":  # the user asks for Hydra's own tracebacks
        app()
        return
    os.environ["HYDRA_FULL_ERROR"] = "1"  # Hydra raises its errors here instead of printing them in 6–10 lines
    try:
        app()
    except (HydraException, OmegaConfBaseException) as err:
        raise config_error(err) from None


MODES = {"-r": "--run", "-m": "--multirun", "-c": "--cfg", "-i": "--info", "-sc": "--shell-completion"}


def check_modes(argv: list[str]) -> None:
    """Hydra runs in one mode at a time; refuse two in one line (Hydra's own refusal is a traceback)."""
    given = list(dict.fromkeys(MODES.get(arg, arg) for arg in argv if arg in {*MODES, *MODES.values()}))
    if len(given) > 1:
        raise ConfigError(f"{' and '.join(given)}: one at a time; Hydra runs in one of the modes"
                          f" {', '.join(MODES.values())}")


def main(argv: list[str]) -> None:
    """The Hydra app on the command line ``argv`` (``sys.argv[1:]``, which Hydra reads): a refused
    configuration is one line and exit 2."""
    try:
        check_modes(argv)
        check_output_dirs(argv)
        _compose_and_run(argv)
    except InputError as err:  # Hydra's, or a sweep's job refused
        print(f"graspal: {err}", file=sys.stderr)
        sys.exit(2)
    except Interrupted as stop:  # outside a job (a sweep between its jobs): nothing to resume
        print(f"graspal: interrupted by {stop.name}", file=sys.stderr)
        sys.exit(128 + stop.signum)
