"""MCAP files: ROS 2 CDR, ROS 1, JSON and protobuf message encodings."""

from __future__ import annotations

import itertools
import json
from array import array
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import InputError, quote
from ...outputs.progress import Progress
from ...series.request import SignalRequest
from ..contents import FieldInfo, LogInventory, Timing, TopicInfo
from . import MCAP
from .files import log_file
from .reader import (
    MAX_NAME_CHARS,
    DamagedLogError,
    MessageReader,
    TopicSamples,
    described,
    gather,
    guarded,
    header_stamp_ns,
    is_damage,
    mapped,
    single_numeric_field,
)
from .rosbag import RosbagsLog
from .rosmsg import FieldPath, cut_list, field_value, format_field_path, parse_field_path

__all__ = ["MAGIC", "McapReader"]

#: The first (and last) bytes of every MCAP file.
MAGIC = MCAP.magic
#: Message encodings vibtool decodes.
ENCODINGS = ("cdr", "ros1", "json", "protobuf")


@dataclass(frozen=True)
class McapInfo:
    """What an MCAP file's summary says (``indexed``: it has one)."""

    topics: dict[str, str]
    encodings: dict[str, str]
    counts: dict[str, int] | None
    indexed: bool = True


def mcap_info(path: Path) -> McapInfo:
    """Read the summary of the MCAP file ``path`` (its messages if it has none)."""
    source = str(path)
    with mapped(source):  # a count of a channel the summary lacks, too (a KeyError)
        summary = mcap_reader(path).get_summary()
        counted: list[tuple[int, int]] = []  # messages by channel id
        if summary is not None and summary.channels:
            channels = {
                c.id: (summary.schemas.get(c.schema_id), c) for c in summary.channels.values()
            }
            stats = summary.statistics
            counted = list(stats.channel_message_counts.items()) if stats is not None else []
            indexed, known = True, stats is not None
        else:  # written without a summary (or without channels in it): one pass finds them
            channels = {}
            for schema, channel, _ in mcap_reader(path).iter_messages(log_time_order=False):
                channels.setdefault(channel.id, (schema, channel))
                counted.append((channel.id, 1))
            indexed, known = False, True
        counts = {c.topic: 0 for _, c in channels.values()}
        for cid, n in counted:
            counts[channels[cid][1].topic] += n
    topics = {c.topic: (s and s.name) or c.message_encoding for s, c in channels.values()}
    encodings = {c.topic: c.message_encoding for _, c in channels.values()}
    for topic, schema in topics.items():
        for label, name in (("topic", topic), ("schema", schema)):
            if len(name) > MAX_NAME_CHARS:  # a damaged file's can be any bytes
                raise DamagedLogError(
                    f"cannot read {source}: a {label} name is {quote(name)}, longer than any "
                    f"ROS name ({MAX_NAME_CHARS} characters); the file is damaged"
                )
    return McapInfo(topics, encodings, counts if known else None, indexed)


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


class _JsonDecoderFactory:
    def decoder_for(self, message_encoding: str, schema: Any) -> Any:
        return json.loads if message_encoding == "json" else None


def decoder_factories() -> list[Any]:
    """mcap decoder factories for every encoding in :data:`ENCODINGS`."""
    from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoders
    from mcap_ros1.decoder import DecoderFactory as Ros1Decoders
    from mcap_ros2.decoder import DecoderFactory as Ros2Decoders

    return [Ros2Decoders(), Ros1Decoders(), ProtobufDecoders(), _JsonDecoderFactory()]


