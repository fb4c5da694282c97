"""The framing of a ROS 1 bag, checked against the file's size before rosbags reads it.

rosbags reads a bag's records where the file says they are, and reads as many
bytes as each record says it holds: a damaged length asks for gigabytes
(``MemoryError``), a damaged position lands in the middle of a message. The
walk here follows the same path through the file rosbags' ``Reader.open``
takes (bag format 2.0: the bag header record, the connection and chunk-info
records at ``index_pos``, and each chunk's header, data size and index records)
and checks every length and position against the file before anything is read,
so a damaged bag is one error saying where, what the file says and how large
the file is. It reads only record headers (a few bytes each, no message data).

Record layout (from the rosbag 2.0 format): ``uint32`` header length, the
header (fields of ``uint32`` length, ``name=value``), ``uint32`` data length,
the data.
"""

from __future__ import annotations

import struct
from pathlib import Path

from ...errors import quote
from .bounded import BoundedFile, bounded
from .damage import DamagedLogError

__all__ = ["MAGIC", "check_bag1"]

#: The first line of every ROS 1 bag of format 2.0 (the only one rosbags reads).
MAGIC = b"#ROSBAG V2.0\n"

_OP_BAG_HEADER, _OP_CHUNK, _OP_CONNECTION, _OP_CHUNK_INFO = 0x03, 0x05, 0x07, 0x06
_INDEX_ENTRY = 12  # bytes of one index entry: time (8) and offset (4)
_CHUNK_INFO_ENTRY = 8  # bytes of one per-connection count in a chunk-info record


class _Bag(BoundedFile):
    """A bag file open for the walk: reads bounded by its size, errors naming it."""

    advice = "the bag is cut off or its index is damaged (`rosbag reindex` repairs it)"

    def uint32(self, pos: int, what: str) -> int:
        (value,) = struct.unpack("<I", self.read(pos, 4, f"the length of {what}"))
        return int(value)

    def header(self, pos: int, what: str) -> tuple[dict[str, bytes], int]:
        """The fields of the record header at ``pos``, and where the header ends."""
        length = self.uint32(pos, what)
        raw = self.read(pos + 4, length, f"the header of {what}")
        fields, at = {}, 0
        while at < length:
            if at + 4 > length:
                raise self.fail(f"the header of {what} at byte {pos} ends inside a field")
            (size,) = struct.unpack_from("<I", raw, at)
            if at + 4 + size > length:
                raise self.fail(
                    f"a field of the header of {what} at byte {pos} is {size} bytes, more "
                    f"than the {length - at - 4} left in the header"
                )
            name, sep, value = raw[at + 4 : at + 4 + size].partition(b"=")
            if not sep:
                raise self.fail(f"the header of {what} at byte {pos} has a field without '='")
            fields[name.decode("latin-1")] = value
            at += 4 + size
        return fields, pos + 4 + length

    def number(self, fields: dict[str, bytes], name: str, width: int, what: str) -> int:
        value = fields.get(name)
        if value is None or len(value) != width:
            shown = "none" if value is None else f"{len(value)} bytes"
            raise self.fail(f"the {name} field of {what} is not {width} bytes ({shown})")
        return int.from_bytes(value, "little")

    def op(self, fields: dict[str, bytes], want: int, pos: int, what: str) -> None:
        value = fields.get("op", b"")
        if value != bytes([want]):
            raise self.fail(
                f"the record at byte {pos} should be {what} (op {want:#04x}) but its op is "
                f"{quote(value)}"
            )

    def record(self, pos: int, want: int, what: str) -> tuple[dict[str, bytes], int, int]:
        """Header fields, data position and data length of the record ``what`` at ``pos``."""
        fields, end = self.header(pos, what)
        self.op(fields, want, pos, what)
        data_len = self.uint32(end, f"the data of {what}")
        self.read(end + 4, data_len, f"the data of {what}")  # checks it fits; reads nothing big
        return fields, end + 4, data_len


def check_bag1(path: Path) -> None:
    """Check that every record a reader of ``path`` will look for lies inside the file.

    Parameters
    ----------
    path : Path
        A ROS 1 bag.

    Raises
    ------
    DamagedLogError
        If the file is shorter than the magic, or a length or position it
        declares points past its end or at the wrong kind of record. The
        message says which record, what the file says and the file's size.
    """
    with bounded(path, _Bag) as bag:
        _check_magic(bag.name, bag.handle.read(len(MAGIC)), bag.size)
        _walk(bag)


