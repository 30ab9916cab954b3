"""Reading shards back in one sequential pass, so a file cut short by a killed writer still yields its
finished trials (DESIGN §5: ``SeekingReader.get_summary`` fails on such a file)."""

from __future__ import annotations

import io
import logging
import os
import struct
from dataclasses import dataclass
from itertools import chain
from pathlib import Path
from typing import Any, BinaryIO, Iterator

from mcap.exceptions import EndOfFile, McapError
from mcap.opcode import Opcode
from mcap.records import Attachment, Channel, Footer, Header, McapRecord, Message, Metadata
from mcap.stream_reader import CRCValidationError, StreamReader
from mcap.writer import MCAP0_MAGIC
from zstandard import ZstdError

from graspal.core.errors import InputError
from graspal.core.trial import Trial
from graspal.recording.format import (
    CONFIG_ATTACHMENT,
    METADATA_NAME,
    READABLE_VERSIONS,
    TRIAL_END,
    TRIAL_START,
    FormatError,
    Record,
    decode_trial,
    trial_id_of,
)

log = logging.getLogger(__name__)
PLANNED = "planned_trials"  # metadata: how many trials the collect stage planned for the shard

class ShardError(InputError):
    """A file is not a readable graspal shard; the message names the file."""


@dataclass(frozen=True)
class ShardHeader:
    """What a shard says about itself before its first trial."""

    path: Path
    format_version: int
    metadata: dict[str, str]  # the "graspal" metadata record: format_version, writer, the collect stage's extras
    config: str  # the resolved config (yaml text) attached by the writer; "" when none was attached


@dataclass(frozen=True)
class ShardScan:
    """The finished trials of a shard, without decoding them."""

    header: ShardHeader
    trial_ids: tuple[int, ...]  # every finished trial, in file order
    complete: bool  # the writer closed the file (footer read); False: it was cut short


def _intact_length(f: BinaryIO, path: Path) -> int:
    """Bytes of the file's leading run of whole records: where a killed writer's file is cut, the last
    record is incomplete, and the mcap parsers would read a short record without noticing."""
    size = os.fstat(f.fileno()).st_size
    if f.read(len(MCAP0_MAGIC)) != MCAP0_MAGIC:
        raise ShardError(f"{path}: empty or not an MCAP file")
    end = len(MCAP0_MAGIC)
    while end + 9 <= size:
        f.seek(end)
        opcode, length = struct.unpack("<BQ", f.read(9))
        if end + 9 + length > size:
            break
        end += 9 + length
        if opcode == Opcode.FOOTER:
            end += len(MCAP0_MAGIC) if end + len(MCAP0_MAGIC) <= size else 0
            break
    f.seek(0)
    return end


class _Prefix(io.RawIOBase):
    """The first ``end`` bytes of an open file, as a stream."""

    def __init__(self, f: BinaryIO, end: int) -> None:
        self._f, self._left = f, end

    def readable(self) -> bool:
        return True

    def readinto(self, buffer: Any) -> int:
        n = self._f.readinto(memoryview(buffer)[: self._left])  # type: ignore[attr-defined]
        self._left -= n
        return n


def _records(path: Path, emit_chunks: bool) -> Iterator[McapRecord]:
    """The file's whole records in order (chunks opened unless ``emit_chunks``), up to where it is cut."""
    try:
        with path.open("rb") as f:
            stream = _Prefix(f, _intact_length(f, path))
            try:
                yield from StreamReader(stream, emit_chunks=emit_chunks, validate_crcs=True).records
            except EndOfFile:  # the end of the whole records of a cut file
                return
            except (McapError, CRCValidationError, ZstdError, struct.error) as err:
                raise ShardError(f"{path}: corrupt MCAP record ({err})") from None
    except FileNotFoundError:
        raise ShardError(f"{path}: no such shard") from None


def _header(path: Path, records: Iterator[McapRecord]) -> tuple[ShardHeader, McapRecord | None]:
    """Read the records before the first data record; check the format version. Returns the data record too."""
    metadata: dict[str, str] | None = None
    config = ""
    first = None
    seen_header = False
    for record in records:
        if isinstance(record, Header):
            seen_header = True
        elif isinstance(record, Metadata):
            if record.name == METADATA_NAME:
                metadata = dict(record.metadata)
        elif isinstance(record, Attachment):
            if record.name == CONFIG_ATTACHMENT:
                config = record.data.decode("utf-8")
        else:
            first = record
            break
    if not seen_header:
        raise ShardError(f"{path}: empty or not an MCAP file")
    if metadata is None or "format_version" not in metadata:
        raise ShardError(
            f"{path}: not a graspal shard (no {METADATA_NAME!r} metadata record with a format_version "
            "before its first message)"
        )
    raw = metadata["format_version"]
    version = int(raw) if raw.isdigit() else None
    if version not in READABLE_VERSIONS:
        readable = ", ".join(map(str, READABLE_VERSIONS))
        raise ShardError(
            f"{path}: recording format version {raw!r} (written by {metadata.get('writer', 'unknown')}); "
            f"this graspal reads version {readable}"
        )
    return ShardHeader(path, version, metadata, config), first


