"""The orchestrator with a small test stage set: planning, hand-over, idempotence, from_run, errors."""

from __future__ import annotations

import json
import logging
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import torch

from graspal.app.orchestrator import BackendMissing, run_pipeline
from graspal.app.plugins import pipeline_order
from graspal.app.stage import Stage, StageContext
from graspal.app.stages.collect import CollectConfig
from graspal.app.stages.label import LabelConfig
from graspal.core import machine
from graspal.core.errors import InputError
from graspal.core.errors import ConfigError
from graspal.query.config import QueryConfig


class Produce(Stage):
    """A test 'collect': writes `trials` lines."""

    name, sections, Config = "collect", ("collect", "seed"), CollectConfig

    def __init__(self) -> None:
        self.calls = 0

    def run(self, ctx: StageContext) -> dict[str, Any]:
        self.calls += 1
        (ctx.out / "trials.txt").write_text("".join(f"{i}\n" for i in range(ctx.settings.trials)))
        return {"trials": ctx.settings.trials, "device": str(ctx.fabric.device)}


class Consume(Stage):
    """A test 'label': reads the collect artifacts it was handed."""

    name, after, sections, inputs, Config = "label", ("collect",), ("label",), ("collect",), LabelConfig

    def __init__(self) -> None:
        self.calls = 0

    def run(self, ctx: StageContext) -> dict[str, Any]:
        self.calls += 1
        lines = (ctx.inputs["collect"] / "trials.txt").read_text().split()
        (ctx.out / "count.json").write_text(json.dumps({"n": len(lines), "from": str(ctx.inputs["collect"])}))
        return {"n": len(lines)}


class NeedsRobot(Stage):
    """A test 'query' that needs a robot: planning refuses it without one, so it never runs."""

    name, after, sections, needs_backend, Config = "query", ("label",), ("query",), True, QueryConfig


BARE = ["~controller", "~network", "~motivator"]  # the test stages use no plugins


def stage_set() -> dict[str, Any]:
    return {"collect": Produce(), "label": Consume(), "query": NeedsRobot()}


def test_hand_over_and_manifest(make_config, tmp_path: Path) -> None:
    stages = stage_set()
    cfg = make_config([*BARE, "stages=[collect,label]", "collect.trials=7"])
    results = run_pipeline(cfg, tmp_path, stages)
    assert results["label"]["n"] == 7 and results["collect"]["device"] == "cpu"
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["stages"]["collect"]["status"] == "done"
    assert manifest["stages"]["label"]["inputs"]["collect"] == str(tmp_path / "collect")
    assert (tmp_path / "logs").is_dir()  # Fabric's CSV logger


def test_rerun_with_same_config_skips_finished_stages(make_config, tmp_path: Path) -> None:
    stages = stage_set()
    cfg = make_config([*BARE, "stages=[collect,label]", "collect.trials=3"])
    run_pipeline(cfg, tmp_path, stages)
    again = run_pipeline(cfg, tmp_path, stages)
    assert stages["collect"].calls == 1 and stages["label"].calls == 1
    assert again["label"]["n"] == 3


def test_changed_config_in_same_dir_is_refused_before_any_work(make_config, tmp_path: Path) -> None:
    stages = stage_set()
    run_pipeline(make_config([*BARE, "stages=[collect,label]", "collect.trials=3"]), tmp_path, stages)
    with pytest.raises(ConfigError, match=r"collect.trials: 3 -> 5"):
        run_pipeline(make_config([*BARE, "stages=[collect,label]", "collect.trials=5"]), tmp_path, stages)
    assert stages["collect"].calls == 1
    assert (tmp_path / "collect" / "trials.txt").read_text().split() == ["0", "1", "2"]


def test_from_run_hands_an_earlier_runs_artifacts_on(make_config, tmp_path: Path) -> None:
    stages = stage_set()
    first, second = tmp_path / "first", tmp_path / "second"
    run_pipeline(make_config([*BARE, "stages=[collect]", "collect.trials=4"]), first, stages)
    out = run_pipeline(make_config([*BARE, "stages=[label]", f"from_run={first}"]), second, stages)
    assert out["label"]["n"] == 4
    assert json.loads((second / "label" / "count.json").read_text())["from"] == str(first / "collect")
    assert not (second / "collect" / "trials.txt").exists()


