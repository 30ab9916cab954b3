"""pybullet without its C-level notices: every module of the backend imports pybullet from here.

pybullet's C code writes to the process's file descriptors, past Python's ``sys.stdout`` and past any
progress bar: "pybullet build time: …" on stderr when it is imported, "argv[0]=" on stdout on each
connection. Those say nothing to a user and are dropped; any other line written meanwhile reaches
graspal's log as a warning.
"""

from __future__ import annotations

import ctypes
import logging
import os
import sys
import tempfile
from contextlib import contextmanager
from typing import Iterator

log = logging.getLogger(__name__)

NOTICES = ("pybullet build time:", "argv[0]=")  # what pybullet prints on import and on connect
_LIBC = ctypes.CDLL(None)


@contextmanager
def c_output_logged(*fds: int) -> Iterator[None]:
    """Catch what C code writes to ``fds`` (1: stdout, 2: stderr) meanwhile; log its lines but NOTICES."""
    sys.stdout.flush()
    sys.stderr.flush()
    with tempfile.TemporaryFile() as sink:
        saved = [os.dup(fd) for fd in fds]
        for fd in fds:
            os.dup2(sink.fileno(), fd)
        try:
            yield
        finally:
            _LIBC.fflush(None)  # C's buffered stdout, before the descriptors are given back
            for fd, copy in zip(fds, saved):
                os.dup2(copy, fd)
                os.close(copy)
            sink.seek(0)
            text = sink.read().decode("utf-8", "replace")
    for line in text.splitlines():
        if line.strip() and not line.startswith(NOTICES):
            log.warning("pybullet: %s", line.strip())


with c_output_logged(1, 2):
    import pybullet as p
    from pybullet_utils.bullet_client import BulletClient


def connect() -> BulletClient:
    """A new BulletClient in ``p.DIRECT`` (no window, no server), without its "argv[0]=" line."""
    with c_output_logged(1, 2):
        return BulletClient(connection_mode=p.DIRECT)


__all__ = ["BulletClient", "connect", "p"]
