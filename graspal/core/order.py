"""Natural order of names: the numbers inside them by value (shard-2 before shard-10, seed 9 before seed 10)."""

from __future__ import annotations

import re


def natural(text: str) -> list[int | str]:
    """Sort key of ``text`` whose digit runs compare as numbers (text and numbers alternate, so keys compare)."""
    return [int(part) if part.isdecimal() else part for part in re.split(r"(\d+)", text)]
