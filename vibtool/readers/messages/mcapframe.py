"""The framing of an MCAP file, checked against the file's size before ``mcap`` or rosbags read it.

Both libraries read each record by the length it declares, and each chunk by
the sizes its record and its chunk index declare: a damaged length asks for
gigabytes (``MemoryError``), a damaged uncompressed size for more than a
machine has (``OverflowError`` in the decompressor); ``mcap`` also reads the
strings and maps inside a record straight from the file by the lengths they
declare. :func:`check_mcap` walks every record of the file (rosbags' scan and
``mcap``'s non-seeking reader read them all) and checks, before any library
reads the file: that each record ends inside the file; that the fields inside
the records ``mcap`` parses from the file fit their record (by parsing them
with ``mcap``'s own record classes from memory, where a wrong length cannot
allocate); that each chunk's sizes fit and are sane; and that every chunk and
message index the chunk indexes point at is a record of that kind. It reads no
message data and decompresses nothing.

Layouts (MCAP specification): a record is an ``uint8`` opcode, an ``uint64``
length and that many bytes; the Footer (opcode ``0x02``, 20 bytes) holds
``summary_start`` and ``summary_offset_start`` (``uint64``); a Chunk (``0x06``)
starts ``uint64`` start and end time, ``uint64`` uncompressed size, ``uint32``
CRC, the compression (``uint32`` length and text), then ``uint64`` length of
the records; a ChunkIndex (``0x08``) starts ``uint64`` start and end time,
chunk start offset and chunk length, then the message index offsets (``uint32``
byte length, entries of ``uint16`` channel and ``uint64`` offset), ``uint64``
message index length, the compression, and ``uint64`` compressed and
uncompressed sizes.
"""

from __future__ import annotations

import io
import struct
from pathlib import Path
from typing import Any

from ...errors import quote
from .bounded import BoundedFile, bounded
from .damage import DamagedLogError

__all__ = ["MAGIC", "MAX_CHUNK_BYTES", "check_mcap"]

#: The first (and last) bytes of every MCAP file.
MAGIC = b"\x89MCAP0\r\n"
#: The most bytes one chunk may hold uncompressed (recorders write a few MB a chunk).
MAX_CHUNK_BYTES = 2**30

_FOOTER, _CHUNK, _MESSAGE_INDEX, _CHUNK_INDEX = 0x02, 0x06, 0x07, 0x08
_RECORD_HEAD = 9  # opcode and length
_FOOTER_BODY = 8 + 8 + 4  # summary start, summary offset start, summary CRC


class _File(BoundedFile):
    """An MCAP file open for the walk: reads bounded by its size, errors naming it."""

    advice = "the file is damaged (`mcap recover` rescues intact chunks)"

    def record(self, pos: int, what: str, end: int) -> tuple[int, int]:
        """The opcode and length of the record at ``pos``, checked to end by ``end``."""
        if pos + _RECORD_HEAD > end:
            raise self.fail(f"{what} at byte {pos} starts too close to the end to hold a record")
        op, length = struct.unpack("<BQ", self.read(pos, _RECORD_HEAD, what, end))
        if pos + _RECORD_HEAD + length > end:
            raise self.fail(
                f"the file says {what} at byte {pos} is {length} bytes, more than the "
                f"{end - pos - _RECORD_HEAD} left of its {self.size}"
            )
        return op, length


def check_mcap(path: Path) -> None:
    """Check that every record a reader of ``path`` will look for lies inside the file.

    Parameters
    ----------
    path : Path
        An MCAP file.

    Raises
    ------
    DamagedLogError
        If the file is truncated (it does not end with the magic), or a length,
        offset or size it declares points past its end or is absurd; the
        message says which record, what the file says and the file's size.
    """
    with bounded(path, _File) as mcap:
        _walk(mcap)


def _walk(mcap: _File) -> None:
    handle, name, size = mcap.handle, mcap.name, mcap.size
    head = handle.read(len(MAGIC))
    if head != MAGIC:
        shown = (
            "the start of the MCAP magic and nothing else"
            if MAGIC.startswith(head)
            else f"not the MCAP magic {quote(MAGIC.decode('latin-1'))} but {quote(head.decode('latin-1'))}"
        )
        raise DamagedLogError(f"cannot read {name}: its first bytes are {shown}")
    footer_at = size - len(MAGIC) - _RECORD_HEAD - _FOOTER_BODY
    handle.seek(max(size - len(MAGIC), 0))
    if footer_at < len(MAGIC) or handle.read() != MAGIC:
        raise DamagedLogError(
            f"cannot read {name}: it does not end with the MCAP magic, so it is truncated (a "
            f"recording cut off, or still being written; `mcap recover` rescues the complete "
            f"chunks) or not MCAP"
        )
    op, length = mcap.record(footer_at, "the footer record", size - len(MAGIC))
    if op != _FOOTER or length != _FOOTER_BODY:
        raise mcap.fail(
            f"the footer at byte {footer_at} is a record of opcode {op:#04x} and {length} "
            f"bytes, not of opcode {_FOOTER:#04x} and {_FOOTER_BODY} bytes"
        )
    summary_start, offsets_start = struct.unpack("<QQ", mcap.read(footer_at + 9, 16, "the footer"))
    for label, at in (("summary", summary_start), ("summary offsets", offsets_start)):
        if at and not len(MAGIC) < at <= footer_at:
            raise mcap.fail(
                f"the footer says the {label} start at byte {at}, outside the file's "
                f"records (bytes {len(MAGIC)} to {footer_at})"
            )
    data_end = summary_start or footer_at
    found = _records(mcap, len(MAGIC), data_end, "the data section")
    if summary_start:
        found += _records(mcap, summary_start, footer_at, "the summary")
    _check_indexes(mcap, found, data_end)


