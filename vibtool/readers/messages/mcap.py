"""MCAP files: ROS 2 CDR, ROS 1, JSON and protobuf message encodings."""

from __future__ import annotations

import dataclasses
import json
from array import array
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import DataError, InputError, quote
from ...outputs.progress import Progress
from ...series.request import SignalRequest
from ..contents import FieldInfo, LogInventory, Timing, TopicInfo, element_names
from .files import log_file
from .reader import (
    MAX_NAME_CHARS,
    DamagedLogError,
    MessageLog,
    MessageReader,
    Samples,
    TopicSamples,
    damaged,
    guarded,
    header_stamp_ns,
    mcap_errors,
    single_numeric_field,
)
from .rosbag import RosbagsLog
from .rosmsg import FieldPath, cut_list, format_field_path, parse_field_path

__all__ = ["MAGIC", "McapReader"]


#: The first (and last) bytes of every MCAP file.
MAGIC = b"\x89MCAP0\r\n"

#: Message encodings vibtool decodes.
ENCODINGS = ("cdr", "ros1", "json", "protobuf")


@dataclass(frozen=True)
class McapInfo:
    """What an MCAP file's summary says."""

    topics: dict[str, str]
    encodings: dict[str, str]
    counts: dict[str, int] | None
    indexed: bool = True

    @property
    def all_cdr(self) -> bool:
        """True if every channel holds ROS 2 CDR messages in an indexed file, so rosbags
        (which needs the summary) can read it."""
        return self.indexed and bool(self.encodings) and set(self.encodings.values()) == {"cdr"}


def mcap_info(path: Path) -> McapInfo:
    """Read the summary of the MCAP file ``path``."""
    source = str(path)
    try:
        summary = mcap_reader(path).get_summary()
        if summary is None or not summary.channels:
            # Written without a summary (or without channels in it): one pass finds them.
            return _scan(mcap_reader(path), source)
    except mcap_errors() as exc:  # mcap's own errors, and struct/EOF errors on damaged files
        raise damaged(source, exc) from exc
    topics, encodings = {}, {}
    for channel in summary.channels.values():
        schema = summary.schemas.get(channel.schema_id)
        named = schema.name if schema is not None else ""
        topics[channel.topic] = named or channel.message_encoding
        encodings[channel.topic] = channel.message_encoding
    counts = None
    if summary.statistics is not None:
        counts = {t: 0 for t in topics}
        for cid, n in summary.statistics.channel_message_counts.items():
            if cid not in summary.channels:
                raise DamagedLogError(
                    f"cannot read {source}: its statistics count {n} messages on channel "
                    f"{cid}, which its summary does not define; the file is damaged"
                )
            counts[summary.channels[cid].topic] += n
    return _checked(McapInfo(topics, encodings, counts), source)


