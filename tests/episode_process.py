"""An episode in its own process, to be killed mid-way: a test module whose ``__main__`` runs one episode into
the directory it is given, printing ``row Q`` after each finished query."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path


def launch(script: str, directory: Path) -> subprocess.Popen:
    """Run ``script``'s episode into ``directory``; a tiny net: one thread each, no oversubscribed cores."""
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    return subprocess.Popen([sys.executable, script, str(directory)], stdout=subprocess.PIPE, text=True,
                            cwd=Path(script).parent, env=env)


def kill_after(script: str, directory: Path, rows: int, timeout: float = 120) -> None:
    """Start the episode and SIGKILL it as soon as it reports its ``rows``-th finished query."""
    proc = launch(script, directory)
    assert proc.stdout is not None
    for line in proc.stdout:
        if line.strip() == f"row {rows}":
            proc.send_signal(signal.SIGKILL)
            break
    proc.wait(timeout=timeout)
    assert proc.returncode == -signal.SIGKILL, "the episode ended before it could be killed"
