"""Recorded trials: one MCAP shard per collection worker (DESIGN §5), written and read back.

The format (version 2; version 1 is still read) is described in :mod:`graspal.recording.format`, its
Foxglove 3D scene in :mod:`graspal.recording.scene3d`.
"""

from pathlib import Path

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

FOXGLOVE_LAYOUT = Path(__file__).with_name("foxglove_layout.json")  # a Foxglove layout for viewing shards (README)

__all__ = [
    "FORMAT_VERSION",
    "FOXGLOVE_LAYOUT",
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
