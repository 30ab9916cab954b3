"""Progress bars for long work (trials collected, epochs, queries), with counts and rates.

While a bar is open nothing is written inside it: the root logger's console handlers write above the
bars (``tqdm.write``, in their own format, level and filters), and Python warnings (torch's and
Lightning's notices among them) become one log line each on the ``py.warnings`` logger.
"""

from __future__ import annotations

import logging
import sys
import warnings
from contextlib import ExitStack, contextmanager
from typing import Any, Iterator

from tqdm import tqdm

WARNINGS = logging.getLogger("py.warnings")


class AboveBars(logging.Handler):
    """A console handler's records, written above the open bars in its format."""

    def __init__(self, console: logging.StreamHandler) -> None:
        super().__init__(console.level)
        self.console = console
        self.setFormatter(console.formatter)
        self.filters = list(console.filters)

    def emit(self, record: logging.LogRecord) -> None:
        try:
            tqdm.write(self.format(record), file=self.console.stream)
        except Exception:  # logging's rule: a handler never raises
            self.handleError(record)


def _is_console(handler: logging.Handler) -> bool:
    return isinstance(handler, logging.StreamHandler) and handler.stream in (sys.stdout, sys.stderr)


@contextmanager
def logs_above_bars() -> Iterator[None]:
    """The root logger's console handlers replaced by :class:`AboveBars`, Python warnings logged, meanwhile."""
    root = logging.getLogger()
    handlers = list(root.handlers)
    root.handlers = [AboveBars(h) if _is_console(h) else h for h in handlers]
    shown = warnings.showwarning
    warnings.showwarning = _log_warning
    try:
        yield
    finally:
        root.handlers = handlers
        warnings.showwarning = shown


def _log_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                 file: Any = None, line: str | None = None) -> None:
    """A warning as one log line: its category, its text's first line, where it was raised."""
    text = str(message).strip().splitlines()[0] if str(message).strip() else ""
    WARNINGS.warning("%s: %s (%s:%d)", category.__name__, text, filename, lineno)


class Bar(tqdm):
    """A tqdm bar that keeps log lines and warnings out of itself (:func:`logs_above_bars`) until closed."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self._quiet = ExitStack()
        self._quiet.enter_context(logs_above_bars())
        try:
            super().__init__(*args, **kwargs)
        except BaseException:
            self._quiet.close()
            raise

    def close(self) -> None:
        try:
            super().close()
        finally:
            self._quiet.close()


def progress(total: int, desc: str, unit: str, initial: int = 0) -> Bar:
    """A bar on stderr showing done/total, the rate per second and the time left."""
    return Bar(
        total=total, initial=initial, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True,
        mininterval=0.5 if sys.stderr.isatty() else 10.0, smoothing=0.1,
    )


def show(bar: tqdm, **figures: Any) -> None:
    """Set the figures shown after the bar (accuracy, seconds per query, …)."""
    bar.set_postfix({k: f"{v:.3g}" if isinstance(v, float) else v for k, v in figures.items()}, refresh=False)
