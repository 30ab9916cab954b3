"""The whole sweep's script (docs/results/takahashi2018/full/sweep.py): what it runs next, in which order, and
how it tells a rerun that repeats a committed episode from one that does not, on the episodes committed here."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path
from types import ModuleType

from conftest import REPO

SCRIPT = REPO / "docs" / "results" / "takahashi2018" / "full" / "sweep.py"


def sweep() -> ModuleType:
    spec = importlib.util.spec_from_file_location("sweep", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_queue_runs_ct_reruns_then_the_sixty_then_the_other_reruns_then_albl() -> None:
    s = sweep()
    queue = [(name, seed) for name, seed, _ in s.queue_of_work()]
    assert len(queue) == len(set(queue))
    committed = {(n, k) for n, k, _ in s.episodes() if s.committed(n, k)}
    reruns = {e for e in queue if e in committed}
    assert reruns <= set(s.RETIME) and all(not s.retimed(*e) for e in reruns)
    assert {(n, k) for n, k, _ in s.episodes()} - committed <= set(queue)  # every missing episode is queued
    kind = ["ct rerun" if e in reruns and s.RETIME[e][0] else "rerun" if e in reruns
            else "core" if e[0] in s.MOTIVATORS else "albl" for e in queue]
    order = ["ct rerun", "core", "rerun", "albl"]
    assert kind == sorted(kind, key=order.index)


def test_a_rerun_must_repeat_every_column_but_the_times(tmp_path: Path) -> None:
    s = sweep()
    committed = sorted(s.EPISODES.glob("*/*/query/curve.csv"))[0]
    rerun = tmp_path / "curve.csv"
    lines = committed.read_text().splitlines()
    header = lines[0].split(",")
    times = [header.index(c) for c in ("selection_s", "robot_s", "update_s")]
    retimed = [lines[0]] + [",".join("1.5" if i in times else v for i, v in enumerate(line.split(",")))
                            for line in lines[1:]]
    rerun.write_text("\n".join(retimed) + "\n")
    assert s.columns(rerun) == s.columns(committed)  # other times: the same episode
    row = retimed[5].split(",")
    accuracy = header.index("accuracy")
    row[accuracy] = repr(math.nextafter(float(row[accuracy]), 1.0))
    differs = tmp_path / "differs.csv"
    differs.write_text("\n".join([*retimed[:5], ",".join(row), *retimed[6:]]) + "\n")
    assert s.columns(differs) != s.columns(committed)  # one accuracy's last bit: another episode
