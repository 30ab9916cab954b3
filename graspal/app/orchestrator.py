"""The orchestrator: checks the whole config, plans the stages, and runs them under Lightning Fabric.

The chosen stages run in pipeline order (each stage's ``after``; graspal's own: collect → label → train
→ query → report, DESIGN §1), however ``stages`` lists them. Each stage reads earlier stages' artifacts
from this run's directory or from ``from_run``, and writes its own into ``<run>/<stage>/``.
Everything that can be checked (option values, ranges, unknown keys, paths, missing inputs, a run
directory made with another config) is checked before the first stage starts, under the run
directory's lock (graspal.app.rundir), which is held until the last stage ends.
"""

from __future__ import annotations

import logging
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping

from omegaconf import DictConfig, OmegaConf

from graspal.app import schema
from graspal.app.config import FabricConfig, check_libraries, check_sections
from graspal.app.plugins import PLUGIN_GROUPS, plugin_options
from graspal.app.rundir import RunDir, StageRecord, check_dir, diff, fingerprint, paths_inside, sections_of
from graspal.app.stage import Stage, StageContext
from graspal.core import machine
from graspal.core.errors import ConfigError, InputError, require
from graspal.training.config import OWN_DIRECTORY

log = logging.getLogger(__name__)


class BackendMissing(ConfigError):
    """The chosen stages need a robot or recordings and no ``+backend=…`` was given."""


@dataclass
class Plan:
    """A stage ready to run: its context pieces and whether it is already done."""

    stage: Stage
    settings: Any
    inputs: dict[str, Path]
    record: StageRecord
    done: bool
    earlier: StageRecord | None  # its record from an unfinished earlier attempt here: this run resumes it


def record_inputs(inputs: dict[str, Path]) -> dict[str, str]:
    return {k: str(v) for k, v in inputs.items()}


CALLBACK_DIR = "train"  # where a callback's relative paths lie (graspal.app.trainer_groups.build_callbacks)


def check_callback_paths(cfg: DictConfig, root: Path) -> None:
    """The ``callbacks`` group's paths (a ModelCheckpoint's ``dirpath``) lie in the run directory, but not in the
    train stage's own directory itself (its best.ckpt and last.ckpt)."""
    own = (root / CALLBACK_DIR).resolve()
    for name, node in (cfg.get("callbacks") or {}).items():
        if isinstance(node, Mapping):
            paths = paths_inside(node, f"callbacks.{name}", root / CALLBACK_DIR, root)
            if "dirpath" in paths and Path(paths["dirpath"]).resolve() == own:
                raise ConfigError(f"callbacks.{name}.dirpath={node['dirpath']!r}: {OWN_DIRECTORY}")


def check_plugins(cfg: DictConfig) -> None:
    """Every chosen plugin's node against its class's schema (a registered plugin's class is not imported)."""
    registered = {option.target: option.config for option in plugin_options()}
    for group in PLUGIN_GROUPS:
        if cfg.get(group) is not None and (group != "backend" or schema.chosen(cfg, group)):
            schema.check(cfg[group], group, registered)


ACCELERATORS = ("auto", "cpu", "cuda", "gpu", "mps")  # Fabric's, less those graspal does not run on (tpu)
SEED_MAX = 2**32 - 1  # Fabric's seed_everything replaces a seed beyond it with a random one


def check_top_level(cfg: DictConfig, stages: Mapping[str, Stage]) -> list[str]:
    """The run's own options (seed, stages, fabric), checked together; return the chosen stages' names."""
    seed = cfg.get("seed")
    require(isinstance(seed, int) and not isinstance(seed, bool) and 0 <= seed <= SEED_MAX, "seed", seed,
            f"an integer in [0, {SEED_MAX}]")
    fabric = schema.to_schema(FabricConfig, cfg.get("fabric"), "fabric")
    require(fabric.accelerator in ACCELERATORS, "fabric.accelerator", fabric.accelerator,
            f"one of {', '.join(ACCELERATORS)}")
    names = list(cfg.stages)
    require(bool(names), "stages", names, f"at least one of {list(stages)} (they run in this order)")
    unknown = [n for n in names if n not in stages]
    if unknown:
        raise ConfigError(f"stages={names}: unknown stage {unknown[0]!r}; expected some of {list(stages)}")
    return names


