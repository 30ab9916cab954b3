"""Backend ``dataset``: trials recorded earlier, read back from MCAP shards (000's pool-based protocol)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

from graspal.core.errors import ConfigError, require
from graspal.core.options import option
from graspal.core.order import natural
from graspal.core.trial import Trial


@dataclass
class DatasetConfig:
    """Where the recorded trials are."""

    path: str = option(
        help="a directory of *.mcap shards, or a run directory whose collect/ holds them (mandatory)")

    def __post_init__(self) -> None:
        require(bool(self.path), "backend.path", self.path, "a directory of MCAP shards")


class DatasetBackend:
    """Recorded trials: the ``*.mcap`` shards of a directory, or of the ``collect/`` folder of a run directory."""

    Config = DatasetConfig

    def __init__(self, config: Config) -> None:
        root = Path(config.path).expanduser().absolute()
        if not root.is_dir():
            raise ConfigError(f"backend.path={config.path!r}: {root} is not a directory")
        folder = root if any(root.glob("*.mcap")) else root / "collect"
        files = sorted(folder.glob("*.mcap"), key=lambda shard: natural(shard.name))
        if not files:
            where = f"{root} nor in {root / 'collect'}"
            raise ConfigError(f"backend.path={config.path!r}: no *.mcap shards in {where}")
        from graspal.recording import read_header  # MCAP's modules load with a backend built, not with its option

        for file in files:
            read_header(file)  # fails with the file's name and versions on a shard this graspal cannot read
        self._files = files

    def trial_files(self) -> list[Path]:
        """The shards, in natural name order (shard-2 before shard-10)."""
        return list(self._files)

    def trials(self) -> Iterator[Trial]:
        """Every finished trial of every shard, shard by shard in :meth:`trial_files` order."""
        from graspal.recording import read_trials

        for file in self._files:
            yield from read_trials(file)

