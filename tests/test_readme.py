"""The README's every command runs as written: its Python example in a fresh interpreter, and each shell line
with tiny sizes (README.md's own code blocks, read here, so an edit to the README is what is tested).

A shell line is run as the README writes it, its placeholders (``<run>``, ``<date>/<time>``, ``…``) filled with
the run the line before it made, and the sizes of a run brought down: ``TINY``'s overrides appended for the
stages it runs, and a sweep over episodes cut to two of them (``hydra.sweeper.params``). Lines that need what
this machine has not (a Slurm partition) are composed by Hydra, not run; ``make run`` and ``make test`` are the
Makefile's, checked for the commands the README says they are (tests/test_main_log.py runs the main job).
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO, SMALL_QUERY, SMALL_TRAIN, run_graspal
from test_main_log import MAIN_JOB

README = (REPO / "README.md").read_text()
BLOCKS = re.findall(r"^```(\w+)\n(.*?)^```", README, re.S | re.M)
TINY_COLLECT = ["collect.trials=24", "collect.workers=1", "label.train_frames=6"]
TINY = [*SMALL_TRAIN, *SMALL_QUERY]
SMALLER = {"train.trials=150,300": "train.trials=4,8"}  # sizes written into a line: the tiny collection's
TWO_EPISODES = ["seed=0", "motivator=random,me"]  # of six motivators × ten seeds: the command line wins over the preset


def shell_lines() -> list[str]:
    """Every command of the README's sh blocks: continuations joined, comments and blank lines left out."""
    lines = []
    for lang, body in BLOCKS:
        if lang == "sh":
            for line in body.replace("\\\n", " ").splitlines():
                line = re.sub(r"(^|\s)#.*$", "", line).strip()
                if line:
                    lines.append(" ".join(line.split()))
    return lines


LINES = shell_lines()


def python_example() -> str:
    return "\n".join(body for lang, body in BLOCKS if lang == "python")


