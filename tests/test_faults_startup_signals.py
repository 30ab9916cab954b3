"""Fault suite, signals while the command starts: SIGINT or SIGTERM as a subcommand or the Hydra app loads
torch and Lightning gives the documented exit (130, 143) and one line, never a traceback, and is never
swallowed (an exception raised inside the import machinery can be ignored, and the command went on)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from fault_helpers import finish, said, start, wait_for

COMMANDS = {  # a command that loads torch as it starts, then is refused (exit 2) unless a signal stops it
    "evaluate": ["evaluate", "no-run", "no-novel"],
    "the Hydra app": ["+backend=pybullet", "stages=[collect]", "+trainer.bogus=1"],  # Lightning's to refuse
}
MOMENTS = {  # seconds after torch's library is mapped (torch's own modules load for a second or more after it)
    "as torch's library is mapped": 0.0,
    "0.2 s later": 0.2,
}


def mapped(pid: int, name: str) -> bool:
    """Whether process ``pid`` has a library whose path holds ``name`` mapped."""
    try:
        return name in Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return False


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("moment", list(MOMENTS))
@pytest.mark.parametrize("command", list(COMMANDS))
def test_a_signal_while_torch_loads_gives_its_exit_and_one_line(tmp_path: Path, command: str, moment: str,
                                                                 signum: int) -> None:
    proc = start(*COMMANDS[command], cwd=tmp_path)
    wait_for(lambda: mapped(proc.pid, "libtorch_cpu") or proc.poll() is not None, 120, "torch's library")
    time.sleep(MOMENTS[moment])
    assert proc.poll() is None, "the command ended before the signal"
    os.kill(proc.pid, signum)
    code, err = finish(proc)
    assert code == 128 + signum, err[-3000:]
    assert "Exception ignored" not in err
    lines = said(err)  # no traceback
    assert len(lines) == 1 and lines[0].endswith(f"interrupted by {signal.Signals(signum).name}"), lines


def test_a_signal_before_graspal_s_first_import_is_python_s_and_after_it_graspal_s(tmp_path: Path) -> None:
    """At once after the start: the exit is the signal's own (before graspal's handler) or graspal's 143."""
    proc = start(*COMMANDS["evaluate"], cwd=tmp_path)
    os.kill(proc.pid, signal.SIGTERM)
    code, err = finish(proc)
    assert code in (-signal.SIGTERM, 128 + signal.SIGTERM), err[-3000:]
    assert "Traceback" not in err


SIGNAL_ITSELF = "import os, signal; os.kill(os.getpid(), signal.SIGINT); sum(range(10**5))\n"
WHERE = {  # where a signal lands once the command works -> the code that puts it there
    # a module's body as a library loads: an exception raised there can be lost in the import machinery
    "inside an import": "import landing\n",
    # a callback whose exceptions Python ignores ("Exception ignored in …") and goes on
    "inside a weakref callback": "import weakref\nclass A: pass\na = A()\n"
                                 f"def cb(ref):\n    {SIGNAL_ITSELF}"
                                 "r = weakref.ref(a, cb)\ndel a\n",
}


@pytest.mark.parametrize("where", list(WHERE))
def test_a_signal_where_its_exception_could_be_lost_still_ends_the_command(tmp_path: Path, where: str) -> None:
    (tmp_path / "landing.py").write_text(SIGNAL_ITSELF)
    script = f"from graspal.core.signals import raise_interrupted\nraise_interrupted()\n{WHERE[where]}print('went on')\n"
    out = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True, text=True, timeout=60,
                         env={**os.environ, "PYTHONPATH": str(tmp_path)})
    assert out.returncode == 128 + signal.SIGINT and "went on" not in out.stdout, out.stderr[-3000:]
    assert said(out.stderr) == ["graspal: interrupted by SIGINT"] and "Exception ignored" not in out.stderr


def unpinned() -> None:
    """In a child before it runs: every core the machine lends (a test run pinned to one core aside), so that
    numpy's OpenBLAS starts its pool of threads as it does unpinned."""
    try:
        os.sched_setaffinity(0, os.sched_getaffinity(1))
    except OSError:
        pass


def test_a_signal_as_python_finalises_gives_the_command_s_exit_never_death_by_the_signal(tmp_path: Path) -> None:
    """SIGTERM just after the command printed its last output, as the interpreter ends: Python resets its signal
    handlers while it finalises, so unheld a signal there killed the process by itself (8 of 60 tries here,
    -15); held, the exit is 143 (an exit callback still running) or the command's own 0. numpy's OpenBLAS runs
    a thread pool of its own (as it does on any machine of two cores or more), so a signal a per-thread mask
    held in the main thread went to a pool thread and killed the process (CI, stop 35: 19 of 20 tries)."""
    graspal = Path(sys.executable).with_name("graspal")
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS")}
    codes = []
    for delay in [n / 1000 for n in range(0, 40, 2)]:  # 20 moments over the 40 ms after the help is printed
        proc = subprocess.Popen([graspal, "report", "--help"], cwd=tmp_path, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, env=env,
                                preexec_fn=unpinned)
        proc.stdout.readline()  # the help's first line: argparse prints it, then the command exits
        time.sleep(delay)
        try:
            os.kill(proc.pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
        proc.stdout.read()
        code, err = finish(proc)
        assert "Traceback" not in err and "Exception ignored" not in err, err[-2000:]
        codes.append(code)
    assert set(codes) <= {0, 143}, codes
