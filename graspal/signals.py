"""SIGINT and SIGTERM as the command's documented exits (130 and 143) at every moment of it. While it starts
(its modules load) and once its work is over, a signal ends the process at once with one line: nothing is
running that could keep its work, and an exception raised there could be swallowed (inside an import
lock's callback, or an atexit one: "Exception ignored"). While it works, a signal raises
:class:`Interrupted`, which no stage catches, so finished work is kept and the command says how to resume."""

from __future__ import annotations

import os
import signal
import sys
from typing import Any

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(BaseException):
    """SIGINT or SIGTERM reached the command (a BaseException, like KeyboardInterrupt: no stage catches it)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum, self.name = signum, signal.Signals(signum).name


def _interrupt(signum: int, frame: Any) -> None:
    raise Interrupted(signum)


def _exit_now(signum: int, frame: Any) -> None:
    try:
        sys.stdout.flush()
        print(f"graspal: interrupted by {signal.Signals(signum).name}", file=sys.stderr, flush=True)
    finally:
        os._exit(128 + signum)


def raise_interrupted() -> None:
    """From now on a signal raises :class:`Interrupted` where the command is."""
    for signum in SIGNALS:
        signal.signal(signum, _interrupt)


def exit_at_once() -> None:
    """Before the work begins and after it ends: a signal ends the process with its code and one line."""
    for signum in SIGNALS:
        signal.signal(signum, _exit_now)
