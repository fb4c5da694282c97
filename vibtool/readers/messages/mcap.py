"""MCAP files: ROS 2 CDR, ROS 1, JSON and protobuf message encodings."""

from __future__ import annotations

import json
from array import array
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import DataError, InputError, quote
from ...outputs.progress import Progress
from ...series.request import SignalRequest
from ..contents import FieldInfo, LogInventory, Timing, TopicInfo
from . import MCAP
from .files import log_file
from .reader import (
    MAX_NAME_CHARS,
    DamagedLogError,
    MessageReader,
    Samples,
    TopicSamples,
    described,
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
    size = handle.size
    handle.seek(max(size - len(MAGIC), 0))
    # mcap checks the magic at the start, but would read a cut-off end as records
    if handle.read(min(size, len(MAGIC))) != MAGIC:
        raise DamagedLogError(
            f"cannot read {path}: it does not end with the MCAP magic, so it is truncated "
            f"(a recording cut off, or still being written; `mcap recover` rescues the "
            f"complete chunks) or damaged"
        )
    handle.seek(0)
    # no record may claim more bytes than the file holds (mcap's default limit is 4 GiB)
    return SeekingReader(
        handle,  # type: ignore[arg-type]  # it reads, seeks and tells as IO[bytes] does
        validate_crcs=True,
        decoder_factories=decoders or (),
        record_size_limit=size,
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

    #: :meth:`collect_many` reads every topic in one pass over the file.
    one_pass = True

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
        """Several ``(topic, field text)`` in one pass over the file, each message decoded once."""
        out: dict[int, Any] = {}
        wants: dict[str, dict[int, str]] = {}
        for k, (topic, text) in enumerate(fields):
            encoding = self.info.encodings[topic]
            if encoding not in ENCODINGS:
                out[k] = InputError(
                    f"{self.source}: topic {topic} uses the message encoding {encoding!r}, which "
                    f"vibtool cannot decode; it reads {', '.join(ENCODINGS)}"
                )
                continue
            wants.setdefault(topic, {})[k] = text
        stamps = request.time_source != "log"
        got = _collect(self.path, wants, self.info, stamps) if wants else {}
        if len(wants) > 1 and any(isinstance(v, DamagedLogError) for v in got.values()):
            for topic, want in wants.items():  # a damaged message spoils only its topic's fields
                got.update(_collect(self.path, {topic: want}, self.info, stamps))
        out.update(got)
        return [out[k] for k in range(len(fields))]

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


@dataclass
class _Topic:
    """A topic being read: its fields (by their place in the request), and their samples."""

    name: str
    msgtype: str
    texts: dict[int, str]
    stamps: bool
    done: int = 0
    paths: dict[int, FieldPath] = field(default_factory=dict)
    samples: dict[int, Samples] = field(default_factory=dict)
    errors: dict[int, Exception] = field(default_factory=dict)

    def live(self) -> list[int]:
        return [k for k in self.texts if k not in self.errors]

    def add(self, log_ns: int, message: Any, source: str) -> None:
        """Keep the fields of the next message (errors go to the fields they concern)."""
        self.done += 1
        if self.done == 1:
            for k, text in self.texts.items():
                try:
                    self.paths[k] = _first_path(message, text, self.name, self.msgtype)
                except InputError as exc:
                    self.errors[k] = exc
            self.stamps = self.stamps and _stamp(message, 1, source) is not None
        stamp = (_stamp(message, self.done, source) or 0) if self.stamps else 0
        for k in self.live():
            try:
                value = float(field_value(message, self.paths[k]))
            except (LookupError, TypeError, ValueError) as exc:
                why = exc if isinstance(exc, LookupError) else "it is not a number"
                shown = format_field_path(self.paths[k])
                self.errors[k] = InputError(
                    f"{source}: message {self.done} has no usable {shown}: {why}"
                )
                continue
            self.samples.setdefault(k, Samples()).add(log_ns, value, stamp)


def _collect(
    path: Path, wants: dict[str, dict[int, str]], info: McapInfo, stamps: bool
) -> dict[int, Any]:
    """The fields of each topic of ``wants``, read in one pass (or the error of each)."""
    source = str(path)
    reading = {t: _Topic(t, info.topics[t], texts, stamps) for t, texts in wants.items()}
    totals = {t: info.counts.get(t, 0) if info.counts is not None else None for t in wants}
    known = [n for n in totals.values() if n is not None]
    try:
        with Progress(f"reading {', '.join(reading)}", sum(known) if known else None) as bar:
            reader = mcap_reader(path, decoder_factories())
            decoded = reader.iter_decoded_messages(topics=list(reading))
            for _schema, channel, message, value in guarded(decoded, source):
                state = reading[channel.topic]
                if state.live():
                    try:
                        state.add(message.log_time, value, source)
                    except (InputError, DataError) as exc:  # the header.stamp's: every field's
                        state.errors.update({k: exc for k in state.live()})
                    if not any(s.live() for s in reading.values()):
                        break
                bar.update()
    except (InputError, DataError) as exc:
        for state in reading.values():
            state.errors.update({k: exc for k in state.live()})
    return {
        k: state.errors.get(k)
        or TopicSamples(
            state.samples.get(k, Samples()).arrays(), state.msgtype, state.stamps, totals[t]
        )
        for t, state in reading.items()
        for k in state.texts
    }


def _stamp(message: Any, number: int, source: str) -> int | None:
    """``header.stamp`` in ns of a decoded message, checked to be a time (JSON holds anything)."""
    try:
        stamp = header_stamp_ns(message)
    except (TypeError, ValueError, OverflowError) as exc:
        raise DamagedLogError(
            f"{source}: message {number} has a header.stamp that is not a time ({exc})"
        ) from exc
    if stamp is not None and not -(2**63) <= stamp < 2**63:
        raise DamagedLogError(
            f"{source}: message {number} has the header.stamp {stamp} ns, beyond any time"
        )
    return stamp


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