def plan(cfg: DictConfig, run: RunDir, stages: Mapping[str, Stage], backend_options: list[str]) -> list[Plan]:
    """Check everything and decide, for each chosen stage, where its inputs come from."""
    names = check_top_level(cfg, stages)
    chosen = [stage for name, stage in stages.items() if name in names]  # ``stages`` is in pipeline order
    if any(s.needs_backend for s in chosen) and not schema.chosen(cfg, "backend"):
        needing = [s.name for s in chosen if s.needs_backend]
        raise BackendMissing(
            f"stages {needing} need a backend: choose one with +backend=<{'|'.join(backend_options)}>,"
            f" e.g. `graspal +backend=pybullet motivator=hybrid`"
        )
    check_plugins(cfg)
    settings_of = check_sections(cfg, stages)  # every section, whether or not its stage runs
    check_callback_paths(cfg, run.root)
    earlier = RunDir(check_dir("from_run", cfg.from_run, exists=True)) if cfg.get("from_run") else None
    if earlier is not None and not earlier.exists():
        raise ConfigError(f"from_run={str(earlier.root)!r}: not a graspal run directory (no manifest.json)")
    fingerprints: dict[str, str] = {}
    plans: list[Plan] = []
    for stage in chosen:
        settings = settings_of[stage.name]
        inputs: dict[str, Path] = {}
        input_prints: dict[str, str] = {}
        for need in (*stage.inputs, *stage.optional_inputs):
            if need in fingerprints:
                inputs[need], input_prints[need] = run.root / need, fingerprints[need]
            elif (rec := run.done(need)) is not None:
                inputs[need], input_prints[need] = run.root / need, rec.fingerprint
            elif earlier is not None and (rec := earlier.done(need)) is not None:
                inputs[need], input_prints[need] = earlier.root / need, rec.fingerprint
            elif need in stage.inputs:
                where = f"{run.root}" + (f" or from_run={earlier.root}" if earlier else "")
                raise ConfigError(
                    f"stage {stage.name!r} needs the artifacts of stage {need!r}, which are not in {where}:"
                    f" add {need!r} to stages, or point from_run at a run that has them"
                )
        sections = stage.fingerprinted(sections_of(cfg, stage.sections_for(cfg, settings)))
        fp = fingerprint(sections, input_prints)
        old = run.record(stage.name)
        if old is not None and old.fingerprint != fp and stage.derived:
            old = None  # made from the other artifacts alone (a report): written anew, nothing is lost
        if old is not None and old.fingerprint != fp:
            changes = diff(old.config, sections) or [f"inputs: {old.inputs} -> {record_inputs(inputs)}"]
            raise ConfigError(
                f"{run.root / stage.name} was made with another config ({'; '.join(changes[:5])}):"
                f" use a new run directory, or from_run={run.root} to start from its artifacts"
            )
        fingerprints[stage.name] = fp
        record = StageRecord("running", fp, sections, record_inputs(inputs))
        done = old is not None and run.done(stage.name) is not None  # its directory deleted: run it again
        plans.append(Plan(stage, settings, inputs, record, done, None if done else old))
    check_libraries(cfg, stages, settings_of)
    return plans


THREAD_ENV = ("OMP_NUM_THREADS", "MKL_NUM_THREADS")  # the environment variables that set torch's thread count


def threads() -> tuple[int, dict[str, str]]:
    """torch's intra-op thread count, and those of THREAD_ENV that are set."""
    import torch  # loaded with Lightning when a run starts, not by `graspal --help`

    return torch.get_num_threads(), {k: os.environ[k] for k in THREAD_ENV if k in os.environ}


RESUMED = (  # what a resumed stage may run on otherwise than its earlier attempt, and what that changes
    ("torch_threads", "{} torch threads", "results may differ from an uninterrupted run's (reduction order)"),
    ("torch_kernels", "{} kernels", "results may differ from an uninterrupted run's (rounding)"),
    ("cpu", "the CPU {}", "its times, and CT with them, mix two machines'"),
)


def _warn_resumed_elsewhere(name: str, earlier: StageRecord, now: StageRecord) -> None:
    """One warning line for each of RESUMED that the earlier attempt recorded otherwise (0, "": not recorded)."""
    for key, what, why in RESUMED:
        before, after = getattr(earlier, key), getattr(now, key)
        if before not in (0, "", after):
            log.warning("stage %s: resumed on %s, its earlier attempt ran on %s: %s", name, what.format(after), before,
                        why)


def route_lightning() -> None:
    """Lightning's log records through graspal's handlers alone, each printed once in graspal's format: the
    ``lightning`` logger's own console handler (its "INFO: …" copies) is removed once Lightning is imported."""
    import lightning  # noqa: F401  its import adds the handler

    own = logging.getLogger("lightning")
    for handler in list(own.handlers):
        own.removeHandler(handler)


