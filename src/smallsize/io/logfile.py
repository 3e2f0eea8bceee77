"""SSL log files (format version 1): streaming reader and writer.

The format (ssl-protocols.md §7, as written by ssl-go-tools and ssl-logtools), all integers
big-endian:

    header  12 ASCII bytes "SSL_LOG_FILE", int32 version (= 1)
    record  int64 receive timestamp (ns, Unix), int32 message type, int32 payload size, payload

An optional index trailer (ssl-go-tools) is one last record of type INDEX_2021 with timestamp 0
whose payload is the int64 offsets of all earlier records, an int64 "seek-back" (the whole
index record's length, header included) and the ASCII marker "INDEXED".

`.log.gz` is the same byte stream gzip-compressed. Compression is detected from the file's
magic bytes, so a misnamed file still opens.
"""

from __future__ import annotations

import enum
import gzip
import io
import logging
import os
import struct
import weakref
import zlib
from collections.abc import Collection, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, Self

from google.protobuf import unknown_fields
from google.protobuf.message import DecodeError, Message

from smallsize.proto import (
    ssl_gc_referee_message_pb2,
    ssl_vision_wrapper_pb2,
    ssl_vision_wrapper_tracked_pb2,
)

__all__ = [
    "FILE_MAGIC",
    "FORMAT_VERSION",
    "HEADER_SIZE",
    "MAX_PAYLOAD_SIZE",
    "RECORD_HEADER_SIZE",
    "LogFormatError",
    "LogReader",
    "LogRecord",
    "LogWriter",
    "MessageType",
    "PayloadDecodeError",
]

_log = logging.getLogger(__name__)

FILE_MAGIC = b"SSL_LOG_FILE"
FORMAT_VERSION = 1
HEADER_SIZE = 16  # magic + int32 version; the first record starts here
RECORD_HEADER_SIZE = 16  # int64 timestamp + int32 type + int32 size
# A vision packet is a few hundred bytes and a geometry packet a few kB; anything this large is
# a damaged size field, and refusing it keeps a corrupt file from allocating gigabytes.
MAX_PAYLOAD_SIZE = 64 * 1024 * 1024
INDEX_MARKER = b"INDEXED"
_INDEX_TRAILER_SIZE = 8 + len(INDEX_MARKER)  # int64 seek-back + marker
_GZIP_MAGIC = b"\x1f\x8b"

_FILE_HEADER = struct.Struct(">12si")
_RECORD_HEADER = struct.Struct(">qii")
_INT64 = struct.Struct(">q")
_INT64_MIN, _INT64_MAX = -(2**63), 2**63 - 1
_READ_BUFFER = 1 << 16


class MessageType(enum.IntEnum):
    """Record types of the log format (ssl-logtools / ssl-go-tools numbering)."""

    BLANK = 0  # ignore
    UNKNOWN = 1  # guess the type by parsing
    SSL_VISION_2010 = 2  # legacy vision wrapper
    SSL_REFBOX_2013 = 3  # Referee (game controller)
    SSL_VISION_2014 = 4  # SSL_WrapperPacket
    SSL_VISION_TRACKER_2020 = 5  # TrackerWrapperPacket
    INDEX_2021 = 6  # index trailer


# Plain tuple lookup: MessageType(n) costs a few hundred ns per record on the hot read path.
_TYPE_BY_ID: tuple[MessageType, ...] = tuple(MessageType)

_WrapperPacket = ssl_vision_wrapper_pb2.SSL_WrapperPacket
_Referee = ssl_gc_referee_message_pb2.Referee
_TrackerWrapperPacket = ssl_vision_wrapper_tracked_pb2.TrackerWrapperPacket

_CLASS_BY_TYPE: dict[MessageType, type[Message]] = {
    MessageType.SSL_VISION_2010: _WrapperPacket,
    MessageType.SSL_REFBOX_2013: _Referee,
    MessageType.SSL_VISION_2014: _WrapperPacket,
    MessageType.SSL_VISION_TRACKER_2020: _TrackerWrapperPacket,
}
# Order of guesses for MESSAGE_UNKNOWN: the most common stream first.
_UNKNOWN_CANDIDATES: tuple[type[Message], ...] = (_WrapperPacket, _Referee, _TrackerWrapperPacket)


class LogFormatError(ValueError):
    """The log file is not a valid SSL log: bad header, or a damaged record.

    `path` is the file and `offset` the byte offset (in the uncompressed stream) of the damaged
    part, or None when the problem is not at one place.
    """

    def __init__(self, message: str, *, path: str | os.PathLike[str], offset: int | None) -> None:
        super().__init__(message)
        self.path = os.fspath(path)
        self.offset = offset


