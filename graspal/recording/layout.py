"""Foxglove layouts for viewing shards: the one shipped with graspal, and one per run naming the controllers
that ran (the collect stage writes it beside its shards).

The shipped layout (``foxglove_layout.json``) plots φ of every controller of graspal's Control Basis
(REACH and COMPRESS, Wong et al. 2016); :func:`layout` is that layout with its φ plot following the
controllers named, as a run's trials record them in ``/graspal/trial/start``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Sequence

from graspal.core import atomic
from graspal.recording.format import CONTROL

SHIPPED = Path(__file__).with_name("foxglove_layout.json")
PHI_PLOT = "Plot!phi"  # the shipped layout's panel of the controllers' φ
LAYOUT_NAME = "foxglove_layout.json"  # a run's layout, beside its shards


def layout(controllers: Sequence[str]) -> dict[str, Any]:
    """The shipped layout with its φ plot showing ``controllers`` (in their order, each once)."""
    if not controllers:
        raise ValueError("a layout's φ plot needs at least one controller")
    config = json.loads(SHIPPED.read_text())
    plot = config["configById"][PHI_PLOT]
    template = plot["paths"][0]
    plot["paths"] = [{**template, "value": f"{CONTROL}{name}.phi", "label": f"{name} φ"}
                     for name in dict.fromkeys(controllers)]
    return config


def write_layout(directory: Path, controllers: Sequence[str]) -> Path:
    """Write :func:`layout` of ``controllers`` to ``directory``/foxglove_layout.json (replaced whole)."""
    text = json.dumps(layout(controllers), indent=2, ensure_ascii=False) + "\n"
    return atomic.write_bytes(Path(directory) / LAYOUT_NAME, text.encode("utf-8"))
