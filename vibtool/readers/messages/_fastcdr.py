"""Fast extraction of one numeric field from raw ROS 2 CDR messages."""

from __future__ import annotations

import gc
import itertools
import struct
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...errors import InputError
from .reader import is_damage
from .rosmsg import field_value, has_header


@dataclass(frozen=True)
class RawMessages:
    """Equal-length raw messages of one topic in storage order: ``data`` is ``n * length`` bytes."""

    log_ns: np.ndarray
    data: bytes
    length: int


class NoFastPath(Exception):
    """The fast path does not apply; the caller deserialises instead."""


_FETCH_ROWS = 65536


def _read_sqlite(db: Any, topic: str, msgtype: str) -> RawMessages:
    query = "SELECT id, type, serialization_format FROM topics WHERE name = ?"
    rows = list(db.execute(query, (topic,)))
    if not rows or any(t != msgtype or fmt != "cdr" for _, t, fmt in rows):
        raise NoFastPath("not a CDR topic of its type")
    ids = [r[0] for r in rows]
    # rowid order is a plain table scan; sorting by time afterwards (stable) gives
    # ORDER BY timestamp, id without the index lookups
    query = f"SELECT timestamp, data FROM messages WHERE topic_id IN ({','.join('?' * len(ids))})"
    cursor = db.execute(query + " ORDER BY id", ids)
    stamps: list[np.ndarray] = []
    parts: list[bytes] = []
    length = None
    # a million rows make a million tuples: the cyclic collector, which can find no
    # cycles among them, would otherwise run hundreds of times
    enabled = gc.isenabled()
    gc.disable()
    try:
        while rows := list(itertools.islice(cursor, _FETCH_ROWS)):
            times, datas = zip(*rows)
            lengths = np.fromiter(map(len, datas), dtype=np.int64, count=len(datas))
            length = int(lengths[0]) if length is None else length
            if not (lengths == length).all():
                raise NoFastPath("messages of several lengths")
            stamps.append(np.array(times, dtype=np.int64))
            parts.append(b"".join(datas))
    finally:
        if enabled:
            gc.enable()
    return _in_time_order(stamps, parts, length)


def _in_time_order(stamps: list[np.ndarray], parts: list[bytes], length: int | None) -> RawMessages:
    """Stable-sort messages given in storage order by log time (usually they already are)."""
    if length is None:
        raise NoFastPath("no messages")
    log_ns, data = np.concatenate(stamps), b"".join(parts)
    if len(log_ns) > 1 and (np.diff(log_ns) < 0).any():
        order = np.argsort(log_ns, kind="stable")
        rows = np.frombuffer(data, dtype=np.uint8).reshape(len(log_ns), length)
        return RawMessages(log_ns[order], rows[order].tobytes(), length)
    return RawMessages(log_ns, data, length)


_MESSAGE_OPCODE = 0x05  # mcap.opcode.Opcode.MESSAGE
_MESSAGE_INDEX_OPCODE = 0x07  # mcap.opcode.Opcode.MESSAGE_INDEX
_MESSAGE_HEAD = 1 + 8 + 2 + 4 + 8 + 8  # opcode, length, channel, sequence, log and publish time


def _read_mcap(f: Any, topic: str, msgtype: str) -> RawMessages:
    from mcap.reader import SeekingReader

    f.seek(0)
    summary = SeekingReader(f, record_size_limit=f.size).get_summary()
    if summary is None or not summary.chunk_indexes:
        raise NoFastPath("no chunk index to find the topic's messages by")
    channels = [c for c in summary.channels.values() if c.topic == topic]
    for channel in channels:
        schema = summary.schemas.get(channel.schema_id)
        if channel.message_encoding != "cdr" or schema is None or schema.name != msgtype:
            raise NoFastPath("not a CDR topic of its type")
    ids = {c.id for c in channels}
    stamps: list[np.ndarray] = []
    parts: list[bytes] = []
    length = None
    for chunk_index in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
        indexes = chunk_index.message_index_offsets
        if not indexes:
            raise NoFastPath("no message index: which messages the chunk holds is unknown")
        offsets = [_message_index(f, indexes[c], c) for c in ids if c in indexes]
        if offsets:
            chunk = _chunk_bytes(f, chunk_index)
            log_ns, data, length = _chunk_messages(
                chunk, np.sort(np.concatenate(offsets)), ids, length
            )
            stamps.append(log_ns)
            parts.append(data)
    raw = _in_time_order(stamps, parts, length)
    # the index must account for every message the file says the topic has
    counts = summary.statistics.channel_message_counts if summary.statistics else None
    if counts is not None and sum(counts.get(c, 0) for c in ids) != len(raw.log_ns):
        raise NoFastPath("the index lacks messages")
    return raw