class PayloadDecodeError(ValueError):
    """A record's payload is not a valid message of its declared type."""

    def __init__(self, message: str, *, offset: int, type: MessageType) -> None:
        super().__init__(message)
        self.offset = offset
        self.type = type


def _has_unknown_fields(msg: Message) -> bool:
    """True when msg or any sub-message holds fields its schema does not know."""
    if len(unknown_fields.UnknownFieldSet(msg)):
        return True
    for field, value in msg.ListFields():
        if field.message_type is None:
            continue
        if field.is_repeated:
            if field.message_type.GetOptions().map_entry:
                continue  # map values: not used by the SSL protocols, not worth the walk
            if any(_has_unknown_fields(item) for item in value):
                return True
        elif _has_unknown_fields(value):
            return True
    return False


def _parse_strict(cls: type[Message], payload: bytes) -> Message:
    """Parse and insist on the required fields: upb's FromString alone does not check them."""
    msg = cls.FromString(payload)
    if not msg.IsInitialized():
        missing = ", ".join(msg.FindInitializationErrors()[:5])
        raise DecodeError(f"missing required fields: {missing}")
    return msg


@dataclass(frozen=True, slots=True)
class LogRecord:
    """One record of a log file, payload still encoded.

    `offset` is the byte offset of the record header in the (uncompressed) file.
    """

    timestamp_ns: int
    type: MessageType
    payload: bytes
    offset: int

    @property
    def size(self) -> int:
        """Whole record length in bytes, header included."""
        return RECORD_HEADER_SIZE + len(self.payload)

    def decode(self) -> Message:
        """The payload as a protobuf message.

        SSL_VISION_2014 and SSL_VISION_2010 give an SSL_WrapperPacket, SSL_REFBOX_2013 a
        Referee, SSL_VISION_TRACKER_2020 a TrackerWrapperPacket; UNKNOWN tries each.
        Raises PayloadDecodeError when the payload does not parse (or lacks required fields),
        and for BLANK and INDEX_2021 records, which carry no message.
        """
        if self.type is MessageType.UNKNOWN:
            return self._decode_unknown()
        cls = _CLASS_BY_TYPE.get(self.type)
        if cls is None:
            raise PayloadDecodeError(
                f"record at byte {self.offset} is {self.type.name}: it carries no message",
                offset=self.offset,
                type=self.type,
            )
        try:
            if self.type is MessageType.SSL_VISION_2010:
                return self._decode_legacy_vision()
            return _parse_strict(cls, self.payload)
        except DecodeError as e:
            raise PayloadDecodeError(
                f"record at byte {self.offset} ({self.type.name}): payload of "
                f"{len(self.payload)} bytes is not a valid {cls.DESCRIPTOR.name}: {e}",
                offset=self.offset,
                type=self.type,
            ) from e

    def _decode_legacy_vision(self) -> Message:
        # The 2010 detection frame is wire-compatible with today's, but the 2010 geometry used
        # other field numbers for other quantities (line width where field_length is now, ...).
        # Reading it with today's schema would give plausible-looking wrong numbers, so the
        # geometry is dropped and only the detection is kept.
        msg = _WrapperPacket()
        msg.MergeFromString(self.payload)
        msg.ClearField("geometry")
        if not msg.IsInitialized():
            missing = ", ".join(msg.FindInitializationErrors()[:5])
            raise DecodeError(f"missing required fields: {missing}")
        return msg

    def _decode_unknown(self) -> Message:
        # A wrong schema often "parses" (protobuf keeps what it does not know as unknown
        # fields), so a guess counts only if it is complete, non-empty and fully understood.
        for cls in _UNKNOWN_CANDIDATES:
            try:
                msg = _parse_strict(cls, self.payload)
            except DecodeError:
                continue
            if msg.ListFields() and not _has_unknown_fields(msg):
                return msg
        raise PayloadDecodeError(
            f"record at byte {self.offset} (UNKNOWN): payload of {len(self.payload)} bytes is "
            "not a valid SSL_WrapperPacket, Referee or TrackerWrapperPacket",
            offset=self.offset,
            type=self.type,
        )


def _types_filter(types: Collection[MessageType | int] | None) -> frozenset[MessageType] | None:
    if types is None:
        return None
    return frozenset(MessageType(t) for t in types)


def _is_gzip(path: Path) -> bool:
    with open(path, "rb") as f:
        return f.read(2) == _GZIP_MAGIC