def _check_magic(name: str, head: bytes, size: int) -> None:
    if head == MAGIC:
        return
    if MAGIC.startswith(head):
        raise DamagedLogError(
            f"cannot read {name}: it is {size} bytes, the start of the ROS 1 bag magic "
            f"{quote(MAGIC.decode('latin-1'))} and nothing else: the bag is truncated"
        )
    line = head.split(b"\n", 1)[0]
    if line.startswith(b"#ROSBAG V"):
        raise DamagedLogError(
            f"cannot read {name}: it is a ROS 1 bag of format {quote(line[9:].decode('latin-1'))}; vibtool (through "
            f"rosbags) reads format 2.0 only (`rosbag fix` converts older bags)"
        )
    raise DamagedLogError(
        f"cannot read {name}: it does not start with the ROS 1 bag magic {quote(MAGIC.decode('latin-1'))} "
        f"but with {quote(head.decode('latin-1'))}: it is damaged or not a ROS 1 bag"
    )


def _walk(bag: _Bag) -> None:
    # the reads of rosbags.rosbag1.Reader.open, in its order, with its positions
    pos = len(MAGIC)
    fields, _ = bag.header(pos, "the bag header record")
    what = "the bag header"
    bag.op(fields, _OP_BAG_HEADER, pos, what)
    index_pos = bag.number(fields, "index_pos", 8, what)
    conn_count = bag.number(fields, "conn_count", 4, what)
    chunk_count = bag.number(fields, "chunk_count", 4, what)
    if index_pos == 0 or chunk_count == 0:
        return  # not indexed (rosbags says so), or no messages: nothing more is read
    if index_pos >= bag.size:
        raise bag.fail(
            f"the bag header says the index starts at byte {index_pos}, past the end of the "
            f"file ({bag.size} bytes)"
        )
    pos = index_pos
    for i in range(conn_count):
        what = f"connection record {i + 1} of {conn_count} in the index"
        _, data, data_len = bag.record(pos, _OP_CONNECTION, what)
        pos = data + data_len
    chunks = []
    for i in range(chunk_count):
        what = f"chunk-info record {i + 1} of {chunk_count} in the index"
        fields, end = bag.header(pos, what)
        bag.op(fields, _OP_CHUNK_INFO, pos, what)
        count = bag.number(fields, "count", 4, what)
        # rosbags skips the data length and reads (connection, count) pairs
        pairs = bag.read(end + 4, count * _CHUNK_INFO_ENTRY, f"the counts of {what}")
        connections = len(set(pairs[k : k + 4] for k in range(0, len(pairs), 8)))
        chunks.append((bag.number(fields, "chunk_pos", 8, what), connections, i))
        pos = end + 4 + len(pairs)
    for chunk_pos, connections, i in chunks:
        _check_chunk(bag, chunk_pos, connections, f"chunk {i + 1} of {chunk_count}")


#: rosbags reads index records with the layout of the first: a 47-byte header.
_INDEX_HEADER = 47


def _check_chunk(bag: _Bag, pos: int, connections: int, what: str) -> None:
    if pos >= bag.size:
        raise bag.fail(f"the index says {what} is at byte {pos}, past the end of the file")
    _, data, data_len = bag.record(pos, _OP_CHUNK, what)
    pos = data + data_len
    for j in range(connections):
        index = f"index record {j + 1} of {connections} after {what}"
        length = bag.uint32(pos, index)
        if length != _INDEX_HEADER:
            raise bag.fail(
                f"the header of {index} at byte {pos} is {length} bytes, not {_INDEX_HEADER}"
            )
        fields, data, data_len = bag.record(pos, 0x04, index)
        entries = bag.number(fields, "count", 4, index)
        if entries * _INDEX_ENTRY != data_len:
            raise bag.fail(
                f"{index} at byte {pos} says it lists {entries} messages "
                f"({entries * _INDEX_ENTRY} bytes) but holds {data_len} bytes"
            )
        pos = data + data_len
