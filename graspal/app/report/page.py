"""One report as it is written: its blocks and files (figures, CSVs), its runs named relative to one root, and the
CT its Q_t axes and Table II use."""

from __future__ import annotations

import os
from pathlib import Path

from graspal.app.report.ct import MeasuredCT
from graspal.app.report.document import Block, Image
from graspal.app.report.tables import Csv


class Report:
    """Collects blocks and files (figures, CSVs); names runs relative to ``root``; ``ct``: the CT file the Q_t
    axes and Table II use (None: each episode's own)."""

    def __init__(self, root: Path, ct: MeasuredCT | None) -> None:
        self.root = root
        self.ct = ct
        self.blocks: list[Block] = []
        self.files: dict[str, bytes] = {}

    def name(self, path: Path) -> str:
        return Path(os.path.relpath(os.path.abspath(path), self.root)).as_posix()

    def relative(self, text: str) -> str:
        return text.replace(f"{self.root}{os.sep}", "")

    def add(self, *blocks: Block) -> None:
        self.blocks.extend(blocks)

    def csv(self, file: str, table: Csv) -> None:
        self.files[file] = table.to_bytes()

    def timed_csv(self, file: str, table: Csv) -> None:
        """A CSV of numbers that depend on CT, with a last column ``ct`` saying which: measured or reference."""
        self.csv(file, table.with_column("ct", "measured" if self.ct is None else "reference"))

    def ct_words(self) -> str:
        """The CT in use, in a few words."""
        if self.ct is None:
            return "CT measured in each episode"
        return f"the reference implementations' CT from {self.ct.path}"

    def image(self, file: str, png: bytes, caption: str) -> None:
        self.files[file] = png
        self.add(Image(file, png, caption))
