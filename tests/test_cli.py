"""The `graspal` command as a new user meets it: help, the bare call, and bad configs."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO, run_graspal
from fault_helpers import said

import graspal


def test_help_lists_every_group_and_option(tmp_path: Path) -> None:
    out = run_graspal("--help", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    for line in (
        "backend: dataset, pybullet",
        "controller: compress, grasp, reach",
        "network: conv1, conv3, conv5",
        "motivator: albl, ee, hybrid, me, medo, mein, random",
    ):
        assert line in out.stdout
    assert "experiment:" in out.stdout and "takahashi2018" in out.stdout


def test_help_starts_without_torch_lightning_matplotlib_or_pybullet(tmp_path: Path) -> None:
    """--help reads the options alone: the libraries a stage needs load when the stage runs."""
    heavy = ("torch", "lightning", "matplotlib", "pybullet")
    out = subprocess.run(
        [sys.executable, "-c", f"import sys; sys.modules.update(dict.fromkeys({heavy!r})); "
         "sys.argv = ['graspal', '--help']; from graspal.__main__ import main; main()"],
        cwd=tmp_path, capture_output=True, text=True,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert "motivator: albl, ee, hybrid, me, medo, mein, random" in out.stdout


def test_bare_graspal_says_in_one_line_how_to_choose_a_backend(tmp_path: Path) -> None:
    out = run_graspal(cwd=tmp_path)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "+backend=<dataset|pybullet" in lines[0], out.stderr
    assert not list(tmp_path.iterdir()), "outputs/<task>/<date>/<time>/graspal.log left behind"


def bad(*overrides: str, cwd: Path) -> str:
    """stderr of a run refused for a bad config (exit 2), less banners and log lines, after checking that it left
    nothing behind."""
    out = run_graspal("+backend=pybullet", *overrides, cwd=cwd)
    assert out.returncode == 2, out.stderr[-2000:]
    assert not list(cwd.iterdir()), "a refused run left files behind"
    return "\n".join(said(out.stderr))


def test_unknown_option_lists_the_available_ones(tmp_path: Path) -> None:
    err = bad("motivator=nope", cwd=tmp_path)
    assert ("motivator=nope: Could not find 'motivator/nope'. Available options in 'motivator': albl, ee, hybrid, me,"
            " medo, mein, random") in err
    assert len(err.strip().splitlines()) == 1, err


def test_wrong_type_names_the_key(tmp_path: Path) -> None:
    err = bad("collect.trials=many", cwd=tmp_path)
    assert err.strip() == "graspal: collect.trials='many': expected int", err


def test_negative_count_names_key_value_and_expectation(tmp_path: Path) -> None:
    err = bad("collect.trials=-3", cwd=tmp_path)
    assert "collect.trials=-3: expected a positive number of trials" in err
    assert len(err.strip().splitlines()) == 1, err


def test_unknown_keys_are_refused(tmp_path: Path) -> None:
    assert "trails" in bad("collect.trails=3", cwd=tmp_path)
    err = bad("+motivator.passes_typo=3", cwd=tmp_path)
    assert "motivator.passes_typo: unknown key" in err and len(err.strip().splitlines()) == 1, err


def test_non_editable_wheel_ships_its_config(tmp_path: Path) -> None:
    wheels = tmp_path / "wheels"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "-w", str(wheels), str(REPO)],
        check=True, capture_output=True,
    )
    (wheel,) = wheels.glob("graspal-*.whl")
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target), str(wheel)],
        check=True, capture_output=True,
    )
    out = subprocess.run(
        [sys.executable, "-c", "import graspal, sys; print(graspal.__file__); sys.argv=['graspal','--help'];"
         "from graspal.__main__ import main; main()"],
        cwd=tmp_path, env={"PYTHONPATH": str(target), "PATH": "/usr/bin:/bin"}, capture_output=True, text=True,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines()[0].startswith(str(target))
    assert "motivator: albl, ee, hybrid, me, medo, mein, random" in out.stdout


@pytest.mark.parametrize("flag", ["--version", "-V"])
def test_version_names_graspal_s_own(tmp_path: Path, flag: str) -> None:
    out = run_graspal(flag, cwd=tmp_path)
    assert out.returncode == 0 and out.stdout.startswith(f"graspal {graspal.__version__} (Hydra "), out.stderr


def test_task_name_names_the_default_output_directory(tmp_path: Path) -> None:
    out = run_graspal("task_name=demo", "--cfg", "all", "--resolve", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    when = r"\d{4}-\d\d-\d\d/\d\d-\d\d-\d\d"
    assert re.search(rf"\n  run:\n    dir: outputs/demo/{when}\n", out.stdout), out.stdout[:3000]
    assert re.search(rf"\n  sweep:\n    dir: outputs/demo/multirun/{when}\n", out.stdout), out.stdout[:3000]