class DecodedMcapLog:
    """An MCAP file read message by message with ``mcap``'s decoders."""

    def __init__(self, path: Path, info: McapInfo) -> None:
        self.path, self.info, self.source = path, info, str(path)
        self.topics = info.topics

    @contextmanager
    def open(self, ros_distro: str | None) -> Iterator[DecodedMcapLog]:
        """Nothing to open: the summary is read; the messages are read per topic."""
        yield self

    def collect_many(
        self, fields: Sequence[tuple[str, str]], request: SignalRequest
    ) -> list[TopicSamples | Exception]:
        """Fields of one topic (``(topic, field text)``), in one pass over its messages."""
        topic, source = fields[0][0], self.source
        msgtype, encoding = self.topics[topic], self.info.encodings[topic]
        if encoding not in ENCODINGS:
            raise InputError(
                f"{source}: topic {topic} uses the message encoding {encoding!r}, which "
                f"vibtool cannot decode; it reads {', '.join(ENCODINGS)}"
            )
        declared = self.info.counts.get(topic, 0) if self.info.counts is not None else None
        reader = mcap_reader(self.path, decoder_factories())
        decoded = guarded(reader.iter_decoded_messages(topics=[topic]), source)
        messages = ((message.log_time, value) for _s, _c, message, value in decoded)
        first = next(messages, None)
        out: dict[int, Any] = {}
        paths = {}
        for k, (_topic, text) in enumerate(fields):
            try:
                paths[k] = _first_path(first[1], text, topic, msgtype) if first else ()
            except InputError as exc:
                out[k] = exc
        stamps = request.time_source != "log"
        stamps = stamps and (first is None or header_stamp_ns(first[1], 1, source) is not None)
        if first is not None and paths:
            progress = Progress(f"reading {topic}", declared)
            out |= gather(itertools.chain([first], messages), paths, stamps, source, progress)
        empty = np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0)
        return [
            got
            if isinstance(got := out.get(k, empty), Exception)
            else TopicSamples(got, msgtype, stamps, declared)
            for k in range(len(fields))
        ]

    def inventory(self, fmt: str, ros_distro: str | None, *, timing: bool = True) -> LogInventory:
        """Every topic with its timing (``timing``), and the numeric fields of its first message."""
        info, path = self.info, self.path
        times = {name: array("q") for name in info.topics}
        firsts: dict[str, Any] = {}
        # a damaged chunk is an error, never a silent partial count
        for schema, channel, message in guarded(mcap_reader(path).iter_messages(), str(path)):
            if timing:
                times[channel.topic].append(message.log_time)
            if channel.topic not in firsts:
                firsts[channel.topic] = _decode_first(schema, channel, message.data)
                if not timing and len(firsts) == len(info.topics):
                    break
        topics = []
        for name, msgtype in sorted(info.topics.items()):
            told = Timing.of_ns(np.frombuffer(times[name], dtype=np.int64))
            declared = info.counts.get(name) if info.counts is not None else None
            topics.append(
                TopicInfo(name, msgtype, told, _decoded_fields(firsts.get(name)), declared)
            )
        notes = (
            []
            if info.counts is not None
            else [f"{path} has no Statistics record; counts are of the messages read"]
        )
        return LogInventory(str(path), fmt, tuple(topics), notes=tuple(notes))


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


def decoded_leaves(obj: Any, prefix: str = "") -> Iterator[tuple[str, int | None]]:
    """Every numeric field of a decoded message: its path, and its length if an array."""
    for name, value in _children(obj) or ():
        path = f"{prefix}{name}"
        if _is_number(value):
            yield path, None
        elif hasattr(value, "__len__") and not isinstance(value, str | bytes | dict):
            if len(value) and all(_is_number(v) for v in value):
                yield path, len(value)
        else:
            yield from decoded_leaves(value, f"{path}.")


def _first_path(message: Any, text: str, topic: str, msgtype: str) -> FieldPath:
    """Parse ``text`` and check it on the first message; errors list its numeric fields."""
    leaves = list(decoded_leaves(message))
    if text == "":
        text = single_numeric_field([p for p, n in leaves if n is None], topic, msgtype)
    path = parse_field_path(text)
    try:
        value = field_value(message, path)
    except LookupError:
        value = None
    if not _is_number(value):
        shown = cut_list([p if n is None else f"{p}[{n}]" for p, n in leaves]) or "(none)"
        raise InputError(
            f"topic {topic} ({msgtype}) has no numeric field {format_field_path(path)!r} in "
            f"its first message; its numeric fields are: {shown}"
        )
    return path


def _decode_first(schema: Any, channel: Any, data: bytes) -> Any:
    # listed without fields when the schema or the message does not decode; reading
    # the topic then says what is wrong
    for factory in decoder_factories():
        try:
            decode = factory.decoder_for(channel.message_encoding, schema)
            if decode is not None:
                return decode(data)
        except Exception as exc:
            if not is_damage(exc):
                raise
            return None
    return None


def _decoded_fields(message: Any) -> tuple[FieldInfo, ...]:
    out = []
    for path, length in decoded_leaves(message) if message is not None else ():
        value = field_value(message, parse_field_path(path))
        sample = value[0] if length is not None else value
        kind = (
            "bool"
            if isinstance(sample, bool | np.bool_)
            else ("int" if isinstance(sample, int | np.integer) else "float")
        )
        out.append(described(message, path, kind, length))
    return tuple(out)


class McapReader(MessageReader, declared=MCAP):
    """MCAP files (``.mcap``), any of the encodings vibtool decodes."""

    def log(self, path: Path) -> Any:
        """Through rosbags when every channel is ROS 2 CDR (and the name ends ``.mcap``), else decoded by ``mcap``."""
        info = mcap_info(path)
        # rosbags needs the summary, and picks its MCAP reader by the suffix
        cdr = info.indexed and set(info.encodings.values()) == {"cdr"}
        if cdr and path.suffix.lower() == ".mcap":
            return RosbagsLog(path)
        return DecodedMcapLog(path, info)
