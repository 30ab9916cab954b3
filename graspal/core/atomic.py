"""Files replaced whole: a uniquely named temporary file beside the target, then a rename.

Two processes writing the same file never share a temporary name (the name holds the process id and
a random token), a killed writer leaves the old file intact, and a full disk or a refused permission
becomes one :class:`DiskError` line naming the path (and, for a full disk, its file system) instead of a
traceback.
"""

from __future__ import annotations

import errno
import os
import secrets
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from graspal.core.errors import InputError

TEMP_SUFFIX = ".tmp"  # every temporary name ends with it: `.<name>.<pid>-<token>.tmp`
DISK_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EACCES, errno.EPERM, errno.EROFS, errno.EFBIG, errno.ENAMETOOLONG}
FULL_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EROFS}  # the file system, not the file: name it


class DiskError(InputError):
    """A file could not be written: the disk is full, read-only, or the permission is missing."""


def temporary_name(path: Path) -> Path:
    """A fresh hidden name beside ``path`` that no other writer uses."""
    path = Path(path)
    return path.with_name(f".{path.name}.{os.getpid()}-{secrets.token_hex(4)}{TEMP_SUFFIX}")


def file_system(path: Path) -> Path:
    """The mount point of the file system that holds ``path`` (or would hold it: its nearest existing parent)."""
    here = Path(os.path.abspath(path))
    here = next((p for p in (here, *here.parents) if p.exists()), Path("/"))
    device = here.stat().st_dev
    while here.parent != here and here.parent.stat().st_dev == device:
        here = here.parent
    return here


def disk_error(path: Path, err: OSError) -> InputError | OSError:
    """``err`` as one line naming the file (``err.filename``, else ``path``) when it is a full disk or a refused
    permission, and for a full or read-only disk the file system that holds it; else ``err``."""
    if err.errno not in DISK_ERRNOS:
        return err
    name = err.filename or path
    where = f" on the file system at {file_system(name)}" if err.errno in FULL_ERRNOS else ""
    return DiskError(f"{name}: {err.strerror or os.strerror(err.errno or 0)}{where}"
                     " (cannot write it: free space, or choose a writable directory)")


@contextmanager
def replacing(path: Path) -> Iterator[Path]:
    """Yield a temporary path to write; on success it replaces ``path``, on failure it is removed."""
    path = Path(path)
    tmp = temporary_name(path)
    try:
        yield tmp
        os.replace(tmp, path)
    except OSError as err:
        tmp.unlink(missing_ok=True)
        raise disk_error(path, err) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_bytes(path: Path, data: bytes) -> Path:
    """Replace ``path`` with ``data``, flushed to disk first."""
    with replacing(path) as tmp, tmp.open("wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    return Path(path)
