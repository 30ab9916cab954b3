"""One sweep at a time in a sweep directory: a Hydra callback (``hydra.callbacks.graspal_sweep``) holds the
sweep directory's lock (graspal.app.rundir) from before the first job is launched to after the last ends, so a
second sweep started on it is refused at once, in one line, instead of mixing its jobs with the first's."""

from __future__ import annotations

import sys
from contextlib import ExitStack
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from graspal.app.rundir import RunDir
from graspal.core.errors import InputError


class SweepLock(Callback):
    """Holds ``hydra.sweep.dir`` for this process while its sweep runs."""

    def __init__(self) -> None:
        self._held = ExitStack()

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        try:
            self._held.enter_context(RunDir(Path(str(config.hydra.sweep.dir))).lock())
        except InputError as err:  # locked, or not writable; Hydra would print an exception raised here with its traceback
            print(f"graspal: {err}", file=sys.stderr)
            sys.exit(2)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        self._held.close()

    def __getstate__(self) -> dict[str, Any]:
        """A launcher pickles its callbacks with each job: the lock stays with the launching process."""
        return {}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self._held = ExitStack()
