"""Fault suite, numbers checked where they enter: every float option finite and in its range, every integer
one int64 holds, every array a stage loads of its dtype and finite, and a network whose weights go non-finite
stops its stage; each in one line naming the key or file (exit 2 from the command, never a signal), before
any work, with nothing recorded lost."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf
from conftest import SMALL_QUERY, SMALL_TRAIN, compose_run, run_graspal
from fault_helpers import label_copy, one_line, refused, replace_array

from graspal.app import schema

from graspal.app.api.named import motivator_named
from graspal.app.cli import STAGES
from graspal.app.commands.report import main as report_main
from graspal.app.orchestrator import run_pipeline
from graspal.app.plugins import plugin_options
from graspal.core import artifacts
from graspal.core.pool import Pool
from graspal.motivators.base import QueryContext, UpdateRule
from graspal.networks.config import ProbeConfig
from graspal.networks.conv import ConvNet
from graspal.motivators.base import x_star
from graspal.query.update import TorchUpdate

HUGE = str(10**22)


def seven(value: str) -> str:
    """A goal-sized list of one value, as an override writes it."""
    return "[" + ",".join([value] * 7) + "]"


ISSUE_NUMBERS = [  # (overrides, what the line must name): the issue's cases, each composed as the command does
    (["query.lr=inf"], ["query.lr=inf", "a finite number"]),
    (["train.optimizer.lr=inf"], ["train.optimizer.lr=inf", "a finite number"]),
    (["network.depth_min=-inf"], ["network.depth_min=-inf", "a finite number"]),
    (["network.head_scale=1e-300"], ["network.head_scale=1e-300", "[1e-06, 1e+06]"]),
    ([f"network.goal_scale={seven('inf')}"], ["network.goal_scale=[inf, inf", "finite numbers"]),
    ([f"collect.trials={HUGE}"], [f"collect.trials={HUGE}", "an integer in [-9223372036854775808"]),
    (["motivator=mein", f"motivator.radius={seven('inf')}"], ["motivator.radius=[inf"]),
    (["report.query_times=[nan]"], ["report.query_times=[nan]"]),
]


@pytest.mark.parametrize("overrides, names", ISSUE_NUMBERS, ids=[" ".join(o) for o, _ in ISSUE_NUMBERS])
def test_a_number_out_of_range_is_refused_in_one_line_before_any_work(tmp_path: Path, overrides: list[str],
                                                                      names: list[str]) -> None:
    section = overrides[-1].split(".")[0]  # its stage's section is checked first, a plugin's before any stage
    stage = section if section in STAGES else "collect"
    cfg = compose_run(["+backend=pybullet", f"stages=[{stage}]", "collect.trials=2", *overrides])
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), *names)
    assert not (tmp_path / "run" / "manifest.json").exists()


def nested(values: dict[str, Any]) -> dict[str, Any]:
    """``{"probes.scale": 1}`` as the node ``{"probes": {"scale": 1}}``."""
    node: dict[str, Any] = {}
    for key, value in values.items():
        *parents, last = key.split(".")
        inner = node
        for part in parents:
            inner = inner.setdefault(part, {})
        inner[last] = value
    return node


def checked(section: str, option: str | None, values: dict[str, Any]) -> Any:
    """The section's options checked as the run's plan checks them: a stage's Config, or the plugin option
    ``section=option`` with ``values`` over its defaults."""
    if option is None:
        return schema.to_schema(STAGES[section].Config, nested(values), section)
    chosen = next(o for o in plugin_options() if (o.group, o.name) == (section, option))
    return schema.check(OmegaConf.merge(schema.option_node(chosen), nested(values)), section)


INF, NAN = math.inf, math.nan
BAD_VALUES = [  # (section, plugin option or None for a stage's, values, what the line must name)
    ("query", None, {"lr": -INF}, ["query.lr=-inf"]),
    ("query", None, {"lr": NAN}, ["query.lr=nan"]),
    ("query", None, {"budget": 10**22}, [f"query.budget={HUGE}", "int64"]),
    ("query", None, {"subset_size": -10**22}, [f"query.subset_size=-{HUGE}"]),
    ("train", None, {"optimizer.eps": NAN}, ["train.optimizer.eps=nan"]),
    ("train", None, {"optimizer.weight_decay": INF}, ["train.optimizer.weight_decay=inf"]),
    ("train", None, {"subsample": NAN}, ["train.subsample=nan"]),
    ("collect", None, {"novel_fraction": NAN}, ["collect.novel_fraction=nan"]),
    ("label", None, {"train_frames": 10**22}, [f"label.train_frames={HUGE}"]),
    ("report", None, {"query_times": [30.0, INF]}, ["report.query_times=[30.0, inf]", "finite numbers"]),
    ("network", "conv3", {"depth_max": INF}, ["network.depth_max=inf"]),
    ("network", "conv3", {"depth_fill": NAN}, ["network.depth_fill=nan"]),
    ("network", "conv3", {"depth_min": -1.0}, ["network.depth_min=-1.0", "≥ 0 m"]),
    ("network", "conv3", {"depth_max": 0.3000001}, ["network.depth_max=0.3000001", "depth_min + 0.001"]),
    ("network", "conv3", {"head_scale": 1e300}, ["network.head_scale=1e+300", "[1e-06, 1e+06]"]),
    ("network", "conv3", {"head_offset": NAN}, ["network.head_offset=nan"]),
    ("network", "conv3", {"goal_scale": [1e-300] * 7}, ["network.goal_scale=[1e-300", "scales in [1e-06, 1e+06]"]),
    ("network", "conv3", {"goal_offset": [1e300] * 7}, ["network.goal_offset=[1e+300", "within ±1e+06"]),
    ("network", "conv3", {"probes.scale": INF}, ["network.probes.scale=inf"]),
    ("network", "conv3", {"probes.pivot": [NAN, 0.0, 0.8]}, ["network.probes.pivot=[nan, 0.0, 0.8]"]),
    ("network", "conv3", {"probes.grid": [10**22, 5]}, [f"network.probes.grid=[{HUGE}, 5]", "integers in"]),
    ("network", "conv3", {"input_height": 10**6}, ["network.input_height=1000000", "1..4096"]),
    ("network", "conv3", {"hidden": 10**12}, ["network.hidden=1000000000000", "at most 268435456 weights"]),
    ("network", "conv3", {"hidden": 10**22}, [f"network.hidden={HUGE}", "int64"]),
    ("network", "conv1", {"input_height": 4096, "input_width": 4096}, ["network.hidden=256", "on 4096×4096 images"]),
    ("motivator", "albl", {"query_time": NAN}, ["motivator.query_time=nan"]),
    ("motivator", "albl", {"p_min": INF}, ["motivator.p_min=inf"]),
    ("motivator", "mein", {"samples": 10**9}, ["motivator.samples=1000000000", "1..10000"]),
    ("motivator", "medo", {"passes": 10**9}, ["motivator.passes=1000000000", "1..10000"]),
    ("backend", "pybullet", {"camera.far": INF}, ["backend.camera.far=inf", "a finite number"]),
    ("backend", "pybullet", {"robot.home": [NAN, 0.3, 0.3]}, ["backend.robot.home=[nan, 0.3, 0.3]"]),
    ("controller", "reach", {"gain": INF}, ["controller.gain=inf"]),
]


@pytest.mark.parametrize("section, option, values, names", BAD_VALUES,
                         ids=[f"{s}{'=' + o if o else ''} {v}" for s, o, v, _ in BAD_VALUES])
def test_every_float_is_finite_and_every_integer_an_int64_with_its_options_range(
        section: str, option: str | None, values: dict[str, Any], names: list[str]) -> None:
    refused(lambda: checked(section, option, values), *names)


@pytest.mark.parametrize("given", [False, True], ids=["default", "given"])
def test_albl_query_time_may_be_infinite_where_its_option_says_so(given: bool) -> None:
    values = {"query_time": INF} if given else {}
    assert checked("motivator", "albl", values).query_time == INF


def test_the_command_refuses_an_integer_beyond_int64_in_one_line(tmp_path: Path) -> None:
    """collect.trials=10**22 gave an OverflowError traceback from the collect stage, its run begun."""
    out = run_graspal("+backend=pybullet", "stages=[collect,label]", f"collect.trials={HUGE}",
                      f"hydra.run.dir={tmp_path / 'run'}", cwd=tmp_path)
    one_line(out, 2, f"collect.trials={HUGE}", "int64")
    assert not (tmp_path / "run" / "manifest.json").exists() and not (tmp_path / "run" / "collect").exists()


def _first(value: float) -> Callable[[np.ndarray], np.ndarray]:
    def change(array: np.ndarray) -> np.ndarray:
        array = array.copy()
        array.flat[0] = value
        return array
    return change


BAD_ARRAYS: dict[str, tuple[str, Callable[[np.ndarray], np.ndarray], str]] = {  # (array, change, named)
    "a NaN goal": ("g", _first(np.nan), "array g holds 1 non-finite value(s), the first in row 0"),
    "an infinite goal": ("g", _first(-np.inf), "array g holds 1 non-finite"),
    "an infinite head angle": ("s", _first(np.inf), "array s holds 1 non-finite"),
    "a NaN frame time": ("t", _first(np.nan), "array t holds 1 non-finite"),
    "an infinite depth": ("z", _first(np.inf), "array z holds 1 infinite depth(s)"),
    "all depth NaN": ("z", lambda z: np.full_like(z, np.nan), "array z holds no depth at all"),
    "int64 depth": ("z", lambda z: np.nan_to_num(z).astype(np.int64), "array z of dtype int64"),
    "integer goals": ("g", lambda g: g.astype(np.int32), "array g of dtype int32"),
    "labels as floats": ("y", lambda y: y.astype(np.float64), "array y of dtype float64"),
    "trial ids as floats": ("trial", lambda t: t + 0.5, "array trial of dtype float64"),
    "targets as numbers": ("target", lambda t: np.arange(len(t)), "array target of dtype int64"),
}


@pytest.mark.parametrize("case", list(BAD_ARRAYS))
def test_an_array_of_the_wrong_dtype_or_not_finite_is_refused_naming_the_file_and_array(
        tmp_path: Path, collected: Path, case: str) -> None:
    name, change, named = BAD_ARRAYS[case]
    earlier = label_copy(collected, tmp_path)
    path = earlier / "label" / "train.npz"
    replace_array(path, name, change)
    refused(lambda: artifacts.read_samples(earlier / "label", "train"), str(path), named)


def test_a_query_on_a_nan_goal_in_the_pool_exits_2_naming_it(tmp_path: Path, collected: Path) -> None:
    """It ran to exit 0 on the NaN (the curve learned from it)."""
    earlier = label_copy(collected, tmp_path)
    replace_array(earlier / "label" / "train.npz", "g", _first(np.nan))
    before = (earlier / "manifest.json").read_bytes()
    out = run_graspal("stages=[query]", *SMALL_QUERY, f"from_run={earlier}", f"hydra.run.dir={tmp_path / 'run'}",
                      cwd=tmp_path)
    one_line(out, 2, str(earlier / "label" / "train.npz"), "array g holds 1 non-finite")
    record = json.loads((tmp_path / "run" / "manifest.json").read_text())["stages"]["query"]
    assert record["status"] == "failed" and "array g" in record["error"]
    assert (earlier / "manifest.json").read_bytes() == before


@pytest.mark.parametrize("name, value", [("g", np.nan), ("s", np.inf)], ids=["NaN goal", "inf head angle"])
def test_train_on_a_non_finite_input_is_refused_not_a_segfault(tmp_path: Path, collected: Path, name: str,
                                                               value: float) -> None:
    """Goal probes on a NaN goal crashed torch's grid_sample (exit 139), the manifest left "running"."""
    earlier = label_copy(collected, tmp_path)
    replace_array(earlier / "label" / "train.npz", name, _first(value))
    cfg = compose_run(["stages=[train]", *SMALL_TRAIN, f"from_run={earlier}"])
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), str(earlier / "label" / "train.npz"),
            f"array {name} holds 1 non-finite")
    record = json.loads((tmp_path / "run" / "manifest.json").read_text())["stages"]["train"]
    assert record["status"] == "failed" and f"array {name}" in record["error"]