class ShardReader:
    """One sequential pass over a shard; the header (and its format version) is checked on construction."""

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self._records = _records(self.path, emit_chunks=False)
        self.header, first = _header(self.path, self._records)
        if first is not None:
            self._records = chain([first], self._records)
        self.complete = False  # set once the pass reaches the footer
        self.kept = 0  # finished trials read so far
        self.unfinished = 0  # a trial started and never ended (the last one of a cut file)
        self._spent = False

    def raw_trials(self) -> Iterator[list[Record]]:
        """Each finished trial's messages, start to end, in file order; an unfinished last trial is dropped."""
        if self._spent:
            raise RuntimeError(f"{self.path}: a ShardReader reads its file once; make a new one")
        self._spent = True
        topics: dict[int, str] = {}
        current: list[Record] | None = None
        finished: set[int] = set()
        try:
            for record in self._records:
                if isinstance(record, Channel):
                    topics[record.id] = record.topic
                elif isinstance(record, Footer):
                    self.complete = True
                elif isinstance(record, Message):
                    topic = topics.get(record.channel_id)
                    if topic is None:
                        raise ShardError(f"{self.path}: a message on channel {record.channel_id}, never declared")
                    message = Record(topic, record.log_time, record.data, record.sequence)
                    if topic == TRIAL_START:
                        if current is not None:
                            raise ShardError(
                                f"{self.path}: trial {trial_id_of(message)} starts before trial "
                                f"{trial_id_of(current[0])} ended"
                            )
                        current = [message]
                    elif current is None:
                        raise ShardError(f"{self.path}: a {topic} message outside any trial")
                    else:
                        current.append(message)
                        if topic == TRIAL_END:
                            tid = trial_id_of(current[0])
                            if trial_id_of(message) != tid or tid in finished:
                                raise ShardError(
                                    f"{self.path}: trial {tid} ends as trial {trial_id_of(message)} "
                                    "or was already recorded in this shard"
                                )
                            finished.add(tid)
                            self.kept += 1
                            yield current
                            current = None
        except FormatError as err:  # a trial start or end without its trial id
            raise ShardError(f"{self.path}: {err}") from None
        self.unfinished = int(current is not None)

    def cut_note(self) -> str:
        """After a whole pass over a file cut short: how many trials it kept and how many it dropped."""
        planned = self.header.metadata.get(PLANNED, "")
        if planned.isdigit():
            dropped = f"dropped {int(planned) - self.kept} of the {planned} planned for it"
        else:
            dropped = f"dropped {self.unfinished} unfinished trial(s) and whatever followed the cut"
        return f"{self.path}: cut short (its writer never closed it): kept {self.kept} finished trial(s), {dropped}"

    def trials(self) -> Iterator[Trial]:
        """Each finished trial, decoded, in file order."""
        for records in self.raw_trials():
            try:
                yield decode_trial(records, self.header.format_version)
            except (ValueError, KeyError, TypeError) as err:
                raise ShardError(f"{self.path}: trial {trial_id_of(records[0])} is malformed: {err}") from err
        if not self.complete:
            log.warning(self.cut_note())


def read_header(path: Path | str) -> ShardHeader:
    """The shard's format version, metadata and attached config (reads only the file's first records)."""
    path = Path(path)
    records = _records(path, emit_chunks=True)
    try:
        return _header(path, records)[0]
    finally:
        records.close()


def read_trials(path: Path | str) -> Iterator[Trial]:
    """Every finished trial of the shard, in file order. Checks the format version before returning."""
    return ShardReader(path).trials()


def scan(path: Path | str) -> ShardScan:
    """Which trials a shard holds finished, and whether its writer closed it (for resuming collection)."""
    reader = ShardReader(path)
    ids = tuple(trial_id_of(records[0]) for records in reader.raw_trials())
    return ShardScan(reader.header, ids, reader.complete)
