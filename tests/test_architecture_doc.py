"""ARCHITECTURE.md names only paths that exist: every `path` it quotes, and every floor of the architecture walk."""

from __future__ import annotations

import re

from conftest import REPO
from test_architecture import FLOORS

DOC = REPO / "ARCHITECTURE.md"
QUOTED = re.compile(r"`([^`\s]+)`")


def quoted_paths(text: str) -> list[str]:
    """The quoted words that are paths: with a slash or a file suffix, not a placeholder (<run>) or a glob."""
    words = QUOTED.findall(text) + [w for block in re.findall(r"```\n(.*?)```", text, re.S)
                                    for w in re.findall(r"^(\S+/)\s", block, re.M)]
    return sorted({w for w in words if ("/" in w or re.search(r"\.(py|md|toml|yaml)$", w))
                   and not re.search(r"[<>*]", w)})


def test_every_path_architecture_md_names_exists() -> None:
    paths = quoted_paths(DOC.read_text())
    assert len(paths) > 30  # the map names the folders and files
    missing = [p for p in paths if not (REPO / p).exists()]
    assert not missing, f"ARCHITECTURE.md names paths that do not exist: {missing}"


def test_architecture_md_places_every_floor_s_folder_and_module() -> None:
    """Each floor's folder, and each module in the ground and run floors' folders, is named in the code map."""
    text = DOC.read_text()
    folders = [f"graspal/{folder}/" for folders in FLOORS.values() for folder in folders]
    modules = [f"graspal/{folder}/{path.name}" for folder in ("core", "app") for path in sorted((REPO / "graspal" / folder).glob("*.py"))
               if path.name != "__init__.py"]
    missing = [path for path in folders + modules if f"`{path}`" not in text]
    assert not missing, f"ARCHITECTURE.md's code map misses {missing}"


def test_the_path_reader_sees_quoted_paths_and_skips_placeholders() -> None:
    assert quoted_paths("`a/b.py` and `graspal.score` and `<run>/x` and `conf/` and `x.md`") == ["a/b.py", "conf/", "x.md"]
