"""Raw messages of one topic from ROS 2 storage files, for the fast CDR path."""

from __future__ import annotations

import gc
import itertools
import struct
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .files import keep_open, log_file

__all__ = []

#: The first bytes of every SQLite 3 database (a rosbag2 ``.db3`` file).
SQLITE_MAGIC = b"SQLite format 3\x00"
#: The first (and last) bytes of every MCAP file.
MCAP_MAGIC = b"\x89MCAP0\r\n"


@dataclass(frozen=True)
class RawMessages:
    """Equal-length raw messages of one topic in storage order: ``data`` is ``n * length`` bytes."""

    log_ns: np.ndarray
    data: bytes
    length: int


class NoFastPath(Exception):
    """The fast path does not apply; the caller deserialises instead."""


def read_raw(storage: Any, topic: str, msgtype: str) -> RawMessages | None:
    """The raw messages of ``topic`` in a ``.db3`` or ``.mcap`` storage, when all have one length."""
    if isinstance(storage, Path):
        with keep_open():
            handle = log_file(storage)
            head = handle.head(16)
            if head.startswith(MCAP_MAGIC):
                return _read_mcap(handle, topic, msgtype)
        if head.startswith(SQLITE_MAGIC):
            import apsw

            db = apsw.Connection(
                f"file:{storage}?immutable=1",
                flags=apsw.SQLITE_OPEN_READONLY | apsw.SQLITE_OPEN_URI,
            )
            try:
                return _read_sqlite(db, topic, msgtype)
            finally:
                db.close()
        return None
    if getattr(storage, "dbconn", None) is not None:
        return _read_sqlite(storage.dbconn, topic, msgtype)
    return _read_mcap(storage.bio, topic, msgtype)


# --- rosbag2 sqlite3 -----------------------------------------------------------------------

_FETCH_ROWS = 65536


@contextmanager
def _gc_paused() -> Iterator[None]:
    # fetching a million rows makes a million tuples: the cyclic collector, which
    # can find no cycles among them, would otherwise run hundreds of times
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def _read_sqlite(db: Any, topic: str, msgtype: str) -> RawMessages | None:
    rows = list(
        db.execute("SELECT id, type, serialization_format FROM topics WHERE name = ?", (topic,))
    )
    if not rows or any(t != msgtype or fmt != "cdr" for _, t, fmt in rows):
        return None
    ids = [r[0] for r in rows]
    # rowid order is a plain table scan; sorting by time afterwards (stable) gives
    # ORDER BY timestamp, id without the index lookups
    cursor = db.execute(
        f"SELECT timestamp, data FROM messages WHERE topic_id IN "
        f"({','.join('?' * len(ids))}) ORDER BY id",
        ids,
    )
    stamps: list[np.ndarray] = []
    parts: list[bytes] = []
    length = None
    with _gc_paused():
        while rows := list(itertools.islice(cursor, _FETCH_ROWS)):
            times, datas = zip(*rows)
            lengths = np.fromiter(map(len, datas), dtype=np.int64, count=len(datas))
            length = int(lengths[0]) if length is None else length
            if not (lengths == length).all():
                return None
            stamps.append(np.array(times, dtype=np.int64))
            parts.append(b"".join(datas))
    if length is None:
        return None
    return _in_time_order(np.concatenate(stamps), b"".join(parts), length)


def _in_time_order(log_ns: np.ndarray, data: bytes, length: int) -> RawMessages:
    """Stable-sort messages given in storage order by log time (usually they already are)."""
    if len(log_ns) > 1 and (np.diff(log_ns) < 0).any():
        order = np.argsort(log_ns, kind="stable")
        rows = np.frombuffer(data, dtype=np.uint8).reshape(len(log_ns), length)
        return RawMessages(log_ns[order], rows[order].tobytes(), length)
    return RawMessages(log_ns, data, length)


# --- MCAP ----------------------------------------------------------------------------------

_MESSAGE_OPCODE = 0x05  # mcap.opcode.Opcode.MESSAGE
_MESSAGE_INDEX_OPCODE = 0x07  # mcap.opcode.Opcode.MESSAGE_INDEX
_MESSAGE_HEAD = 1 + 8 + 2 + 4 + 8 + 8  # opcode, length, channel, sequence, log and publish time


def _read_mcap(f: Any, topic: str, msgtype: str) -> RawMessages | None:
    from mcap.reader import SeekingReader

    f.seek(0)
    summary = SeekingReader(f, record_size_limit=f.size).get_summary()
    if summary is None:
        return None
    channels = _topic_channels(summary, topic, msgtype)
    if channels is None:
        return None
    if not summary.chunk_indexes:
        return _mcap_unchunked(f, channels)
    raw = _mcap_chunked(f, summary, channels)
    if raw is not None and summary.statistics is not None:
        # the index must account for every message the file says the topic has
        counts = summary.statistics.channel_message_counts
        if sum(counts.get(c, 0) for c in channels) != len(raw.log_ns):
            return None
    return raw


def _topic_channels(summary: Any, topic: str, msgtype: str) -> set[int] | None:
    """The ids of the channels of ``topic``, when all are CDR messages of ``msgtype``."""
    channels = [c for c in summary.channels.values() if c.topic == topic]
    for channel in channels:
        schema = summary.schemas.get(channel.schema_id)
        if channel.message_encoding != "cdr" or schema is None or schema.name != msgtype:
            return None
    return {c.id for c in channels} or None