def test_query_on_a_non_finite_test_set_is_refused_naming_it(tmp_path: Path, collected: Path) -> None:
    earlier = label_copy(collected, tmp_path)
    replace_array(earlier / "label" / "test.npz", "g", _first(np.nan))
    cfg = compose_run(["stages=[query]", *SMALL_QUERY, f"from_run={earlier}"])
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), str(earlier / "label" / "test.npz"), "array g")
    assert not (tmp_path / "run" / "query" / "state.pt").exists()


@pytest.mark.parametrize("cut, overrides, named", [
    (True, [], "depth images of 10×10 px, but the network takes 120×160"),
    (False, ["network.input_height=60", "network.input_width=80", "network.probes.enabled=false"],
     "depth images of 120×160 px, but the network takes 60×80"),
], ids=["10×10 depth in train.npz", "network.input_height=60"])
def test_depth_of_another_size_than_the_network_is_refused_naming_its_keys(
        tmp_path: Path, collected: Path, cut: bool, overrides: list[str], named: str) -> None:
    earlier = label_copy(collected, tmp_path)
    if cut:
        replace_array(earlier / "label" / "train.npz", "z", lambda z: z[:, :10, :10])
    cfg = compose_run(["stages=[train]", *SMALL_TRAIN, f"from_run={earlier}", *overrides])
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), named, "network.input_height")