def _message_index(f: Any, offset: int, channel: int) -> np.ndarray:
    """The offsets (in the decompressed chunk) listed by the MessageIndex record at ``offset``."""
    f.seek(offset)
    opcode, _, channel_id, size = struct.unpack("<BQHI", f.read(15))
    if opcode != _MESSAGE_INDEX_OPCODE or channel_id != channel or size % 16:
        raise NoFastPath("not a message index record where the chunk index points")
    entries = f.read(size)
    return np.frombuffer(entries, dtype="<u8").reshape(-1, 2)[:, 1].astype(np.int64)


def _chunk_bytes(f: Any, chunk_index: Any) -> bytes:
    """The decompressed records of a chunk, read and checked (CRC) by ``mcap``."""
    from mcap.data_stream import ReadDataStream
    from mcap.records import Chunk
    from mcap.stream_reader import get_chunk_data_stream

    f.seek(chunk_index.chunk_start_offset + 1 + 8)  # past the opcode and record length
    stream, size = get_chunk_data_stream(Chunk.read(ReadDataStream(f)), validate_crc=True)
    data = stream.read(size)
    if len(data) != size:
        raise NoFastPath("short chunk")
    return data


def _rows(buf: np.ndarray, offsets: np.ndarray, start: int, width: int) -> np.ndarray:
    """``width`` bytes from ``start`` past each offset, as an ``(n, width)`` matrix."""
    steps = np.diff(offsets)
    if len(steps) and (steps == steps[0]).all():
        # messages evenly spaced (the usual case: one topic, one length): a strided view
        at, strides = int(offsets[0]) + start, (int(steps[0]), 1)
        return np.ndarray((len(offsets), width), np.uint8, buf, at, strides)
    return buf[(offsets + start)[:, None] + np.arange(width)]


def _field(rows: np.ndarray, start: int, dtype: str) -> np.ndarray:
    columns = rows[:, start : start + np.dtype(dtype).itemsize]
    return np.ascontiguousarray(columns).view(dtype).ravel()


def _chunk_messages(
    chunk: bytes, offsets: np.ndarray, channels: set[int], length: int | None
) -> tuple[np.ndarray, bytes, int]:
    """Log times and payloads of the Message records at ``offsets`` (sorted) in ``chunk``."""
    buf = np.frombuffer(chunk, dtype=np.uint8)
    if offsets[0] < 0 or offsets[-1] + _MESSAGE_HEAD > len(buf):
        raise NoFastPath("message offsets outside the chunk")
    head = _rows(buf, offsets, 0, _MESSAGE_HEAD)
    record_len = _field(head, 1, "<u8")
    size = int(record_len[0]) - (_MESSAGE_HEAD - 9)
    if (
        size < 4
        or (length is not None and size != length)
        or (head[:, 0] != _MESSAGE_OPCODE).any()
        or (record_len != record_len[0]).any()
        or not np.isin(_field(head, 9, "<u2"), list(channels)).all()
        or offsets[-1] + _MESSAGE_HEAD + size > len(buf)
        or (np.diff(offsets) < _MESSAGE_HEAD + size).any()  # listed twice, or overlapping
    ):
        raise NoFastPath("not messages of one length where the index points")
    log_ns = _field(head, 15, "<u8").astype(np.int64)
    return log_ns, _rows(buf, offsets, _MESSAGE_HEAD, size).tobytes(), size


#: How many messages, besides the first and the last, are deserialised to verify.
VERIFY_SAMPLE = 100

#: Walking a type that reads more counts than this is not worth it: no fast path.
MAX_COUNTS = 512

# the ROS primitives as CDR stores them (see rosbags.serde.primitives)
_DTYPES = {"bool": "u1", "byte": "i1", "char": "u1", "float32": "<f4", "float64": "<f8"}
_DTYPES |= {f"{u}int{8 * n}": f"<{u or 'i'}{n}" for u in ("", "u") for n in (1, 2, 4, 8)}
_STAMP = (("header", "stamp", "sec"), ("header", "stamp", "nanosec"))


