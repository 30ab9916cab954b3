"""Writing trials to a shard: one MCAP file per collection worker, each trial flushed whole."""

from __future__ import annotations

import logging
import os
from importlib.metadata import version
from pathlib import Path
from types import TracebackType
from typing import Mapping

from mcap.writer import CompressionType, Writer

from graspal.core import atomic
from graspal.core.trial import Trial
from graspal.recording.format import (
    CONFIG_ATTACHMENT,
    FORMAT_VERSION,
    METADATA_NAME,
    SLOT_NS,
    Record,
    encode_trial,
    schema_for,
    trial_id_of,
    upgrade,
)
from graspal.recording.reader import ShardReader

log = logging.getLogger(__name__)
WRITER = f"graspal {version('graspal')}"  # the installed distribution's version


class ShardWriter:
    """Writes trials to one shard (zstd chunks); a trial is finished once its end record is flushed.

    The file is first written under a temporary name of its own (graspal.core.atomic) and renamed onto ``path`` once its header,
    metadata, config and (when resuming) the trials it keeps are on disk, so ``path`` never
    holds less than the trials it held before. After each trial the writer flushes and
    fsyncs: a killed writer loses at most the trial in progress.

    ``resume=True`` continues an existing shard: its finished trials are copied message for
    message (no re-encoding; a shard of an older format version is re-encoded in this one, its
    trials moved onto the run's timeline) into the new file, an unfinished last trial is dropped,
    and writing goes on after them;
    :attr:`trial_ids` says which trials are already there. The result is byte-identical to a
    shard written without interruption. ``resume=False`` refuses to overwrite an existing shard.
    """

    def __init__(
        self,
        path: Path | str,
        config: str,
        metadata: Mapping[str, str] | None = None,
        *,
        resume: bool = False,
        chunk_size: int = 1024 * 1024,
    ) -> None:
        self.path = Path(path)
        extras = dict(metadata or {})
        if {"format_version", "writer"} & set(extras) or not all(isinstance(v, str) for v in extras.values()):
            raise ValueError(f"metadata={extras!r}: expected str values; format_version, writer are reserved")
        previous = ShardReader(self.path) if resume and self.path.exists() else None
        if self.path.exists() and not resume:
            raise FileExistsError(f"{self.path}: shard exists; pass resume=True to continue it")
        part = atomic.temporary_name(self.path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file = part.open("wb")
        except OSError as err:
            raise atomic.disk_error(self.path, err) from None
        self._mcap = Writer(self._file, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self._ids: list[int] = []
        try:
            self._mcap.start(library=WRITER)
            own = {"format_version": str(FORMAT_VERSION), "writer": WRITER}
            self._mcap.add_metadata(METADATA_NAME, {**own, **extras})
            self._mcap.add_attachment(0, 0, CONFIG_ATTACHMENT, "application/yaml", config.encode("utf-8"))
            for records in previous.raw_trials() if previous is not None else ():
                self._emit(upgrade(records, previous.header.format_version))
            self._sync()
        except OSError as err:
            self._file.close()
            part.unlink()
            raise atomic.disk_error(self.path, err) from None
        except BaseException:
            self._file.close()
            part.unlink()
            raise
        part.replace(self.path)  # the open file goes on writing under its new name
        self._closed = False

    @property
    def trial_ids(self) -> tuple[int, ...]:
        """The finished trials in this shard, in file order."""
        return tuple(self._ids)

    def write(self, trial: Trial) -> None:
        """Append a trial and flush it; a trial id may appear only once in a shard."""
        if self._closed:
            raise ValueError(f"{self.path}: shard is closed")
        if trial.trial_id in self._ids:
            raise ValueError(f"{self.path}: trial {trial.trial_id} is already in this shard")
        records = encode_trial(trial)
        self._check_span(records)
        try:
            self._emit(records)
            self._sync()
        except OSError as err:
            raise atomic.disk_error(self.path, err) from None

    def close(self) -> None:
        """Write the summary and footer (a closed shard reads with any MCAP reader, seeking ones too)."""
        if not self._closed:
            self._closed = True
            self._mcap.finish()
            self._sync()
            self._file.close()

    def __enter__(self) -> "ShardWriter":
        return self

    def __exit__(
        self, kind: type[BaseException] | None, err: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def _channel(self, topic: str) -> int:
        if topic not in self._channels:
            schema = schema_for(topic)
            if schema.name not in self._schemas:
                self._schemas[schema.name] = self._mcap.register_schema(schema.name, schema.encoding, schema.data)
            self._channels[topic] = self._mcap.register_channel(
                topic, schema.message_encoding, self._schemas[schema.name]
            )
        return self._channels[topic]

    def _check_span(self, records: list[Record]) -> None:
        """Warn where a trial outlasts its slot of the run's timeline (it then shares times with the next)."""
        span = records[-1].log_time - records[0].log_time
        if span >= SLOT_NS:
            tid = trial_id_of(records[0])
            log.warning("%s: trial %d lasts %.1f s, more than the %d s each trial has on the run's timeline: in "
                        "Foxglove it overlaps trial %d", self.path, tid, span / 1e9, SLOT_NS // 10**9, tid + 1)

    def _emit(self, records: list[Record]) -> None:
        """Add one whole trial's messages and finish the chunk, so no chunk spans two trials."""
        for r in records:
            self._mcap.add_message(self._channel(r.topic), r.log_time, r.data, r.log_time, r.sequence)
        self._ids.append(trial_id_of(records[-1]))
        self._mcap.flush()

    def _sync(self) -> None:
        self._file.flush()
        os.fsync(self._file.fileno())