def _mcap_unchunked(f: Any, channels: set[int]) -> RawMessages | None:
    """Messages outside chunks have no index: read them one by one with ``mcap``."""
    from mcap.reader import SeekingReader

    f.seek(0)
    stamps: list[int] = []
    parts: list[bytes] = []
    reader = SeekingReader(f, record_size_limit=f.size)
    with _gc_paused():
        for _, channel, message in reader.iter_messages(log_time_order=False):
            if channel.id not in channels:
                continue
            if parts and len(message.data) != len(parts[0]):
                return None
            stamps.append(message.log_time)
            parts.append(message.data)
    if not parts:
        return None
    return _in_time_order(np.array(stamps, dtype=np.int64), b"".join(parts), len(parts[0]))


def _mcap_chunked(f: Any, summary: Any, channels: set[int]) -> RawMessages | None:
    stamps: list[np.ndarray] = []
    parts: list[bytes] = []
    length = None
    for chunk_index in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
        if not chunk_index.message_index_offsets:
            return None  # no message index: which messages the chunk holds is unknown
        offsets = [
            _message_index(f, chunk_index.message_index_offsets[c], c)
            for c in channels
            if c in chunk_index.message_index_offsets
        ]
        if not offsets:
            continue
        chunk = _chunk_bytes(f, chunk_index)
        got = _chunk_messages(chunk, np.sort(np.concatenate(offsets)), channels, length)
        if got is None:
            return None
        length = got[2]
        stamps.append(got[0])
        parts.append(got[1])
    if length is None:
        return None
    return _in_time_order(np.concatenate(stamps), b"".join(parts), length)


def _message_index(f: Any, offset: int, channel: int) -> np.ndarray:
    """The offsets (in the decompressed chunk) listed by the MessageIndex record at ``offset``."""
    f.seek(offset)
    head = f.read(15)
    opcode, _, channel_id, size = struct.unpack("<BQHI", head)
    if opcode != _MESSAGE_INDEX_OPCODE or channel_id != channel or size % 16:
        raise NoFastPath("not a message index record where the chunk index points")
    entries = f.read(size)
    if len(entries) != size:
        raise NoFastPath("truncated message index")
    return np.frombuffer(entries, dtype="<u8").reshape(-1, 2)[:, 1].astype(np.int64)


def _chunk_bytes(f: Any, chunk_index: Any) -> bytes:
    """The decompressed records of a chunk, read and checked (CRC) by ``mcap``."""
    from mcap.data_stream import ReadDataStream
    from mcap.records import Chunk
    from mcap.stream_reader import get_chunk_data_stream

    f.seek(chunk_index.chunk_start_offset + 1 + 8)  # past the opcode and record length
    chunk = Chunk.read(ReadDataStream(f))
    stream, size = get_chunk_data_stream(chunk, validate_crc=True)
    data = stream.read(size)
    if len(data) != size:
        raise NoFastPath("short chunk")
    return data


def _rows(buf: np.ndarray, offsets: np.ndarray, start: int, width: int) -> np.ndarray:
    """``width`` bytes from ``start`` past each offset, as an ``(n, width)`` matrix."""
    steps = np.diff(offsets)
    if len(steps) and (steps == steps[0]).all():
        # messages evenly spaced (the usual case: one topic, one length): a strided view
        return np.ndarray(
            (len(offsets), width),
            dtype=np.uint8,
            buffer=buf,
            offset=int(offsets[0]) + start,
            strides=(int(steps[0]), 1),
        )
    return buf[(offsets + start)[:, None] + np.arange(width)]


def _field(rows: np.ndarray, start: int, dtype: str) -> np.ndarray:
    return (
        np.ascontiguousarray(rows[:, start : start + np.dtype(dtype).itemsize]).view(dtype).ravel()
    )


def _chunk_messages(
    chunk: bytes, offsets: np.ndarray, channels: set[int], length: int | None
) -> tuple[np.ndarray, bytes, int] | None:
    """Log times and payloads of the Message records at ``offsets`` (sorted) in ``chunk``."""
    buf = np.frombuffer(chunk, dtype=np.uint8)
    if offsets[0] < 0 or offsets[-1] + _MESSAGE_HEAD > len(buf):
        return None
    head = _rows(buf, offsets, 0, _MESSAGE_HEAD)
    record_len = _field(head, 1, "<u8")
    size = int(record_len[0]) - (_MESSAGE_HEAD - 9)
    if size < 4 or (length is not None and size != length):
        return None
    if (
        (head[:, 0] != _MESSAGE_OPCODE).any()
        or (record_len != record_len[0]).any()
        or not np.isin(_field(head, 9, "<u2"), list(channels)).all()
        or offsets[-1] + _MESSAGE_HEAD + size > len(buf)
        or (np.diff(offsets) < _MESSAGE_HEAD + size).any()
    ):  # listed twice, or overlapping
        return None
    log_ns = _field(head, 15, "<u8").astype(np.int64)
    return log_ns, _rows(buf, offsets, _MESSAGE_HEAD, size).tobytes(), size