def make_fabric(cfg: DictConfig, root: Path) -> Any:
    """Lightning Fabric: device placement (GPU when present), precision, seeding, and the run's loggers
    (graspal.app.loggers, under ``<root>/logs/``), which receive the resolved config as hyperparameters.

    Its cluster environment is Lightning's plain one, as the Trainer's (graspal.training.trainer says why).
    """
    from lightning.fabric import Fabric
    from lightning.fabric.plugins.environments import LightningEnvironment

    from graspal.app.loggers import build_loggers, log_config

    loggers = build_loggers(cfg.get("logger"), root)
    try:
        fabric = Fabric(accelerator=cfg.fabric.accelerator, devices=1, precision=cfg.fabric.precision,
                        loggers=loggers, plugins=[LightningEnvironment()])
    except (ValueError, RuntimeError) as err:  # an unknown precision, an accelerator this machine lacks
        raise ConfigError(f"fabric (accelerator={cfg.fabric.accelerator!r}, precision={cfg.fabric.precision!r}):"
                          f" {str(err).splitlines()[0]}") from None
    fabric.seed_everything(int(cfg.seed), verbose=False)
    log_config(loggers, OmegaConf.to_container(cfg, resolve=True))
    return fabric


def run_pipeline(
    cfg: DictConfig, root: Path, stages: Mapping[str, Stage], backend_options: list[str] | None = None, *,
    options: Mapping[str, str] | None = None, overrides: list[str] | None = None, record_failure: bool = False,
    on_planned: Callable[[], None] | None = None,
) -> dict[str, dict[str, Any]]:
    """Lock the run directory, plan, then run every chosen stage that is not already done; return each
    stage's figures.

    ``options`` (plugin group -> option chosen) and ``overrides`` are the command line's, recorded with
    each stage the run makes, so that the report names what ran as the command named it. A stage that
    fails is recorded as failed with its reason; so is a refused plan where ``record_failure`` (a sweep's
    job, whose directory the launcher made: the report shows why it has no results). ``on_planned`` runs
    once everything is checked, before the first stage (the command line records its config then).
    """
    run = RunDir(check_dir("run directory", root, exists=False))
    run.check_ours()
    with run.lock():
        try:
            plans = plan(cfg, run, stages, backend_options or [])
            route_lightning()
            fabric = make_fabric(cfg, run.root)  # before any stage: a bad fabric setting is a config error too
        except InputError as err:
            if record_failure:
                run.fail(str(err))
            raise
        if on_planned is not None:
            on_planned()
        return _run_stages(cfg, run, plans, fabric, options, overrides)


def _run_stages(cfg: DictConfig, run: RunDir, plans: list[Plan], fabric: Any, options: Mapping[str, str] | None,
                overrides: list[str] | None) -> dict[str, dict[str, Any]]:
    from graspal.app.loggers import log_row  # Lightning: loaded when a run starts, not by `graspal --help`

    results: dict[str, dict[str, Any]] = {}
    for p in plans:
        name = p.stage.name
        if p.done:
            log.info("stage %s: already done in %s (same config), skipped", name, run.root / name)
            results[name] = run.done(name).metrics  # type: ignore[union-attr]
            continue
        log.info("stage %s: starting (inputs: %s)", name, {k: str(v) for k, v in p.inputs.items()} or "none")
        p.record.options, p.record.overrides = dict(options or {}), list(overrides or [])
        p.record.task_name, p.record.tags = str(cfg.task_name), [str(t) for t in cfg.tags]
        p.record.torch_threads, p.record.thread_env = threads()
        p.record.torch_kernels, p.record.cpu = machine.kernels(), machine.cpu()
        if p.earlier is not None:
            _warn_resumed_elsewhere(name, p.earlier, p.record)
        run.write(name, p.record)
        start = time.perf_counter()
        ctx = StageContext(cfg, run, run.stage_dir(name), p.inputs, fabric, p.settings, dict(options or {}))
        try:
            metrics = p.stage.run(ctx) or {}
        except Exception as err:
            p.record.status, p.record.error = "failed", (str(err).splitlines() or [type(err).__name__])[0]
            run.write(name, p.record)
            raise
        p.record.status, p.record.metrics = "done", metrics
        p.record.seconds = round(time.perf_counter() - start, 3)
        run.write(name, p.record)
        log_row(fabric, {f"{name}/{k}": v for k, v in metrics.items() if isinstance(v, (int, float))})
        log.info("stage %s: done in %.1f s %s", name, p.record.seconds, metrics)
        results[name] = metrics
    for logger in fabric.loggers:
        logger.finalize("success")
    return results