def _finite_weights(path: Path) -> bool:
    weights = torch.load(path, map_location="cpu", weights_only=True)["state_dict"]
    return all(bool(w.isfinite().all()) for w in weights.values() if w.is_floating_point())


@pytest.mark.parametrize("batch, when", [("32", "at epoch 1, step 2"), ("1000", "in epoch 1 (validation loss")],
                         ids=["several steps an epoch", "one step an epoch"])
def test_training_that_diverges_stops_naming_the_learning_rate(tmp_path: Path, collected: Path, batch: str,
                                                               when: str) -> None:
    cfg = compose_run(["stages=[train]", *SMALL_TRAIN, f"train.batch_size={batch}", "train.optimizer.lr=1e30",
                       f"from_run={collected}"])
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), "train.optimizer.lr=1e+30", when)
    record = json.loads((tmp_path / "run" / "manifest.json").read_text())["stages"]["train"]
    assert record["status"] == "failed" and "train.optimizer.lr" in record["error"]
    for name in ("best.ckpt", "last.ckpt"):  # no checkpoint keeps non-finite weights
        path = tmp_path / "run" / "train" / name
        assert not path.exists() or _finite_weights(path)


def test_a_query_whose_update_diverges_stops_naming_query_lr(tmp_path: Path, collected: Path) -> None:
    cfg = compose_run(["stages=[query]", *SMALL_QUERY, "query.lr=1e30", f"from_run={collected}"])
    refused(lambda: run_pipeline(cfg, tmp_path / "run", STAGES), "query.lr=1e+30", "non-finite")
    assert not (tmp_path / "run" / "query" / "state.pt").exists()  # no query recorded with NaN weights