def test_missing_input_names_the_stage(make_config, tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"needs the artifacts of stage 'collect'"):
        run_pipeline(make_config([*BARE, "stages=[label]"]), tmp_path, stage_set())


def test_from_run_must_be_a_run_directory(make_config, tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"from_run=.*not a graspal run directory"):
        run_pipeline(make_config([*BARE, "stages=[label]", f"from_run={tmp_path}"]), tmp_path / "new", stage_set())


def test_unknown_stage_and_missing_backend(make_config, tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"unknown stage 'colect'"):
        run_pipeline(make_config([*BARE, "stages=[colect]"]), tmp_path, stage_set())
    with pytest.raises(BackendMissing, match=r"\+backend=<dataset\|pybullet>"):
        run_pipeline(make_config([*BARE, "stages=[query]"]), tmp_path, stage_set(), ["dataset", "pybullet"])
    assert not (tmp_path / "manifest.json").exists()


def test_stages_run_in_pipeline_order_however_listed(make_config, tmp_path: Path) -> None:
    stages = stage_set()
    out = run_pipeline(make_config([*BARE, "stages=[label,collect]", "collect.trials=2"]), tmp_path, stages)
    assert list(out) == ["collect", "label"] and out["label"]["n"] == 2


def test_pipeline_order_follows_after_and_refuses_a_cycle() -> None:
    late = type("Late", (Stage,), {"name": "export", "after": ("report",)})()
    stages = {"export": late, **stage_set(), "report": Summarise()}
    assert list(pipeline_order(stages)) == ["collect", "label", "query", "report", "export"]
    first = type("First", (Stage,), {"name": "collect", "after": ("export",)})()
    second = type("Second", (Stage,), {"name": "export", "after": ("collect",)})()
    with pytest.raises(InputError, match=r"stages \['collect', 'export'\]: .* form a cycle"):
        pipeline_order({"collect": first, "export": second, "report": Summarise()})


def test_refused_plan_leaves_no_directory(make_config, tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"needs the artifacts of stage 'collect'"):
        run_pipeline(make_config([*BARE, "stages=[label]"]), tmp_path / "new", stage_set())
    assert not (tmp_path / "new").exists()


def test_range_errors_name_key_value_and_expectation(make_config, tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"collect.trials=-2: expected a positive number of trials"):
        run_pipeline(make_config([*BARE, "stages=[collect]", "collect.trials=-2"]), tmp_path, stage_set())
    assert not (tmp_path / "collect" / "trials.txt").exists()


class Summarise(Consume):
    """A test 'report': reads 'collect' when there is one, and is still runnable without."""

    name, after, sections, inputs, optional_inputs, Config = "report", ("query",), ("report",), (), ("collect",), None
    derived = True

    def run(self, ctx: StageContext) -> dict[str, Any]:
        self.calls += 1
        return {"saw": sorted(ctx.inputs)}


def test_optional_inputs_are_read_when_present_and_rerun_the_stage_when_they_change(make_config,
                                                                                   tmp_path: Path) -> None:
    stages = {**stage_set(), "report": Summarise()}
    assert run_pipeline(make_config([*BARE, "stages=[report]"]), tmp_path / "alone", stages)["report"] == {"saw": []}
    first = run_pipeline(make_config([*BARE, "stages=[collect,report]", "collect.trials=2"]), tmp_path / "a", stages)
    assert first["report"] == {"saw": ["collect"]} and stages["report"].calls == 2
    again = run_pipeline(make_config([*BARE, "stages=[report]"]), tmp_path / "a", stages)
    assert stages["report"].calls == 2 and again["report"] == {"saw": ["collect"]}  # same inputs: skipped
    later = run_pipeline(make_config([*BARE, "stages=[collect,report]", "collect.trials=2"]), tmp_path / "alone",
                         stages)  # a stage it reads was added to the run: the report is written anew, not stale
    assert stages["report"].calls == 3 and later["report"] == {"saw": ["collect"]}


def test_a_stage_gets_one_plugin_per_set_of_arguments(tmp_path: Path) -> None:
    """``ctx.plugin("network", seed=…)``: the same seed gives the same instance, another seed its own network."""
    from omegaconf import OmegaConf

    node = {"_target_": "graspal.networks.conv.ConvNet", "input_height": 24, "input_width": 32, "conv_layers": 1}
    ctx = StageContext(OmegaConf.create({"network": node}), None, tmp_path, {}, None)
    first, again, other = (ctx.plugin("network", seed=s) for s in (1, 1, 2))
    assert first is again and other is not first
    assert not all(a.equal(b) for a, b in zip(first.parameters(), other.parameters()))