class LogReader:
    """Streaming reader of an SSL log file (`.log`, or gzip-compressed whatever its name).

        with LogReader("match.log.gz") as log:
            for record in log:                       # LogRecord, payload not decoded
                ...
            for record, msg in log.messages(types={MessageType.SSL_VISION_2014}):
                ...

    The header is checked on construction. Iteration reads one record at a time and never
    holds the file in memory; each iteration starts again at the first record and has its own
    file handle. Index records are skipped. A damaged file yields every good record before the
    damage, then raises LogFormatError naming the file and the damaged record's byte offset.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.name = os.fspath(path)  # as the caller spelled it, for error messages
        try:
            self.compressed = _is_gzip(self.path)
        except OSError as e:
            raise LogFormatError(f"{self.name}: cannot open: {e}", path=path, offset=None) from e
        self._closed = False
        self._iterators: weakref.WeakSet[Iterator[Any]] = weakref.WeakSet()
        self._index: tuple[int, ...] | None | bool = False  # False: not looked for yet
        self.bad_payloads = 0  # payloads skipped by messages(skip_bad_payloads=True)
        with self._open_stream() as stream:
            self._check_header(stream)

    # -- context manager -------------------------------------------------------------------

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the file handles of every iteration still running."""
        self._closed = True
        for it in list(self._iterators):
            it.close()  # type: ignore[attr-defined]

    # -- reading ---------------------------------------------------------------------------

    def __iter__(self) -> Iterator[LogRecord]:
        return self.records()

    def records(self, *, include_index: bool = False) -> Iterator[LogRecord]:
        """All records from the first, in file order (index records only if asked)."""
        return self.records_from(HEADER_SIZE, include_index=include_index)

    def records_from(self, offset: int, *, include_index: bool = False) -> Iterator[LogRecord]:
        """Records starting at byte `offset`, which must be the start of a record (an entry
        of index(), or a LogRecord.offset). A compressed file is decompressed up to there."""
        if self._closed:
            raise ValueError(f"{self.name}: reader is closed")
        if offset < HEADER_SIZE:
            raise ValueError(f"record offsets start at {HEADER_SIZE}, got {offset}")
        it = self._iter_records(offset, include_index)
        self._iterators.add(it)
        return it

    def messages(
        self,
        types: Collection[MessageType | int] | None = None,
        *,
        skip_bad_payloads: bool = False,
    ) -> Iterator[tuple[LogRecord, Message]]:
        """(record, decoded message) for every record of the given types (default: all that
        carry a message). A payload that does not decode raises LogFormatError, or with
        skip_bad_payloads is counted in `bad_payloads`, logged, and skipped."""
        wanted = _types_filter(types)
        for record in self.records():
            if record.type is MessageType.BLANK:
                continue
            if wanted is not None and record.type not in wanted:
                continue
            try:
                msg = record.decode()
            except PayloadDecodeError as e:
                if skip_bad_payloads:
                    self.bad_payloads += 1
                    _log.debug("%s: skipping bad payload: %s", self.name, e)
                    continue
                raise LogFormatError(f"{self.name}: {e}", path=self.path, offset=e.offset) from e
            yield record, msg

    def index(self) -> tuple[int, ...] | None:
        """Offsets of all records from the index trailer, or None when the file has no valid
        index or is compressed (an index is for seeking, and gzip cannot seek)."""
        if self._index is False:
            self._index = None if self.compressed else self._read_index()
        return self._index  # type: ignore[return-value]

    # -- internals -------------------------------------------------------------------------

    def _open_stream(self) -> IO[bytes]:
        if self.compressed:
            raw = _GzipRawStream(open(self.path, "rb"))  # noqa: SIM115 (closed with raw)
            return io.BufferedReader(raw, _READ_BUFFER)
        return open(self.path, "rb", buffering=_READ_BUFFER)  # noqa: SIM115 (caller closes)

    def _error(self, offset: int | None, text: str) -> LogFormatError:
        return LogFormatError(f"{self.name}: {text}", path=self.path, offset=offset)

    def _check_header(self, stream: IO[bytes]) -> None:
        try:
            head = stream.read(HEADER_SIZE)
        except (OSError, EOFError, zlib.error) as e:
            raise self._error(0, f"unreadable header at byte 0: {e}") from e
        magic = head[: len(FILE_MAGIC)]
        if magic != FILE_MAGIC:
            raise self._error(
                0, f"not an SSL log file: header at byte 0 is {magic!r}, expected {FILE_MAGIC!r}"
            )
        if len(head) < HEADER_SIZE:
            raise self._error(
                len(FILE_MAGIC), f"truncated header at byte {len(FILE_MAGIC)}: no format version"
            )
        _, version = _FILE_HEADER.unpack(head)
        if version != FORMAT_VERSION:
            raise self._error(
                len(FILE_MAGIC),
                f"unsupported log format version {version} at byte {len(FILE_MAGIC)} (only "
                f"version {FORMAT_VERSION} is supported; convert legacy logs with ssl-logtools)",
            )

    def _iter_records(self, start: int, include_index: bool) -> Iterator[LogRecord]:
        unpack = _RECORD_HEADER.unpack
        types = _TYPE_BY_ID
        n_types = len(types)
        index_type = MessageType.INDEX_2021
        offset = start
        try:
            with self._open_stream() as stream:
                read = stream.read
                self._skip_to(stream, start)
                while True:
                    head = read(RECORD_HEADER_SIZE)
                    if len(head) < RECORD_HEADER_SIZE:
                        if not head:
                            return  # clean end of file
                        raise self._error(
                            offset,
                            f"truncated record at byte {offset}: expected a "
                            f"{RECORD_HEADER_SIZE}-byte record header, found {len(head)} bytes",
                        )
                    timestamp, type_id, size = unpack(head)
                    if not 0 <= type_id < n_types:
                        raise self._error(
                            offset, f"corrupt record at byte {offset}: unknown type {type_id}"
                        )
                    if not 0 <= size <= MAX_PAYLOAD_SIZE:
                        raise self._error(
                            offset,
                            f"corrupt record at byte {offset}: implausible payload size {size} "
                            f"(limit {MAX_PAYLOAD_SIZE})",
                        )
                    payload = read(size)
                    if len(payload) < size:
                        raise self._error(
                            offset,
                            f"truncated record at byte {offset}: expected {size} payload bytes, "
                            f"found {len(payload)}",
                        )
                    rtype = types[type_id]
                    if rtype is not index_type or include_index:
                        yield LogRecord(timestamp, rtype, payload, offset)
                    offset += RECORD_HEADER_SIZE + size
        except (OSError, EOFError, zlib.error) as e:
            # damaged compressed data: name the record whose bytes could not be read
            raise self._error(offset, f"unreadable data in the record at byte {offset}: {e}") from e

    def _skip_to(self, stream: IO[bytes], start: int) -> None:
        if not self.compressed:
            stream.seek(start)
            return
        remaining = start
        while remaining:  # gzip cannot seek: decompress and drop what comes before `start`
            chunk = stream.read(min(remaining, _READ_BUFFER))
            if not chunk:
                raise self._error(start, f"offset {start} is past the end of the file")
            remaining -= len(chunk)

    def _read_index(self) -> tuple[int, ...] | None:
        with open(self.path, "rb") as f:
            end = f.seek(0, os.SEEK_END)
            if end < HEADER_SIZE + RECORD_HEADER_SIZE + _INDEX_TRAILER_SIZE:
                return None
            f.seek(end - _INDEX_TRAILER_SIZE)
            trailer = f.read(_INDEX_TRAILER_SIZE)
            if trailer[8:] != INDEX_MARKER:
                return None
            (seek_back,) = _INT64.unpack(trailer[:8])
            start = end - seek_back
            n_bytes = seek_back - RECORD_HEADER_SIZE - _INDEX_TRAILER_SIZE
            if start < HEADER_SIZE or n_bytes < 0 or n_bytes % 8:
                _log.debug("%s: ignoring index with implausible seek-back %d", self.name, seek_back)
                return None
            f.seek(start)
            timestamp, type_id, size = _RECORD_HEADER.unpack(f.read(RECORD_HEADER_SIZE))
            if type_id != MessageType.INDEX_2021 or timestamp != 0 or size != n_bytes + 15:
                _log.debug("%s: ignoring index: its record header does not match", self.name)
                return None
            offsets = struct.unpack(f">{n_bytes // 8}q", f.read(n_bytes))
        if any(not HEADER_SIZE <= o < start for o in offsets):
            _log.debug("%s: ignoring index: an offset is outside the records", self.name)
            return None
        return offsets


