"""Recorded trials: one MCAP shard per collection worker (DESIGN §5), written and read back.

The format (version 3; versions 1 and 2 are still read) is described in :mod:`graspal.recording.format`,
its Foxglove 3D scene in :mod:`graspal.recording.scene3d`, the Foxglove layout in
:mod:`graspal.recording.layout`.
"""

from graspal.recording.format import FORMAT_VERSION, SLOT_NS
from graspal.recording.layout import LAYOUT_NAME, SHIPPED, layout, write_layout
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

FOXGLOVE_LAYOUT = SHIPPED  # a Foxglove layout for viewing shards (README); a run's own is collect/LAYOUT_NAME

__all__ = [
    "FORMAT_VERSION",
    "FOXGLOVE_LAYOUT",
    "LAYOUT_NAME",
    "PLANNED",
    "ShardError",
    "ShardHeader",
    "ShardReader",
    "ShardScan",
    "SLOT_NS",
    "ShardWriter",
    "layout",
    "read_header",
    "read_trials",
    "scan",
    "write_layout",
]
