"""SIGINT and SIGTERM as the command's documented exits (130 and 143) at every moment of it. While it starts
(its modules load) and once its work is over, a signal ends the process at once with one line: nothing is
running that could keep its work, and an exception raised there could be swallowed (inside an import
lock's callback, or an atexit one: "Exception ignored"). While it works, a signal raises
:class:`Interrupted`, which no stage catches, so finished work is kept and the command says how to resume;
but where that exception could be lost (the signal lands inside the import machinery, as a stage loads a
library, or it is raised in a callback whose exceptions Python ignores) the process ends at once too. Once
the last exit callback has run, as the interpreter finalises, a signal is ignored: the command's own exit
status stands (:func:`held_at_exit`)."""

from __future__ import annotations

import atexit
import os
import signal
import sys
from types import FrameType
from typing import Any

SIGNALS = (signal.SIGINT, signal.SIGTERM)
IMPORT_MACHINERY = "<frozen importlib."  # the code of importlib._bootstrap and _bootstrap_external


class Interrupted(BaseException):
    """SIGINT or SIGTERM reached the command (a BaseException, like KeyboardInterrupt: no stage catches it)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum, self.name = signum, signal.Signals(signum).name


def _importing(frame: FrameType | None) -> bool:
    """Whether ``frame`` runs inside an import (a module's body, or the import system's own code)."""
    while frame is not None:
        if frame.f_code.co_filename.startswith(IMPORT_MACHINERY):
            return True
        frame = frame.f_back
    return False


def _interrupt(signum: int, frame: FrameType | None) -> None:
    if _importing(frame):
        _exit_now(signum, frame)
    raise Interrupted(signum)


def _exit_now(signum: int, frame: Any) -> None:
    try:
        sys.stdout.flush()
        print(f"graspal: interrupted by {signal.Signals(signum).name}", file=sys.stderr, flush=True)
    finally:
        os._exit(128 + signum)


def _unraisable(hook: Any) -> Any:
    """``sys.unraisablehook`` that ends the process for an :class:`Interrupted` Python would otherwise ignore."""
    def unraisable(info: Any) -> None:
        if isinstance(info.exc_value, Interrupted):
            _exit_now(info.exc_value.signum, None)
        hook(info)

    unraisable.graspal = True  # type: ignore[attr-defined]
    return unraisable


def raise_interrupted() -> None:
    """From now on a signal raises :class:`Interrupted` where the command is."""
    if not getattr(sys.unraisablehook, "graspal", False):
        sys.unraisablehook = _unraisable(sys.unraisablehook)
    for signum in SIGNALS:
        signal.signal(signum, _interrupt)


def exit_at_once() -> None:
    """Before the work begins and after it ends: a signal ends the process with its code and one line."""
    for signum in SIGNALS:
        signal.signal(signum, _exit_now)


def end_by(stop: Interrupted) -> None:
    """End the process as a signal does once the work is over (one line, its exit code): for an
    :class:`Interrupted` raised as the handlers were being swapped back (:func:`exit_at_once`)."""
    _exit_now(stop.signum, None)


def _ignore() -> None:
    for signum in SIGNALS:
        signal.signal(signum, signal.SIG_IGN)


def held_at_exit() -> None:
    """Once the exit callbacks registered after this call have run, SIGINT and SIGTERM are ignored until the
    process has ended: Python resets the handlers it installed to the default as it finalises (all but an
    ignored one), and a signal landing then would end the process by the signal itself instead of with its
    documented exit. A disposition is the whole process's, so this holds for every thread, also those a library
    started (numpy's OpenBLAS pool, which a per-thread signal mask would miss). The command's own exit status
    stands (its work is done)."""
    atexit.register(_ignore)
