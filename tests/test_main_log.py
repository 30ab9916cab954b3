"""The main job's console and log file at tiny sizes (``make run``'s command): one line per record, each said
once, and nothing but graspal's own lines beside its progress bars.

What the test reads: the command's stdout and stderr on one pipe, in the order a terminal shows them, cut into
segments at every ``\\n`` and ``\\r`` (tqdm redraws a bar after a ``\\r``). Each segment must be one of

- blank (tqdm clears a bar's line with spaces before a log line is written above it);
- a progress-bar refresh: the whole segment is one tqdm bar of graspal's (``collect``, ``train``,
  ``query (<motivator>)``), ``<desc>: NN%|…| n/total […]``; refreshes may repeat (the same bar redrawn);
- a log record in graspal's format, ``[date time,ms][logger][LEVEL] - message``;
- the closing summary (``graspal: results in …`` and its indented ``<stage>: …`` lines).

Anything else is foreign text (pybullet's "argv[0]=" or "pybullet build time: …", a torch warning, a record's
second line). "A line twice" is two log records, or two summary lines, with the same logger, level and message
(their timestamps aside), on the console or in ``graspal.log``.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
from conftest import SMALL_QUERY, SMALL_TRAIN

MAIN_JOB = ["+backend=pybullet", "motivator=hybrid"]  # the Makefile's `make run`
TINY = ["collect.trials=24", "network=conv1", *SMALL_TRAIN, *SMALL_QUERY]
BAR = re.compile(r"(collect|train|query \([\w-]+\)): +\d+%\|[^|]*\| *\d+/\d+ \[[^\]]*\]")
RECORD = re.compile(r"\[\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d{3}\](?P<key>\[[\w.-]+\]\[[A-Z]+\] - .*)")
SUMMARY = re.compile(r"graspal: results in .+|  [\w-]+: .+")
NOTICES = ("argv[0]", "pybullet build time", "Warning:", "warnings.warn")  # the foreign text seen before


def segments(text: str) -> list[str]:
    return re.split(r"[\r\n]", text)


def kind(segment: str) -> str:
    """"blank", "bar", "record", "summary", or "foreign" (see the module's docstring)."""
    if not segment.strip():
        return "blank"
    for name, pattern in (("bar", BAR), ("record", RECORD), ("summary", SUMMARY)):
        if pattern.fullmatch(segment):
            return name
    return "foreign"


def twice(lines: list[str]) -> dict[str, int]:
    """The records and summary lines said more than once, by logger, level and message."""
    keys = [m["key"] if (m := RECORD.fullmatch(line)) else line for line in lines
            if kind(line) in ("record", "summary")]
    return {key: n for key, n in Counter(keys).items() if n > 1}


def test_the_kinds_are_told_apart() -> None:
    """The classifier on the lines a default run printed before the notices were routed."""
    assert kind("collect:   0%|          | 0/24 [00:00<?, ?trial/s]") == "bar"
    assert kind("query (hybrid): 100%|██████████| 3/3 [00:09<00:00,  3.22s/query, acc=1, s_per_query=1.71]") == "bar"
    assert kind("collect:   0%|          | 0/24 [00:00<?, ?trial/s]pybullet build time: Jan 29 2025") == "foreign"
    assert kind("argv[0]=") == "foreign"
    line = "[2026-12-23 21:20:50,368][graspal.app.orchestrator][INFO] - stage collect: starting (inputs: none)"
    assert kind(line) == "record" and kind("   ") == "blank"
    assert twice([line, line.replace("50,368", "51,002"), "collect:  50%|█| 1/2 [00:01<00:01, 1.0s/trial]"] * 2) == {
        "[graspal.app.orchestrator][INFO] - stage collect: starting (inputs: none)": 4}


@pytest.fixture(scope="module")
def main_job(tmp_path_factory: pytest.TempPathFactory) -> tuple[str, Path]:
    """The main job's console (stdout and stderr on one pipe) and its run directory."""
    cwd = tmp_path_factory.mktemp("main-log")
    run = cwd / "run"
    exe = Path(sys.executable).with_name("graspal")
    out = subprocess.run([str(exe), *MAIN_JOB, f"hydra.run.dir={run}", *TINY], cwd=cwd, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, timeout=600,
                         env={**os.environ, "PYTHONUNBUFFERED": "1"})
    assert out.returncode == 0, out.stdout[-3000:]
    return out.stdout, run


def test_nothing_but_graspals_lines_beside_its_progress_bars(main_job: tuple[str, Path]) -> None:
    console, _ = main_job
    parts = segments(console)
    assert {kind(s) for s in parts} >= {"bar", "record", "summary"}  # the bars and the log were seen
    inside = [s for s in parts if BAR.match(s) and not BAR.fullmatch(s)]
    assert not inside, f"text written inside a progress bar: {inside}"
    foreign = [s for s in parts if kind(s) == "foreign"]
    assert not foreign, f"lines not in graspal's log format: {foreign}"
    assert not [s for s in parts if kind(s) != "record" and any(n in s for n in NOTICES)]


def test_no_line_twice_on_the_console_or_in_the_log_file(main_job: tuple[str, Path]) -> None:
    console, run = main_job
    assert not twice(segments(console)), f"said more than once on the console: {twice(segments(console))}"
    logged = (run / "graspal.log").read_text().splitlines()
    assert [line for line in logged if kind(line) != "record"] == []  # one line per record
    assert not twice(logged), f"said more than once in graspal.log: {twice(logged)}"


def console_of(script: str) -> str:
    """What a fresh interpreter running ``script`` prints, stdout and stderr on one pipe."""
    out = subprocess.run([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                         timeout=120, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    assert out.returncode == 0, out.stdout
    return out.stdout


def test_pybullet_says_nothing_on_import_and_connect_but_other_c_lines_reach_the_log() -> None:
    assert console_of("from graspal.backends.pybullet.bullet import connect\nconnect().disconnect()") == ""
    script = """
import logging, os, sys
logging.basicConfig(stream=sys.stdout, format="[%(name)s][%(levelname)s] - %(message)s")
from graspal.backends.pybullet.bullet import c_output_logged
with c_output_logged(1, 2):
    os.write(1, b"argv[0]=\\n")
    os.write(2, b"b3Warning[examples/Importers/URDF.cpp,42]: no inertia\\n")
print("after")
"""
    assert console_of(script).splitlines() == [
        "[graspal.backends.pybullet.bullet][WARNING] - pybullet: b3Warning[examples/Importers/URDF.cpp,42]: no inertia",
        "after"]


BAR_SCRIPT = """
import logging, sys, warnings
logging.basicConfig(stream=sys.stdout, level=logging.INFO,
                    format="[%(asctime)s][%(name)s][%(levelname)s] - %(message)s")
from graspal.core.progress import progress
with progress(total=2, desc="collect", unit="trial") as bar:
    bar.refresh()
    logging.getLogger("graspal.app.stages.collect").info("a trial finished")
    warnings.warn("TypedStorage is deprecated.\\nIt will be removed.", UserWarning)
    bar.update(2)
warnings.warn("after the bar", UserWarning)
"""


def test_log_lines_and_warnings_go_above_an_open_bar_one_line_each() -> None:
    parts = segments(console_of(BAR_SCRIPT))
    records = [RECORD.fullmatch(s)["key"] for s in parts if kind(s) == "record"]
    assert records[:2] == ["[graspal.app.stages.collect][INFO] - a trial finished",
                           "[py.warnings][WARNING] - UserWarning: TypedStorage is deprecated. (<string>:9)"]
    during = parts[:next(i for i, s in enumerate(parts) if "after the bar" in s)]
    assert {kind(s) for s in during} <= {"blank", "bar", "record"}  # nothing foreign while the bar was open
    assert any(kind(s) == "bar" for s in during)
    assert any(s.endswith("UserWarning: after the bar") for s in parts[len(during):])  # Python's own, once closed