def test_the_update_checks_the_weights_after_its_steps_and_a_sane_one_passes() -> None:
    network, pool = small_network_and_pool()
    TorchUpdate(network, "adam", 1e-4, 4)(network, pool, np.arange(8), 3, torch.Generator().manual_seed(0))
    assert all(bool(p.isfinite().all()) for p in network.parameters())
    refused(lambda: TorchUpdate(network, "adam", 1e30, 4)(network, pool, np.arange(8), 3,
                                                         torch.Generator().manual_seed(0)), "query.lr=1e+30")


def small_network_and_pool() -> tuple[ConvNet, Pool]:
    """A 1-conv network and eight samples of its input size, half of each label."""
    network = ConvNet(ConvNet.Config(conv_layers=1, input_height=24, input_width=32, hidden=16), seed=0)
    rng = np.random.default_rng(0)
    pool = Pool(torch.as_tensor(rng.uniform(0.4, 1.5, (8, 24, 32)), dtype=torch.float32),
                torch.as_tensor(rng.normal(size=(8, 7)), dtype=torch.float32), torch.zeros(8, 1),
                torch.as_tensor([0, 1] * 4))
    return network, pool


@pytest.mark.parametrize("name, value", [("g", np.nan), ("s", np.inf)], ids=["NaN goal", "inf head angle"])
def test_goal_probes_refuse_a_point_that_projects_to_no_pixel_not_a_segfault(name: str, value: float) -> None:
    """A live robot's goal reaches the network without a file's checks; grid_sample would read out of bounds."""
    _, pool = small_network_and_pool()
    network = ConvNet(ConvNet.Config(conv_layers=1, input_height=24, input_width=32, hidden=16,
                                     probes=ProbeConfig(enabled=True)), seed=0)
    inputs = {"z": pool.z[:4], "g": pool.g[:4].clone(), "s": pool.s[:4].clone()}
    inputs[name][1, 0] = value
    with torch.no_grad():
        refused(lambda: network(inputs["z"], inputs["g"], inputs["s"]), "goal probes", "1 of 4 samples",
                "finite goals g")


def test_ee_s_look_ahead_that_diverges_stops_naming_query_lr() -> None:
    network, pool = small_network_and_pool()
    rows = np.arange(8)
    context = QueryContext(pool.candidates(rows[2:]), pool.candidates(rows), UpdateRule("adam", 1e30, 1), 4,
                           torch.Generator().manual_seed(0), pool.candidates(rows[:2]), pool.y[:2])
    scores = motivator_named("ee").scores(network, context)
    assert not bool(scores.isfinite().all())  # the look-ahead's steps at lr = 1e30 overflow
    refused(lambda: x_star(scores, 6, "ee", 1e30), "query.lr=1e+30", "motivator ee's scores", "of 6 not finite")


def test_graspal_report_refuses_a_nan_query_time_in_one_line(tmp_path: Path, collected: Path) -> None:
    out = run_graspal("report", str(collected), "--query-time", "nan", cwd=tmp_path)
    one_line(out, 2, "--query-time nan", "finite non-negative seconds")
    assert not (collected / "report").exists()


@pytest.mark.parametrize("value", ["inf", "-inf", "-1"])
def test_report_refuses_a_query_time_that_is_not_finite_non_negative_seconds(
        tmp_path: Path, capsys: pytest.CaptureFixture, value: str) -> None:
    rc = report_main([str(tmp_path), "--query-time", "30", f"--query-time={value}"])
    one_line((rc, capsys.readouterr().err), 2, f"--query-time {float(value)}")
    assert not (tmp_path / "report").exists()