class FailsFirst(Produce):
    """A test 'collect' whose first run fails, leaving an unfinished record for the next run to resume."""

    def run(self, ctx: StageContext) -> dict[str, Any]:
        if not self.calls:
            self.calls += 1
            raise RuntimeError("interrupted")
        return super().run(ctx)


@pytest.fixture
def keep_threads() -> Iterator[None]:
    """torch's thread count as it was before the test."""
    before = torch.get_num_threads()
    yield
    torch.set_num_threads(before)


def test_every_stage_records_its_thread_count_kernels_and_cpu(make_config, tmp_path: Path, monkeypatch,
                                                               keep_threads) -> None:
    monkeypatch.setenv("OMP_NUM_THREADS", "3")
    monkeypatch.delenv("MKL_NUM_THREADS", raising=False)
    torch.set_num_threads(3)
    run_pipeline(make_config([*BARE, "stages=[collect,label]", "collect.trials=2"]), tmp_path, stage_set())
    stages = json.loads((tmp_path / "manifest.json").read_text())["stages"]
    assert {n: (s["torch_threads"], s["thread_env"], s["torch_kernels"], s["cpu"]) for n, s in stages.items()} == {
        n: (3, {"OMP_NUM_THREADS": "3"}, torch.backends.cpu.get_cpu_capability(), machine.cpu())
        for n in ("collect", "label")}


@pytest.mark.parametrize("resumed_on", [1, 2])
def test_a_stage_resumed_on_another_thread_count_says_so_in_one_line(make_config, tmp_path: Path, caplog,
                                                                     keep_threads, resumed_on: int) -> None:
    stages = {**stage_set(), "collect": FailsFirst()}
    cfg = make_config([*BARE, "stages=[collect,label]", "collect.trials=2"])
    torch.set_num_threads(1)
    with pytest.raises(RuntimeError, match="interrupted"):
        run_pipeline(cfg, tmp_path, stages)
    torch.set_num_threads(resumed_on)
    with caplog.at_level(logging.WARNING, logger="graspal.app.orchestrator"):
        assert run_pipeline(cfg, tmp_path, stages)["label"]["n"] == 2  # it proceeds
    warned = [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING
              and r.name == "graspal.app.orchestrator"]
    assert warned == ([] if resumed_on == 1 else [
        "stage collect: resumed on 2 torch threads, its earlier attempt ran on 1: results may differ from an"
        " uninterrupted run's (reduction order)"])
    assert json.loads((tmp_path / "manifest.json").read_text())["stages"]["collect"]["torch_threads"] == resumed_on


@pytest.mark.parametrize(("key", "earlier", "what", "why"), [
    ("torch_kernels", "ZVECTOR", "{} kernels", "results may differ from an uninterrupted run's (rounding)"),
    ("cpu", "Other CPU (fma avx2 avx512f)", "the CPU {}", "its times, and CT with them, mix two machines'")])
def test_a_stage_resumed_on_other_kernels_or_another_cpu_says_so_in_one_line(make_config, tmp_path: Path, caplog,
                                                                             key: str, earlier: str, what: str,
                                                                             why: str) -> None:
    stages = {**stage_set(), "collect": FailsFirst()}
    cfg = make_config([*BARE, "stages=[collect,label]", "collect.trials=2"])
    with pytest.raises(RuntimeError, match="interrupted"):
        run_pipeline(cfg, tmp_path, stages)
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    manifest["stages"]["collect"][key] = earlier  # as if begun on another machine
    (tmp_path / "manifest.json").write_text(json.dumps(manifest))
    with caplog.at_level(logging.WARNING, logger="graspal.app.orchestrator"):
        assert run_pipeline(cfg, tmp_path, stages)["label"]["n"] == 2  # it proceeds
    here = {"torch_kernels": torch.backends.cpu.get_cpu_capability(), "cpu": machine.cpu()}[key]
    assert [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING
            and r.name == "graspal.app.orchestrator"] == [
        f"stage collect: resumed on {what.format(here)}, its earlier attempt ran on {earlier}: {why}"]
    assert json.loads((tmp_path / "manifest.json").read_text())["stages"]["collect"][key] == here
