"""Recorded trials: one MCAP shard per collection worker (DESIGN §5), written and read back.

Format version 1 is described in :mod:`graspal.recording.format`.
"""

from graspal.recording.format import FORMAT_VERSION
from graspal.recording.reader import (
    PLANNED,
    ShardError,
    ShardHeader,
    ShardReader,
    ShardScan,
    read_header,
    read_trials,
    scan,
)
from graspal.recording.writer import ShardWriter

__all__ = [
    "FORMAT_VERSION",
    "PLANNED",
    "ShardError",
    "ShardHeader",
    "ShardReader",
    "ShardScan",
    "ShardWriter",
    "read_header",
    "read_trials",
    "scan",
]