class _GzipRawStream(io.RawIOBase):
    """Decompresses a gzip file (one or more members) as a raw stream.

    Unlike gzip.GzipFile, a file cut short is not an exception here: the stream hands out
    every byte that could be decompressed and then ends, so the record reader sees an exact
    truncation point ("expected 312 payload bytes, found 17") and every good record before it.
    Corrupt compressed data raises zlib.error, but deflate carries only one CRC per member,
    at its end: damaged data can first decompress to wrong bytes, so the records just before
    such an error may hold garbled payloads (decode() then usually refuses them).
    """

    def __init__(self, file: IO[bytes]) -> None:
        super().__init__()
        self._file = file
        self._inflate = zlib.decompressobj(wbits=31)  # 31: gzip header and trailer
        self._pending = b""
        self._eof = False

    def readable(self) -> bool:
        return True

    def readinto(self, buffer: Any) -> int:
        view = memoryview(buffer).cast("B")
        while not self._pending and not self._eof:
            self._fill(len(view))
        n = min(len(view), len(self._pending))
        view[:n] = self._pending[:n]
        self._pending = self._pending[n:]
        return n

    def _fill(self, want: int) -> None:
        inflate = self._inflate
        if inflate.eof:
            rest = inflate.unused_data
            if not rest:
                rest = self._file.read(_READ_BUFFER)
            if not rest:
                self._eof = True
                return
            # a concatenated gzip member (what `cat a.gz b.gz` makes) starts here
            self._inflate = inflate = zlib.decompressobj(wbits=31)
            self._pending = inflate.decompress(rest, max(want, _READ_BUFFER))
            return
        data = inflate.unconsumed_tail or self._file.read(_READ_BUFFER)
        if not data:
            # the file ends: a truncated member still hands out what it holds, then ends
            self._pending = inflate.flush()
            self._eof = True
            return
        self._pending = inflate.decompress(data, max(want, _READ_BUFFER))

    def close(self) -> None:
        if not self.closed:
            self._file.close()
        super().close()


