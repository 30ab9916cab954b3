"""A third party's plugin (plugins/graspal_example) is found through its entry point, as graspal's own are."""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO, SMALL_QUERY, run_graspal

from graspal.core import artifacts


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """The example plugin pip-installed into a throwaway target: PYTHONPATH that makes it installed. It is
    built from a copy: a build in the source tree leaves an egg-info there, which pytest's path for the
    plugin's own tests would then show as an installed distribution to every later test."""
    source = tmp_path_factory.mktemp("src") / "graspal_example"
    shutil.copytree(REPO / "plugins" / "graspal_example", source,
                    ignore=shutil.ignore_patterns("tests", "build", "*.egg-info", "__pycache__"))
    target = tmp_path_factory.mktemp("site")
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation", "--target",
                    str(target), str(source)], check=True, capture_output=True)
    return {"PYTHONPATH": str(target)}


def test_without_the_plugin_its_options_are_refused_with_the_list(tmp_path: Path) -> None:
    out = run_graspal("+backend=pybullet", "motivator=margin", cwd=tmp_path)
    assert out.returncode != 0
    assert "Could not find 'motivator/margin'" in out.stderr
    assert "Available options in 'motivator':" in out.stderr and "hybrid" in out.stderr


def test_installed_plugins_options_appear_in_help(installed: dict[str, str], tmp_path: Path) -> None:
    out = run_graspal("--help", cwd=tmp_path, env=installed)
    assert "motivator: albl, ee, hybrid, margin, me, medo, mein, random" in out.stdout
    assert "network: conv1, conv3, conv5, pooled_mlp" in out.stdout
    assert "Stages: collect → label → train → query → report → export" in out.stdout


def test_a_stage_registered_by_entry_point_is_ordered_and_planned(installed: dict[str, str], tmp_path: Path) -> None:
    code = ("from graspal.app.cli import STAGES; from graspal.app.config import root_config; import dataclasses;"
            "print(list(STAGES)); print([f.name for f in dataclasses.fields(root_config(STAGES))])")
    out = subprocess.run([sys.executable, "-c", code], env={**os.environ, **installed}, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    order, fields = (eval(line) for line in out.stdout.splitlines())
    assert order == ["collect", "label", "train", "query", "report", "export"]
    assert "export" in fields and fields.index("export") > fields.index("report")  # its options: the export section
    bare = run_graspal("stages=[export]", f"hydra.run.dir={tmp_path / 'bare'}", cwd=tmp_path, env=installed)
    assert bare.returncode == 2 and "stage 'export' needs the artifacts of stage 'label'" in bare.stderr
    assert not (tmp_path / "bare" / "export").exists()


def test_the_export_stage_runs_from_the_command_line(installed: dict[str, str], tmp_path: Path,
                                                     collected: Path) -> None:
    run = tmp_path / "run"
    out = run_graspal("stages=[export]", f"from_run={collected}", "export.per=frame", f"hydra.run.dir={run}",
                      cwd=tmp_path, env=installed)
    assert out.returncode == 0, out.stderr[-2000:]
    with (run / "export" / "trials.csv").open(newline="") as f:
        rows = list(csv.DictReader(f))
    train, test = (artifacts.read_samples(collected / "label", split) for split in ("train", "test"))
    assert len(rows) == len(train) + len(test) and f"export: rows={len(rows)}, per=frame" in out.stdout
    first = rows[0]
    assert (first["split"], int(first["trial"]), int(first["gamma"])) == ("train", int(train.trial[0]), int(train.y[0]))
    assert float(first["x_left"]) == float(train.g[0, 0]) and float(first["head"]) == float(train.s[0, 0])
    refused = run_graspal("stages=[export]", f"from_run={collected}", "export.per=goal", cwd=tmp_path, env=installed)
    assert refused.returncode == 2 and "export.per='goal': expected trial or frame" in refused.stderr


def test_installed_plugins_motivator_and_network_are_what_runs(installed: dict[str, str], tmp_path: Path,
                                                               collected: Path) -> None:
    run = tmp_path / "run"
    out = run_graspal("motivator=margin", "network=pooled_mlp", "stages=[query]", f"from_run={collected}",
                      *SMALL_QUERY, f"hydra.run.dir={run}", cwd=tmp_path, env=installed)
    assert out.returncode == 0, out.stderr[-2000:]
    summary = json.loads(artifacts.QUERY_SUMMARY.of_run(run).read_text())
    assert summary["motivator_target"] == "graspal_example.margin.LeastMargin" and summary["queries"] == 3
    assert artifacts.read_query_summary(run / "query").motivator == "margin"  # the option, as the command named it
    manifest = json.loads((run / "manifest.json").read_text())
    assert manifest["stages"]["query"]["config"]["network"]["_target_"] == "graspal_example.pooled_mlp.PooledMLP"