#: ``(log_ns, header_ns, values)`` of one field of every message of a topic (header_ns
#: zeros without a header), as :data:`~vibtool.readers.messages.reader.Arrays`.
FastField = tuple[np.ndarray, np.ndarray, np.ndarray]


def fast_fields(
    reader: Any,
    topic: str,
    msgtype: str,
    paths: Sequence[tuple[str | int, ...]],
    typestore: Any,
) -> list[FastField | None]:
    """Several fields of every message on ``topic`` of an open rosbags ``AnyReader``'s one
    ROS 2 storage file (``.db3`` or ``.mcap``), each payload read once; None: not read."""
    parts = [getattr(part, "storage", None) for part in reader.readers]  # none: ROS 1
    files = [s for one in parts if one is not None for s in getattr(one, "storages", [one])]
    try:
        if len(files) != 1 or not paths:
            raise NoFastPath("not one ROS 2 storage file")  # a split bag is deserialised
        if getattr(files[0], "dbconn", None) is not None:
            raw = _read_sqlite(files[0].dbconn, topic, msgtype)
        else:
            raw = _read_mcap(files[0].bio, topic, msgtype)
        return _extract(raw, msgtype, [tuple(p) for p in paths], typestore)
    except Exception as exc:
        # a damaged file: the caller deserialises message by message, whose errors say what
        if not (isinstance(exc, NoFastPath | InputError) or is_damage(exc)):
            raise
        return [None] * len(paths)


class _Walker:
    """Follows the CDR layout of one message, as rosbags' deserialiser reads it: where the
    ``wanted`` fields sit, and the counts (and string ends) every message must share."""

    def __init__(self, typestore: Any, body: memoryview, wanted: set[tuple[str | int, ...]]):
        self.typestore, self.wanted = typestore, wanted
        self.body = body  # the message after its 4-byte encapsulation header
        self.pos = 0
        self.found: dict[tuple[str | int, ...], tuple[int, str]] = {}  # path: (offset, type)
        self.checks: list[tuple[int, str, int]] = []  # (offset, dtype, value)

    def struct(self, typename: str, here: tuple[str | int, ...]) -> None:
        for name, desc in self.typestore.get_msgdef(typename).fields:
            self.field(desc, (*here, name))

    def field(self, desc: tuple, here: tuple[str | int, ...]) -> None:
        from rosbags.interfaces import Nodetype

        kind, rest = desc
        if kind == Nodetype.NAME:
            self.struct(rest, here)
        elif kind == Nodetype.BASE and rest[0] == "string":
            length = self.count()
            if length == 0:  # a CDR string holds at least its NUL
                raise NoFastPath("empty CDR string")
            self.advance(length)
            self.checks.append((4 + self.pos - 1, "u1", 0))
        elif kind == Nodetype.BASE:
            self.primitives(rest[0], None, here)
        elif kind not in (Nodetype.ARRAY, Nodetype.SEQUENCE):
            raise NoFastPath(f"unknown node type {kind}")
        else:
            count = rest[1] if kind == Nodetype.ARRAY else self.count()
            if rest[0][0] == Nodetype.BASE and rest[0][1][0] in _DTYPES:
                self.primitives(rest[0][1][0], count, here)
            else:
                for i in range(count):
                    self.field(rest[0], (*here, i))

    def primitives(self, typ: str, count: int | None, here: tuple[str | int, ...]) -> None:
        """One primitive (``count`` None), or a block of them: aligned once, then packed."""
        if typ not in _DTYPES:  # float128, wstring, ...: rosbags' own business
            raise NoFastPath(f"unsupported primitive {typ}")
        if count == 0:
            return
        size = np.dtype(_DTYPES[typ]).itemsize
        self.pos = (self.pos + size - 1) & -size
        for path in self.wanted:
            if count is None and path == here:
                self.found[path] = (4 + self.pos, typ)
            elif count is not None and path[:-1] == here and isinstance(path[-1], int):
                if 0 <= path[-1] < count:
                    self.found[path] = (4 + self.pos + size * path[-1], typ)
        self.advance(size * (count or 1))

    def count(self) -> int:
        self.pos = (self.pos + 3) & -4
        (value,) = struct.unpack_from("<I", self.body, self.pos)
        self.checks.append((4 + self.pos, "<u4", value))
        if len(self.checks) > MAX_COUNTS:
            raise NoFastPath("too many counts to check")
        self.advance(4)
        return value

    def advance(self, size: int) -> None:
        self.pos += size
        if self.pos > len(self.body):
            raise NoFastPath("the layout runs past the end of the message")