class LogWriter:
    """Writes an SSL log file (gzip-compressed when the path ends with `.gz`).

        with LogWriter("out.log", index=True) as log:
            log.write(time.time_ns(), MessageType.SSL_VISION_2014, packet)

    With index=True, close() appends the ssl-go-tools index trailer (the record offsets, as
    positions in the uncompressed stream).
    """

    def __init__(self, path: str | os.PathLike[str], index: bool = False) -> None:
        self.path = Path(path)
        self._indexed = index
        self._offsets: list[int] = []
        self._offset = HEADER_SIZE
        self._file: IO[bytes] | None
        if self.path.name.endswith(".gz"):
            self._file = gzip.open(self.path, "wb")  # noqa: SIM115 (closed by close())
        else:
            self._file = open(self.path, "wb")  # noqa: SIM115 (closed by close())
        self._file.write(_FILE_HEADER.pack(FILE_MAGIC, FORMAT_VERSION))

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def closed(self) -> bool:
        return self._file is None

    def write(self, timestamp_ns: int, type: MessageType | int, message: Message | bytes) -> int:
        """Append one record; return its byte offset. `message` is a protobuf message
        (serialized here) or an already-encoded payload."""
        if self._file is None:
            raise ValueError(f"{self.path}: writer is closed")
        rtype = MessageType(type)
        if rtype is MessageType.INDEX_2021:
            raise ValueError("index records are written by close() when index=True")
        if not _INT64_MIN <= timestamp_ns <= _INT64_MAX:
            raise ValueError(f"timestamp {timestamp_ns} ns does not fit in int64")
        if isinstance(message, bytes | bytearray | memoryview):
            payload = bytes(message)
        else:
            payload = message.SerializeToString()
        if len(payload) > MAX_PAYLOAD_SIZE:
            raise ValueError(f"payload of {len(payload)} bytes exceeds {MAX_PAYLOAD_SIZE}")
        offset = self._offset
        self._file.write(_RECORD_HEADER.pack(timestamp_ns, rtype, len(payload)))
        self._file.write(payload)
        if self._indexed:
            self._offsets.append(offset)
        self._offset += RECORD_HEADER_SIZE + len(payload)
        return offset

    def write_record(self, record: LogRecord) -> int:
        """Append a record read from another log (for copying and filtering)."""
        return self.write(record.timestamp_ns, record.type, record.payload)

    def close(self) -> None:
        """Write the index trailer (if asked for) and close the file."""
        if self._file is None:
            return
        try:
            if self._indexed:
                payload_size = 8 * len(self._offsets) + _INDEX_TRAILER_SIZE
                self._file.write(_RECORD_HEADER.pack(0, MessageType.INDEX_2021, payload_size))
                self._file.write(struct.pack(f">{len(self._offsets)}q", *self._offsets))
                self._file.write(_INT64.pack(RECORD_HEADER_SIZE + payload_size))
                self._file.write(INDEX_MARKER)
        finally:
            self._file.close()
            self._file = None
