"""`graspal --help` and each subcommand's, as a new user reads them: every subcommand listed, a typo answered
with the closest one, each help free of torch, Lightning and pybullet, every option's default said, no markup
and no description cut short. How long each help takes is measured by benchmarks/bench_help.py, not here."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import run_graspal
from fault_helpers import BLOCKED, one_line

from graspal.app.help import SUBCOMMANDS

HELPS = ["", *SUBCOMMANDS]


@pytest.mark.parametrize("command", HELPS, ids=lambda c: c or "graspal")
def test_each_help_loads_neither_torch_lightning_nor_pybullet_and_writes_nothing(tmp_path: Path, command: str) -> None:
    out = subprocess.run([sys.executable, "-c", BLOCKED, *([command] if command else []), "--help"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and "BLOCKED" not in out.stderr, out.stderr[-2000:]
    assert "usage: graspal" in out.stdout or "== Options" in out.stdout
    assert not list(tmp_path.iterdir())


def test_graspal_help_lists_every_subcommand(tmp_path: Path) -> None:
    out = run_graspal("--help", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    for name, sub in SUBCOMMANDS.items():
        assert re.search(rf"graspal {name} {re.escape(sub.usage)} +{re.escape(sub.summary)}", out.stdout), name


@pytest.mark.parametrize("typo, meant", [("reprot", "report"), ("evalute", "evaluate"), ("learnabilty", "learnability")])
def test_a_mistyped_subcommand_is_answered_with_the_closest_one(tmp_path: Path, typo: str, meant: str) -> None:
    one_line(run_graspal(typo, "outputs", cwd=tmp_path), 2, repr(typo), f"did you mean {meant!r}?")
    assert not list(tmp_path.iterdir())


def test_a_word_like_no_subcommand_names_them_all(tmp_path: Path) -> None:
    one_line(run_graspal("xyzzy", cwd=tmp_path), 2, "'xyzzy'", ", ".join(SUBCOMMANDS), "key=value")


def option_entries(help_text: str) -> dict[str, str]:
    """Each option of an argparse help, as it is shown (``--out OUT``, ``--count-update``), and its description
    on one line."""
    options = help_text.split("options:", 1)[1]
    entries = [e for e in re.split(r"\n  (?=-)", "\n" + options) if e.strip().startswith("-")]
    return {re.split(r"\s{2,}|\n", e.strip())[0]: " ".join(e.split()) for e in entries}


@pytest.mark.parametrize("command", list(SUBCOMMANDS))
def test_every_option_of_a_subcommand_says_its_default(tmp_path: Path, command: str) -> None:
    out = run_graspal(command, "--help", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    entries = option_entries(out.stdout)
    assert len(entries) > 2
    for shown, text in entries.items():
        takes_value = len(shown.replace(", ", ",").split()) > 1  # a flag shown with its metavar
        assert not takes_value or "default" in text, text


@pytest.mark.parametrize("command", list(SUBCOMMANDS))
def test_subcommand_help_has_no_markup_and_names_the_papers(tmp_path: Path, command: str) -> None:
    text = run_graspal(command, "--help", cwd=tmp_path).stdout
    assert ":mod:" not in text and "``" not in text, text
    assert not re.search(r"\b00[01]\b", text), text


def test_no_description_in_graspal_help_is_cut_mid_sentence(tmp_path: Path) -> None:
    text = run_graspal("--help", cwd=tmp_path).stdout
    options = text.split("== Options", 1)[1]
    notes = [line.split("  # ", 1)[1] for line in options.splitlines() if "  # " in line]
    assert len(notes) > 50
    cut = [n for n in notes if re.search(r"(,|;|:|\b(the|a|an|of|and|or|to|with))$", n)]
    assert not cut, cut
    train = next(line for line in options.splitlines() if line.startswith("train:"))
    assert train.endswith("are the trainer group's."), train
    assert "``" not in options


def test_graspal_help_shows_each_trainer_option_with_its_value(tmp_path: Path) -> None:
    text = run_graspal("--help", "trainer=cpu", "trainer.gradient_clip_val=0.5", cwd=tmp_path).stdout
    options = text.split("== Options", 1)[1]
    for line in ("trainer:", "  accelerator: cpu", "  gradient_clip_val: 0.5", "  deterministic: null",
                 "  accumulate_grad_batches: 1"):
        assert f"\n{line}" in options, line
    assert "trainer: cpu, default, gpu" in text
