"""MCAP files: ROS 2 CDR, ROS 1, JSON and protobuf message encodings."""

from __future__ import annotations

import itertools
import json
from collections import Counter
from collections.abc import Iterator
from contextlib import AbstractContextManager, nullcontext
from functools import partial
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from ...errors import InputError, quote
from ...series.request import SignalRequest
from ..contents import FieldInfo
from . import MCAP
from .files import log_file
from .reader import (
    MAX_NAME_CHARS,
    DamagedLogError,
    MessageLog,
    MessageReader,
    described,
    guarded,
    header_stamp_ns,
    is_damage,
    mapped,
    single_numeric_field,
)
from .rosbag import RosbagsLog
from .rosmsg import FieldPath, cut_list, field_value, format_field_path, parse_field_path

#: The first (and last) bytes of every MCAP file.
MAGIC = MCAP.magic
#: Message encodings vibtool decodes.
ENCODINGS = ("cdr", "ros1", "json", "protobuf")


def mcap_reader(path: Path, decoders: list[Any] | None = None) -> Any:
    """``mcap``'s reader of ``path`` (the run's open file), its checks on."""
    from mcap.reader import SeekingReader

    handle = log_file(path)
    # no record may claim more bytes than the file holds (mcap's default limit is 4 GiB):
    # a cut-off end, read as records, claims more
    return SeekingReader(
        handle,
        validate_crcs=True,
        decoder_factories=decoders or (),
        record_size_limit=handle.size,
    )


def decoder_factories() -> list[Any]:
    """mcap decoder factories for every encoding in :data:`ENCODINGS`."""
    from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoders
    from mcap_ros1.decoder import DecoderFactory as Ros1Decoders
    from mcap_ros2.decoder import DecoderFactory as Ros2Decoders

    json_decoders = SimpleNamespace(
        decoder_for=lambda enc, _: json.loads if enc == "json" else None
    )
    return [Ros2Decoders(), Ros1Decoders(), ProtobufDecoders(), json_decoders]


class DecodedMcapLog(MessageLog):
    """An MCAP file read message by message with ``mcap``'s decoders; its topics, their
    encodings and counts (None: no statistics) from its summary (``indexed``: it has one)."""

    def __init__(self, path: Path) -> None:
        self.path, self.source = path, str(path)
        with mapped(self.source):  # a count of a channel the summary lacks, too (a KeyError)
            summary = mcap_reader(path).get_summary()
            self.indexed = summary is not None and bool(summary.channels)
            counted: Counter[int] = Counter()  # messages by channel id
            if summary is not None and self.indexed:
                channels = {
                    c.id: (summary.schemas.get(c.schema_id), c) for c in summary.channels.values()
                }
                stats = summary.statistics
                counted.update(stats.channel_message_counts if stats is not None else {})
            else:  # written without a summary (or without channels in it): one pass finds them
                channels = {}
                for schema, channel, _ in mcap_reader(path).iter_messages(log_time_order=False):
                    channels.setdefault(channel.id, (schema, channel))
                    counted[channel.id] += 1
            counts = {c.topic: 0 for _, c in channels.values()}
            for cid, n in counted.items():
                counts[channels[cid][1].topic] += n
            known = not self.indexed or summary.statistics is not None
            self.declared: dict[str, int | None] = dict(counts) if known else dict.fromkeys(counts)
        self.topics = {c.topic: (s and s.name) or c.message_encoding for s, c in channels.values()}
        self.encodings = {c.topic: c.message_encoding for _, c in channels.values()}
        for name in (*self.topics, *self.topics.values()):
            if len(name) > MAX_NAME_CHARS:  # a damaged file's can be any bytes
                raise DamagedLogError(
                    f"cannot read {path}: a topic or schema name is {quote(name)}, longer than "
                    f"any ROS name ({MAX_NAME_CHARS} characters); the file is damaged"
                )

    def open(self, ros_distro: str | None) -> AbstractContextManager[DecodedMcapLog]:
        """Nothing to open: the summary is read; the messages are read per topic."""
        return nullcontext(self)

    def decoding(self, topic: str, request: SignalRequest) -> Any:
        """Decoded by ``mcap``; a field text checked on the topic's first message."""
        msgtype, encoding, source = self.topics[topic], self.encodings[topic], self.source
        if encoding not in ENCODINGS:
            raise InputError(
                f"{source}: topic {topic} uses the message encoding {encoding!r}, which "
                f"vibtool cannot decode; it reads {', '.join(ENCODINGS)}"
            )
        reader = mcap_reader(self.path, decoder_factories())
        decoded = guarded(reader.iter_decoded_messages(topics=[topic]), source)
        messages = ((message.log_time, value) for _s, _c, message, value in decoded)
        first = next(messages, None)
        stamps = request.time_source != "log"
        stamps = stamps and (first is None or header_stamp_ns(first[1], 1, source) is not None)
        if first is None:  # no samples
            return (lambda text: ()), stamps, messages, None
        resolve = partial(_first_path, first[1], topic=topic, msgtype=msgtype)
        return resolve, stamps, itertools.chain([first], messages), None

    def raw(self, topic: str | None) -> Iterator[tuple[str, int, Any]]:
        """Each message of ``topic`` (None: all) with its schema and channel, undecoded."""
        messages = mcap_reader(self.path).iter_messages(topics=[topic] if topic else None)
        for schema, channel, message in guarded(messages, self.source):
            yield channel.topic, message.log_time, (schema, channel, message.data)

    def fields(self, topic: str, data: Any, ros_distro: str | None) -> tuple[FieldInfo, ...]:
        """The numeric fields of the topic's first message, decoded (none if it does not)."""
        return _decoded_fields(_decode_first(*data) if data is not None else None)


