"""What every fault case checks: one clear line naming the key or file, no traceback, nothing created."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable

import numpy as np
import pytest

from graspal.core.errors import InputError

NOISE = re.compile(r"^(pybullet build time|argv\[0\]=|\[\d{4}-\d\d-\d\d [^]]*\]\[|[^:|]+: +\d+%\|)|srun")  # banners, logs, bars


SMALL_IMAGES = ["backend.camera.width=40", "backend.camera.height=30", "backend.frame_hz=2"]  # cheaper trials
HEAVY = ("torch", "lightning", "pybullet", "matplotlib")
# The command run with an import finder ahead of every other that refuses the heavy libraries, and says so.
BLOCKED = f"""
import sys
class Blocked:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {HEAVY!r}:
            print("BLOCKED import of " + name, file=sys.stderr)
            raise ImportError("blocked: " + name)
sys.meta_path.insert(0, Blocked())
sys.argv = ["graspal", *sys.argv[1:]]
from graspal.__main__ import main
main()
"""


def run_blocked(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    """``graspal args`` with torch, Lightning, pybullet and matplotlib refused at import (BLOCKED)."""
    return subprocess.run([sys.executable, "-c", BLOCKED, *args], cwd=cwd, capture_output=True, text=True, timeout=120)


def refusal(err: BaseException, *names: str) -> str:
    """``err`` is a graspal InputError whose single line names each of ``names`` and never advises
    ``weights_only=False``."""
    assert isinstance(err, InputError), f"{type(err).__name__}: {err}"
    text = str(err)
    assert "\n" not in text, text
    assert "weights_only=False" not in text and "Traceback" not in text, text
    for name in names:
        assert name in text, f"{name!r} not in {text!r}"
    return text


def refused(call, *names: str) -> str:
    """Run ``call``; it must raise an InputError naming ``names`` in one line."""
    with pytest.raises(InputError) as caught:
        call()
    return refusal(caught.value, *names)


def said(stderr: str) -> list[str]:
    """stderr less banners, log lines and progress bars; a traceback fails the test."""
    assert "Traceback" not in stderr, stderr[-3000:]
    return [line for line in stderr.replace("\r", "\n").splitlines() if line.strip() and not NOISE.search(line)]


def one_line(out: subprocess.CompletedProcess | tuple[int, str], code: int, *names: str) -> str:
    """The command exited with ``code`` and said one line naming ``names`` (and nothing else) on stderr."""
    rc, stderr = (out.returncode, out.stderr) if isinstance(out, subprocess.CompletedProcess) else out
    lines = said(stderr)
    assert rc == code, f"exit {rc}, expected {code}: {stderr[-3000:]}"
    assert len(lines) == 1, lines
    for name in names:
        assert name in lines[0], f"{name!r} not in {lines[0]!r}"
    return lines[0]


GRASPAL = str(Path(sys.executable).with_name("graspal"))
ENV = {**os.environ, "PYTHONUNBUFFERED": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def start(*args: str, cwd: Path) -> subprocess.Popen:
    """The `graspal` command started as a user would, in its own process group (so a test can signal it)."""
    return subprocess.Popen([GRASPAL, *args], cwd=cwd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)


def finish(proc: subprocess.Popen, timeout: float = 240) -> tuple[int, str]:
    """(exit code, stderr) of a started command."""
    _, err = proc.communicate(timeout=timeout)
    return proc.returncode, err


def wait_for(predicate, timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < end, f"timed out waiting for {what}"
        time.sleep(0.1)


def descendants(pid: int) -> set[int]:
    """Every live process below ``pid`` (children, their children, …), read from /proc."""
    parents: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            parents.setdefault(ppid, []).append(int(entry.name))
    found, todo = set(), [pid]
    while todo:
        for child in parents.get(todo.pop(), []):
            found.add(child)
            todo.append(child)
    return found


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def kill(proc: subprocess.Popen, signum: int = signal.SIGKILL) -> None:
    os.kill(proc.pid, signum)


def copy_run(src: Path, dst: Path) -> Path:
    """A copy of a run directory, to damage without touching the shared one."""
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns(".graspal.lock"))
    return dst


def label_copy(collected: Path, tmp_path: Path) -> Path:
    """A run holding a copy of the collected run's manifest and label stage, to damage."""
    earlier = tmp_path / "earlier"
    shutil.copytree(collected / "label", earlier / "label")
    shutil.copy(collected / "manifest.json", earlier / "manifest.json")
    return earlier


def replace_array(path: Path, name: str, change: Callable[[np.ndarray], np.ndarray]) -> None:
    """Rewrite the .npz ``path`` with its array ``name`` replaced by ``change(array)``."""
    with np.load(path) as data:
        arrays = {k: data[k] for k in data}
    arrays[name] = change(arrays[name])
    with path.open("wb") as f:
        np.savez(f, **arrays)


def started_run(path: Path) -> Path:
    """``path`` as a graspal run directory that no stage has finished (a manifest with no stage in it), for a
    test to plant files in, as a stopped run would have left them."""
    path.mkdir(parents=True, exist_ok=True)
    (path / "manifest.json").write_text('{"version": 1, "stages": {}}')
    return path