# records mcap parses field by field from the file (Chunk, Message and MessageIndex are
# checked by hand below: parsing them would decompress or walk every message)
_PARSED = {
    0x01: "Header",
    0x03: "Schema",
    0x04: "Channel",
    0x08: "ChunkIndex",
    0x09: "Attachment",
    0x0A: "AttachmentIndex",
    0x0B: "Statistics",
    0x0C: "Metadata",
    0x0D: "MetadataIndex",
    0x0E: "SummaryOffset",
    0x0F: "DataEnd",
}


def _records(mcap: _File, pos: int, end: int, section: str) -> list[tuple[int, int, Any]]:
    """Walk the records from ``pos`` to ``end``; ``(position, opcode, parsed)`` of each.

    ``parsed`` is the ``mcap`` record for the kinds in :data:`_PARSED`, else None.
    """
    from mcap import records

    found: list[tuple[int, int, Any]] = []
    while pos < end:
        what = f"record {len(found) + 1} of {section}"
        op, length = mcap.record(pos, what, end)
        body = pos + _RECORD_HEAD
        parsed = None
        if op in _PARSED:
            kind = _PARSED[op]
            parsed = _parse(mcap, getattr(records, kind), mcap.read(body, length, what), pos, kind)
        elif op == _CHUNK:
            _chunk(mcap, pos, length, f"the chunk at byte {pos}")
        elif op == _MESSAGE_INDEX:
            (entries,) = struct.unpack("<I", mcap.read(body + 2, 4, what, body + length))
            mcap.read(body + 6, entries, "the entries of a message index", body + length)
        found.append((pos, op, parsed))
        pos = body + length
    return found


class _Exact(io.BytesIO):
    """A record's bytes that refuse a read past their end (``mcap`` checks only for none left)."""

    def read(self, size: int | None = -1) -> bytes:
        data = super().read(size)
        if size is not None and 0 <= size != len(data):
            raise EOFError(f"a field of {size} bytes, {len(data)} left")
        return data


def _parse(mcap: _File, kind: Any, body: bytes, pos: int, name: str) -> Any:
    """The record ``body`` parsed by ``mcap``'s class ``kind``, from memory.

    Each field must lie inside the record: from the file, ``mcap`` would read a
    length that runs past it into the records after (or ask for gigabytes).
    """
    from mcap.data_stream import ReadDataStream
    from mcap.exceptions import McapError

    try:
        return kind.read(ReadDataStream(_Exact(body)))
    except (McapError, EOFError, struct.error, UnicodeDecodeError) as exc:
        raise mcap.fail(
            f"the {name} record at byte {pos} is damaged: its fields do not fit its "
            f"{len(body)} bytes ({type(exc).__name__})"
        ) from exc


def _chunk(mcap: _File, pos: int, length: int, what: str) -> None:
    """The sizes inside the Chunk record at ``pos``, which mcap reads straight from the file."""
    end = pos + _RECORD_HEAD + length
    body = pos + _RECORD_HEAD
    uncompressed, _crc, name_length = struct.unpack("<QII", mcap.read(body + 16, 16, what, end))
    compression = mcap.read(body + 32, name_length, f"the compression name of {what}", end)
    (records,) = struct.unpack("<Q", mcap.read(body + 32 + name_length, 8, what, end))
    if body + 40 + name_length + records > end:
        raise mcap.fail(
            f"the file says the records of {what} are {records} bytes, more than the "
            f"{end - body - 40 - name_length} bytes left in the chunk"
        )
    if compression and uncompressed > MAX_CHUNK_BYTES:
        raise mcap.fail(
            f"{what} says it holds {uncompressed} bytes uncompressed, more than a chunk may "
            f"({MAX_CHUNK_BYTES}; its {quote(compression.decode('latin-1'))} data are "
            f"{records} bytes)"
        )


def _check_indexes(mcap: _File, found: list[tuple[int, int, Any]], data_end: int) -> None:
    """Each chunk index points at a chunk, and its message indexes at message indexes."""
    kinds = {pos: op for pos, op, _ in found if op in (_CHUNK, _MESSAGE_INDEX)}
    indexes = [parsed for _, op, parsed in found if op == _CHUNK_INDEX]
    for number, index in enumerate(indexes, 1):
        what = f"chunk index {number} of {len(indexes)}"
        start, length = index.chunk_start_offset, index.chunk_length
        if kinds.get(start) != _CHUNK or start + length > data_end:
            raise mcap.fail(
                f"{what} says its chunk is {length} bytes at byte {start}, where the file "
                f"holds no such chunk"
            )
        if index.compressed_size > length or index.uncompressed_size > MAX_CHUNK_BYTES:
            raise mcap.fail(
                f"{what} says its chunk of {length} bytes holds {index.compressed_size} bytes "
                f"compressed, {index.uncompressed_size} uncompressed (a chunk may hold "
                f"{MAX_CHUNK_BYTES})"
            )
        for channel, offset in index.message_index_offsets.items():
            if kinds.get(offset) != _MESSAGE_INDEX:
                raise mcap.fail(
                    f"{what} says the message index of channel {channel} is at byte {offset}, "
                    f"where the file holds no message index"
                )