def _is_number(value: Any) -> bool:
    return isinstance(value, bool | int | float | np.number | np.bool_)


def _children(obj: Any) -> Iterator[tuple[str, Any]] | None:
    """The named fields of a decoded message, or None if it is not a message."""
    if isinstance(obj, dict):
        return iter(obj.items())
    descriptor = getattr(obj, "DESCRIPTOR", None)
    if descriptor is not None and hasattr(descriptor, "fields"):  # protobuf
        return ((f.name, getattr(obj, f.name)) for f in descriptor.fields)
    slots = getattr(type(obj), "__slots__", None)
    if slots:  # mcap-ros1 (genpy) and mcap-ros2 objects
        return ((name, getattr(obj, name)) for name in slots if not name.startswith("_"))
    return None


def decoded_leaves(obj: Any, prefix: str = "") -> Iterator[tuple[str, int | None, Any]]:
    """Every numeric field of a decoded message: its path, its length if an array, a value."""
    for name, value in _children(obj) or ():
        path = f"{prefix}{name}"
        if _is_number(value):
            yield path, None, value
        elif hasattr(value, "__len__") and not isinstance(value, str | bytes | dict):
            if len(value) and all(_is_number(v) for v in value):
                yield path, len(value), value[0]
        else:
            yield from decoded_leaves(value, f"{path}.")


def _first_path(message: Any, text: str, *, topic: str, msgtype: str) -> FieldPath:
    """Parse ``text`` and check it on the first message; errors list its numeric fields."""
    leaves = list(decoded_leaves(message))
    if text == "":
        text = single_numeric_field([p for p, n, _ in leaves if n is None], topic, msgtype)
    path = parse_field_path(text)
    try:
        value = field_value(message, path)
    except LookupError:
        value = None
    if not _is_number(value):
        shown = cut_list([p if n is None else f"{p}[{n}]" for p, n, _ in leaves]) or "(none)"
        raise InputError(
            f"topic {topic} ({msgtype}) has no numeric field {format_field_path(path)!r} in "
            f"its first message; its numeric fields are: {shown}"
        )
    return path


def _decode_first(schema: Any, channel: Any, data: bytes) -> Any:
    # listed without fields when the schema or the message does not decode; reading
    # the topic then says what is wrong
    try:
        decoders = (f.decoder_for(channel.message_encoding, schema) for f in decoder_factories())
        decode = next((d for d in decoders if d is not None), None)
        return None if decode is None else decode(data)
    except Exception as exc:
        if not is_damage(exc):
            raise
        return None


def _decoded_fields(message: Any) -> tuple[FieldInfo, ...]:
    out = []
    for path, length, sample in decoded_leaves(message) if message is not None else ():
        is_int = isinstance(sample, int | np.integer)
        kind = "bool" if isinstance(sample, bool | np.bool_) else "int" if is_int else "float"
        out.append(described(message, path, kind, length))
    return tuple(out)


class McapReader(MessageReader, declared=MCAP):
    """MCAP files (``.mcap``), any of the encodings vibtool decodes."""

    def log(self, path: Path) -> Any:
        """Through rosbags when every channel is ROS 2 CDR (and the name ends ``.mcap``), else decoded by ``mcap``."""
        log = DecodedMcapLog(path)
        # rosbags needs the summary, and picks its MCAP reader by the suffix
        cdr = log.indexed and set(log.encodings.values()) == {"cdr"}
        return RosbagsLog(path) if cdr and path.suffix.lower() == ".mcap" else log