def _column(raw: RawMessages, n: int, offset: int, dtype: str) -> np.ndarray:
    """The ``dtype`` at byte ``offset`` of each message, as a strided view of the raw bytes."""
    return np.ndarray(
        (n,), dtype=np.dtype(dtype), buffer=raw.data, offset=offset, strides=(raw.length,)
    )


def _values(raw: RawMessages, n: int, offset: int, typ: str) -> np.ndarray:
    column = _column(raw, n, offset, _DTYPES[typ])
    if typ == "bool":  # rosbags reads any non-zero byte as True
        return (column != 0).astype(np.float64)
    return column.astype(np.float64)


def _extract(
    raw: RawMessages, msgtype: str, paths: list[tuple[str | int, ...]], typestore: Any
) -> list[FastField | None]:
    n = len(raw.log_ns)
    first = raw.data[: raw.length]
    from rosbags.typesys.base import normalize_fieldname  # a keyword field gets a "_"

    targets = [tuple(p if isinstance(p, int) else normalize_fieldname(p) for p in t) for t in paths]
    stamped = has_header(msgtype, typestore)
    walker = _Walker(typestore, memoryview(first)[4:], {*targets, *(_STAMP if stamped else ())})
    walker.struct(msgtype, ())
    # rosbags accepts up to 3 bytes of padding after the last field, no more
    if not 4 + walker.pos <= raw.length <= 4 + walker.pos + 3:
        raise NoFastPath("the message does not end where its layout does")
    at = walker.found
    found = [t for t in targets if t in at]
    if not found:
        raise NoFastPath("field not found")
    _check_layout(raw, n, walker.checks)
    header_ns = np.zeros_like(raw.log_ns)
    if stamped:
        sec = _column(raw, n, at[_STAMP[0]][0], "<i4").astype(np.int64)
        nsec = _column(raw, n, at[_STAMP[1]][0], "<u4").astype(np.int64)
        header_ns = sec * 1_000_000_000 + nsec
    columns = {t: _values(raw, n, *at[t]) for t in found}
    kept = _verify(raw, columns, header_ns if stamped else None, msgtype, typestore)
    return [(raw.log_ns, header_ns, columns[t]) if t in kept else None for t in targets]


def _check_layout(raw: RawMessages, n: int, checks: list[tuple[int, str, int]]) -> None:
    """Every message is little-endian CDR with the first message's counts: the same layout."""
    if not (_column(raw, n, 0, "<u2") == 0x0100).all():  # bytes 00 01: CDR_LE
        raise NoFastPath("not all messages are little-endian CDR")
    for offset, dtype, value in checks:
        if not (_column(raw, n, offset, dtype) == value).all():
            raise NoFastPath("the layout varies between messages")


def _sample(n: int) -> np.ndarray:
    if n <= VERIFY_SAMPLE + 2:
        return np.arange(n)
    rng = np.random.default_rng(n)  # the same sample for the same file: reproducible
    middle = 1 + rng.choice(n - 2, size=VERIFY_SAMPLE, replace=False)
    return np.concatenate(([0, n - 1], np.sort(middle)))


def _verify(
    raw: RawMessages,
    columns: dict[tuple[str | int, ...], np.ndarray],
    header_ns: np.ndarray | None,
    msgtype: str,
    typestore: Any,
) -> set[tuple[str | int, ...]]:
    """Deserialise a sample of messages with rosbags: the fields that agree with it in all."""
    kept = set(columns)
    for i in _sample(len(raw.log_ns)).tolist():
        message = typestore.deserialize_cdr(
            raw.data[i * raw.length : (i + 1) * raw.length], msgtype
        )
        for target in list(kept):
            if not _same(field_value(message, target), columns[target][i]):
                kept.discard(target)
        if header_ns is not None:
            stamp = message.header.stamp
            if stamp.sec * 1_000_000_000 + stamp.nanosec != int(header_ns[i]):
                raise NoFastPath(f"header stamp of message {i} disagrees")
        if not kept:
            raise NoFastPath(f"message {i} disagrees with full deserialisation")
    return kept


def _same(decoded: Any, fast: float) -> bool:
    if isinstance(decoded, (str, bytes)) or not bool(np.isscalar(decoded)):
        return False
    return float(decoded) == fast or bool(np.isnan(float(decoded)) and np.isnan(fast))