def test_the_python_example_runs_in_a_fresh_interpreter(tmp_path: Path) -> None:
    out = subprocess.run([sys.executable, "-c", python_example()], cwd=tmp_path, capture_output=True, text=True,
                         timeout=300, env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert out.returncode == 0, out.stderr[-3000:]
    assert [line.split()[0] for line in out.stdout.splitlines()] == ["me", "mein", "ee", "hybrid", "random"]


def test_make_run_and_make_test_are_the_commands_the_readme_names() -> None:
    assert "make run" in LINES and "make test" in LINES
    assert f"make run # = graspal {' '.join(MAIN_JOB)}" in " ".join(README.split())
    makefile = (REPO / "Makefile").read_text()
    assert re.search(rf"^run:.*\n\t\$\(BIN\)/graspal {re.escape(' '.join(MAIN_JOB))}$", makefile, re.M)
    # every test, in two runs: the parallel one and then those marked `alone`, with nothing beside them
    assert re.search(r'^test:.*\n\t\$\(BIN\)/python -m pytest -n \$\(TEST_WORKERS\) --dist loadfile -m "not alone"\n'
                     r"\t\$\(BIN\)/python -m pytest -m alone$", makefile, re.M)
    assert "make test" in (REPO / ".ci" / "run").read_text()


def test_the_foxglove_layout_line_prints_a_file_that_exists(tmp_path: Path) -> None:
    (line,) = [line for line in LINES if line.startswith("python -c")]
    out = subprocess.run([sys.executable, *shlex.split(line)[1:]], cwd=tmp_path, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert Path(out.stdout.strip()).is_file()


def graspal_lines(*starts: str) -> list[list[str]]:
    """The README's `graspal` lines, split as the shell splits them, that start with one of ``starts``."""
    found = [shlex.split(line)[1:] for line in LINES if line.startswith("graspal ")]
    return [args for args in found if " ".join(args).startswith(starts)]


def filled(args: list[str], run: Path | None = None, sweep: Path | None = None) -> list[str]:
    """``args`` with the README's placeholders filled: a run for ``outputs/<run>``, ``…`` and
    ``outputs/graspal/<date>/<time>``, the sweep for ``outputs/graspal/multirun/<date>/<time>``."""
    out = []
    for arg in args:
        if sweep is not None:
            arg = arg.replace("outputs/graspal/multirun/<date>/<time>", str(sweep))
        if run is not None:
            arg = arg.replace("outputs/graspal/<date>/<time>", str(run)).replace("outputs/<run>", str(run))
            arg = arg.replace("…", str(run))
        assert "<" not in arg and "…" not in arg, f"a placeholder the test does not fill: {arg}"
        out.append(SMALLER.get(arg, arg))
    return out


def ran(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    out = run_graspal(*args, cwd=cwd, env={"OMP_NUM_THREADS": "1"})
    assert out.returncode == 0, f"graspal {' '.join(args)}\n{out.stderr[-3000:]}"
    return out


def test_the_sweep_over_a_recorded_run_and_its_report(tmp_path: Path, collected: Path) -> None:
    (sweep_line,) = graspal_lines("-m +backend=dataset")
    (report_line,) = set(map(tuple, graspal_lines("report")))
    sweep = tmp_path / "multirun"
    ran(*filled(sweep_line, collected), *SMALL_QUERY, f"hydra.sweep.dir={sweep}", cwd=tmp_path)
    assert sorted(p.name for p in sweep.iterdir() if p.is_dir()) == [str(n) for n in range(9)]  # 3 motivators × 3
    ran(*filled(list(report_line), sweep=sweep), cwd=tmp_path)
    assert (sweep / "report" / "report.md").is_file()


@pytest.mark.parametrize("paper", ["takahashi2018", "wong2016"])
def test_each_paper_s_commands_run_in_turn(tmp_path: Path, paper: str) -> None:
    """The dataset recorded once, then the sweep that reads it with from_run, then (Takahashi et al.) its report."""
    lines = graspal_lines(f"+backend=pybullet +experiment={paper} ", f"-m +experiment={paper} ")
    assert len(lines) == {"takahashi2018": 2, "wong2016": 3}[paper], lines
    run, sweeps = tmp_path / "dataset", []
    ran(*filled(lines[0]), *TINY_COLLECT, *TINY, f"hydra.run.dir={run}", cwd=tmp_path)
    for n, line in enumerate(lines[1:]):
        sweep = tmp_path / f"sweep{n}"
        cut = TWO_EPISODES if paper == "takahashi2018" else []
        ran(*filled(line, run), *TINY, *cut, f"hydra.sweep.dir={sweep}", cwd=tmp_path)
        sweeps.append(sweep)
    jobs = [sorted(p.name for p in sweep.iterdir() if p.is_dir()) for sweep in sweeps]
    if paper == "takahashi2018":
        assert jobs == [["0", "1"]]
        (report,) = set(map(tuple, graspal_lines("report")))  # the same line in two blocks
        ran(*filled(list(report), sweep=sweeps[0]), cwd=tmp_path)
        assert (sweeps[0] / "report" / "report.md").is_file()
    else:
        assert jobs == [["0", "1", "2"], ["0", "1", "2", "3"]]  # conv1/3/5; conv1, conv3 × two sizes


def test_the_joblib_and_albl_sweeps_run_and_the_slurm_one_composes(tmp_path: Path, collected: Path) -> None:
    (joblib,) = graspal_lines("-m hydra/launcher=joblib")
    (albl,) = graspal_lines("-m +experiment=takahashi2018_quick from_run=… motivator=albl")
    (slurm,) = graspal_lines("-m hydra/launcher=submitit_slurm")
    ran(*filled(joblib, collected), *TINY, *TWO_EPISODES, f"hydra.sweep.dir={tmp_path / 'joblib'}", cwd=tmp_path)
    assert sorted(p.name for p in (tmp_path / "joblib").iterdir() if p.is_dir()) == ["0", "1"]
    ran(*filled(albl, collected), *TINY, "seed=0", f"hydra.sweep.dir={tmp_path / 'albl'}",
        cwd=tmp_path)
    assert sorted(p.name for p in (tmp_path / "albl").iterdir() if p.is_dir()) == ["0", "1"]  # t = 1 s, 30 s
    slurm = [arg.replace("<p>", "debug") for arg in slurm if arg != "-m"]  # composed (--cfg), not run: one mode
    composed = ran(*filled(slurm, collected), "--cfg", "hydra", cwd=tmp_path)
    assert "submitit_slurm" in composed.stdout and "timeout_min: 600" in composed.stdout


def test_every_shell_line_is_one_the_tests_above_run() -> None:
    """A new command in the README needs a test that runs it: each line is claimed by one above."""
    claimed = ("make run", "make test", "python -c", "graspal -m +backend=dataset", "graspal report",
               "graspal +backend=pybullet +experiment=", "graspal -m +experiment=takahashi2018 ",
               "graspal -m +experiment=wong2016 ", "graspal -m hydra/launcher=", "graspal -m +experiment=takahashi2018_quick")
    assert [line for line in LINES if not line.startswith(claimed)] == []