def mcap_reader(path: Path, decoders: list[Any] | None = None) -> Any:
    """``mcap``'s reader of ``path`` (the run's open file), its checks on."""
    from mcap.reader import SeekingReader

    handle = log_file(path)
    head, size = handle.head(len(MAGIC)), handle.size
    handle.seek(max(size - len(MAGIC), 0))
    if head != MAGIC or handle.read(min(size, len(MAGIC))) != MAGIC:
        shown = quote(head.decode("latin-1"))
        raise DamagedLogError(
            f"cannot read {path}: it starts with {shown}, not the MCAP magic: it is damaged "
            f"or not MCAP"
            if head != MAGIC
            else f"cannot read {path}: it does not end with the MCAP magic, so it is truncated "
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


def _checked(info: McapInfo, source: str) -> McapInfo:
    """``info``, after checking its names are names (a damaged file's can be any bytes)."""
    for topic, schema in info.topics.items():
        for label, name in (("topic", topic), ("schema", schema)):
            if len(name) > MAX_NAME_CHARS:
                raise DamagedLogError(
                    f"cannot read {source}: a {label} name is {quote(name)}, longer than any "
                    f"ROS name ({MAX_NAME_CHARS} characters); the file is damaged"
                )
    return info


def _scan(reader: Any, source: str) -> McapInfo:
    """Channels and counts of an MCAP without a usable summary, from its messages."""
    topics: dict[str, str] = {}
    encodings: dict[str, str] = {}
    counts: dict[str, int] = {}
    for schema, channel, _message in guarded_messages(reader, source, log_time_order=False):
        if channel.topic not in topics:
            named = schema is not None and schema.name
            topics[channel.topic] = schema.name if named else channel.message_encoding
            encodings[channel.topic] = channel.message_encoding
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
    return _checked(McapInfo(topics, encodings, counts, indexed=False), source)


def guarded_messages(reader: Any, source: str, **options: Any) -> Iterator[tuple[Any, Any, Any]]:
    """``reader.iter_messages(**options)``, its decoder errors made a :class:`DamagedLogError`."""
    return guarded(reader.iter_messages(**options), source, mcap_errors())


class _JsonDecoderFactory:
    """mcap decoder factory for the ``json`` message encoding."""

    def decoder_for(self, message_encoding: str, schema: Any) -> Any:
        if message_encoding != "json":
            return None
        return lambda data: json.loads(data)


def decoder_factories() -> list[Any]:
    """mcap decoder factories for every encoding in :data:`ENCODINGS`."""
    from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoders
    from mcap_ros1.decoder import DecoderFactory as Ros1Decoders
    from mcap_ros2.decoder import DecoderFactory as Ros2Decoders

    return [Ros2Decoders(), Ros1Decoders(), ProtobufDecoders(), _JsonDecoderFactory()]


def open_decoded(
    path: Path, source: str, topics: list[str] | None = None
) -> Iterator[tuple[str, int, Any]]:
    """Decode the messages of an MCAP file."""
    reader = mcap_reader(path, decoder_factories())
    decoded = reader.iter_decoded_messages(topics=topics)
    for _schema, channel, message, value in guarded(decoded, source, mcap_errors()):
        yield channel.topic, message.log_time, value


class DecodedMcapLog:
    """An MCAP file read message by message with ``mcap``'s decoders."""

    #: :meth:`collect_many` reads every topic in one pass over the file (see
    #: :class:`~vibtool.readers.messages.reader.MessageReader`, which then asks once).
    one_pass = True

    def __init__(self, path: Path, info: McapInfo) -> None:
        self.path, self.info, self.source = path, info, str(path)

    @property
    def topics(self) -> dict[str, str]:
        """Topic name to schema name (or encoding)."""
        return self.info.topics

    @contextmanager
    def open(self, ros_distro: str | None) -> Iterator[DecodedMcapLog]:
        """Nothing to open: the summary is read; the messages are read per topic."""
        yield self

    def collect_many(
        self, fields: Sequence[tuple[str, str]], request: SignalRequest
    ) -> list[TopicSamples | Exception]:
        """Several ``(topic, field text)`` in one pass over the file, each message decoded once."""
        out: list[TopicSamples | Exception | None] = [None] * len(fields)
        wants: dict[str, list[_Want]] = {}
        for k, (topic, text) in enumerate(fields):
            encoding = self.info.encodings[topic]
            if encoding not in ENCODINGS:
                out[k] = InputError(
                    f"{self.source}: topic {topic} uses the message encoding {encoding!r}, which "
                    f"vibtool cannot decode; it reads {', '.join(ENCODINGS)}"
                )
                continue
            wants.setdefault(topic, []).append(_Want(k, text))
        counts = self.info.counts
        totals = {t: counts.get(t, 0) if counts is not None else None for t in wants}
        types = self.info.topics
        got = _collect(self.path, wants, types, request, totals)
        if len(wants) > 1 and any(isinstance(v, DamagedLogError) for v in got.values()):
            got = {}
            for topic, want in wants.items():
                got.update(_collect(self.path, {topic: want}, types, request, totals))
        for topic, want in wants.items():
            for w in want:
                value = got[w.k]
                out[w.k] = (
                    value
                    if isinstance(value, Exception)
                    else TopicSamples(value[0], types[topic], value[1], totals[topic])
                )
        return [item for item in out if item is not None]

    def inventory(self, fmt: str, ros_distro: str | None, *, timing: bool = True) -> LogInventory:
        """Every topic with its timing, and the numeric fields of its first message."""
        info, path = self.info, self.path
        times, firsts = _mcap_pass(path, list(info.topics), timing=timing)
        topics = []
        for name, msgtype in sorted(info.topics.items()):
            told = Timing.of_ns(np.frombuffer(times[name], dtype=np.int64))
            declared = info.counts.get(name) if info.counts is not None else None
            fields = _decoded_fields(firsts.get(name))
            topics.append(TopicInfo(name, msgtype, told, fields, declared))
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


def _is_sequence(value: Any) -> bool:
    if isinstance(value, str | bytes | dict):
        return False
    return hasattr(value, "__len__") and hasattr(value, "__getitem__")


def decoded_leaves(obj: Any, prefix: str = "") -> Iterator[tuple[str, int | None]]:
    """Every numeric field of a decoded message."""
    children = _children(obj)
    if children is None:
        return
    for name, value in children:
        path = f"{prefix}{name}"
        if _is_number(value):
            yield path, None
        elif _is_sequence(value):
            if len(value) and all(_is_number(v) for v in value):
                yield path, len(value)
        else:
            yield from decoded_leaves(value, f"{path}.")


def _show(leaves: list[tuple[str, int | None]]) -> str:
    return cut_list([p if n is None else f"{p}[{n}]" for p, n in leaves]) or "(none)"


def _get(obj: Any, name: str) -> Any:
    if isinstance(obj, dict):
        return obj[name]
    return getattr(obj, name)


def decoded_value(message: Any, path: FieldPath) -> Any:
    """The value at ``path`` in a decoded message (attributes, dict keys or protobuf fields)."""
    value, holder = message, message
    for part in path:
        if isinstance(part, str):
            holder, value = value, _get(value, part)
        elif isinstance(part, int):
            value = value[part]
        else:
            names = list(_get(holder, "name"))
            if part.name not in names:
                raise LookupError(f"{part.name!r} is not in the name array {names}")
            value = value[names.index(part.name)]
    return value


def _first_path(message: Any, text: str, topic: str, msgtype: str) -> FieldPath:
    """Parse ``text`` and check it on the first message; errors list its numeric fields."""
    leaves = list(decoded_leaves(message))
    if text == "":
        scalars = [p for p, n in leaves if n is None and not p.startswith("header.")]
        text = single_numeric_field(scalars, topic, msgtype)
    path = parse_field_path(text)
    try:
        value = decoded_value(message, path)
    except (LookupError, AttributeError, TypeError):
        value = None
    if not _is_number(value):
        raise InputError(
            f"topic {topic} ({msgtype}) has no numeric field {format_field_path(path)!r} in "
            f"its first message; its numeric fields are: {_show(leaves)}"
        )
    return path


@dataclass
class _Want:
    """One field to collect from a topic: its place among the fields asked for, and its state."""

    k: int
    text: str
    field: FieldPath | None = None
    samples: Samples = dataclasses.field(default_factory=Samples)
    error: Exception | None = None


@dataclass
class _Topic:
    """A topic being read: its fields, the messages read, and whether they have stamps."""

    name: str
    msgtype: str
    wants: list[_Want]
    stamps: bool
    done: int = 0

    def live(self) -> list[_Want]:
        """The fields still read (no error yet)."""
        return [w for w in self.wants if w.error is None]

    def fail(self, exc: Exception) -> None:
        """Give ``exc`` to every field still read."""
        for want in self.live():
            want.error = exc

    def add(self, log_ns: int, message: Any, source: str) -> None:
        """Keep the fields of the next message (errors go to the fields they concern)."""
        self.done += 1
        done = self.done
        try:
            if done == 1:
                for want in self.live():
                    try:
                        want.field = _first_path(message, want.text, self.name, self.msgtype)
                    except InputError as exc:
                        want.error = exc
                if not self.live():
                    return
                self.stamps = self.stamps and _stamp(message, done, source) is not None
            stamp = (_stamp(message, done, source) or 0) if self.stamps else 0
        except (InputError, DataError) as exc:
            self.fail(exc)
            return
        for want in self.live():
            assert want.field is not None
            try:
                want.samples.add(log_ns, _value(message, want.field, done, source), stamp)
            except InputError as exc:
                want.error = exc


def _collect(
    path: Path,
    wants: dict[str, list[_Want]],
    msgtypes: dict[str, str],
    request: SignalRequest,
    totals: dict[str, int | None],
) -> dict[int, tuple[Samples, bool] | Exception]:
    """Read the fields of each topic of ``wants`` in one pass: samples and stamps, or the error."""
    source = str(path)
    reading = {
        topic: _Topic(
            topic, msgtypes[topic], [_Want(w.k, w.text) for w in want], request.time_source != "log"
        )
        for topic, want in wants.items()
    }
    known = [t for t in totals.values() if t is not None]
    total = sum(known) if len(known) == len(totals) else None
    try:
        with Progress(f"reading {', '.join(reading)}", total) as bar:
            for topic, log_ns, message in open_decoded(path, source, list(reading)):
                state = reading[topic]
                if state.live():
                    state.add(log_ns, message, source)
                    if not any(s.live() for s in reading.values()):
                        break
                bar.update()
    except (InputError, DataError) as exc:
        for state in reading.values():
            state.fail(exc)
    out: dict[int, tuple[Samples, bool] | Exception] = {}
    for state in reading.values():
        for want in state.wants:
            out[want.k] = want.error if want.error is not None else (want.samples, state.stamps)
    return out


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


def _value(message: Any, path: FieldPath, number: int, source: str) -> float:
    try:
        return float(decoded_value(message, path))
    except (LookupError, AttributeError, TypeError, ValueError) as exc:
        shown = format_field_path(path)
        why = str(exc) if isinstance(exc, LookupError) else "it is missing or not a number"
        raise InputError(f"{source}: message {number} has no usable {shown}: {why}") from exc


def _mcap_pass(
    path: Path, topics: list[str], *, timing: bool = True
) -> tuple[dict[str, array], dict[str, Any]]:
    """Log times of every message (``timing``); the first message of each topic decoded."""
    times = {name: array("q") for name in topics}
    firsts: dict[str, Any] = {}
    # a damaged chunk is an error, never a silent partial count
    for schema, channel, message in guarded_messages(mcap_reader(path), str(path)):
        if timing:
            times[channel.topic].append(message.log_time)
        if channel.topic not in firsts:
            firsts[channel.topic] = _decode_first(schema, channel, message.data)
            if not timing and len(firsts) == len(topics):
                break
    return times, firsts


def _decode_first(schema: Any, channel: Any, data: bytes) -> Any:
    # listed without fields when the schema or the message does not decode; reading
    # the topic then says what is wrong
    for factory in decoder_factories():
        try:
            decode = factory.decoder_for(channel.message_encoding, schema)
            if decode is not None:
                return decode(data)
        except mcap_errors():
            return None
    return None


def _decoded_fields(message: Any) -> tuple[FieldInfo, ...]:
    if message is None:
        return ()
    out = []
    for path, length in decoded_leaves(message):
        value = decoded_value(message, parse_field_path(path))
        sample = value[0] if length is not None else value
        kind = (
            "bool"
            if isinstance(sample, bool | np.bool_)
            else ("int" if isinstance(sample, int | np.integer) else "float")
        )
        out.append(FieldInfo(path, kind, length, _element_names(message, path, length)))
    return tuple(out)


def _element_names(message: Any, path: str, length: int | None) -> tuple[str, ...] | None:
    """The names of an array's elements: the ``name`` array beside it, as reading resolves them."""
    if length is None:
        return None
    try:
        holder = decoded_value(message, parse_field_path(path)[:-1])
        return element_names(_get(holder, "name"), length)
    except (LookupError, AttributeError, TypeError, InputError):
        return None


class McapReader(MessageReader):
    """MCAP files (``.mcap``), any of the encodings vibtool decodes."""

    name = "mcap"
    kind = "MCAP file"
    magic = MAGIC
    suffixes = (".mcap",)
    stdin_refusal = "MCAP cannot be read from standard input; pass the file name"

    def sniff(self, head: bytes) -> bool:
        """MCAP files start with the MCAP magic bytes."""
        return head.startswith(MAGIC)

    def log(self, path: Path) -> MessageLog:
        """Through rosbags when every channel is ROS 2 CDR (and the name ends ``.mcap``), else decoded by ``mcap``."""
        info = mcap_info(path)
        # rosbags picks its MCAP reader by the suffix; under another name, mcap decodes CDR too
        if info.all_cdr and path.suffix.lower() == ".mcap":
            return RosbagsLog(path)
        return DecodedMcapLog(path, info)
