"""MCAP files: ROS 2 CDR, ROS 1, JSON and protobuf message encodings.

A file whose channels are all ``cdr`` (ROS 2; a bare rosbag2 ``.mcap`` is one)
is read like a ROS 2 bag, through rosbags and the fast CDR path. Other files
are decoded with ``mcap``'s own decoders (``mcap-ros1-support``,
``mcap-ros2-support``, ``mcap-protobuf-support``; JSON with :mod:`json`), and
fields are found in the decoded objects: attributes, dict keys or protobuf
fields, all written the same way in ``--signal /topic.field.path``.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO

import numpy as np

from ..errors import InputError, VibtoolError
from ..outputs.progress import Progress
from ..series.timeseries import Signal, SignalRequest
from . import _messages as msgs
from .base import source_name
from .rosmsg import FieldPath, format_field_path, parse_field_path

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "ENCODINGS",
    "MAGIC",
    "McapInfo",
    "McapReader",
    "decoded_leaves",
    "decoded_value",
    "decoder_factories",
    "mcap_info",
    "open_decoded",
]

#: The first bytes of every MCAP file.
MAGIC = b"\x89MCAP0\r\n"
#: Message encodings vibtool decodes.
ENCODINGS = ("cdr", "ros1", "json", "protobuf")


@dataclass(frozen=True)
class McapInfo:
    """What an MCAP file's summary says.

    Attributes
    ----------
    topics : dict
        Topic name to schema name (or the encoding when there is no schema).
    encodings : dict
        Topic name to message encoding (``cdr``, ``ros1``, ``json``, ...).
    counts : dict or None
        Topic name to message count, None when the file has no Statistics record.
    indexed : bool
        False when the file has no summary listing its channels (they were
        found by reading every message).
    """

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
    """Read the summary of the MCAP file ``path``.

    Raises
    ------
    InputError
        If the file is damaged or truncated (the message says what is wrong).
    """
    from mcap.reader import make_reader

    source = str(path)
    _check_ends(path)
    try:
        with path.open("rb") as handle:
            summary = make_reader(handle).get_summary()
            if summary is None or not summary.channels:
                # Written without a summary (or without channels in it): one pass finds them.
                return _scan(make_reader(handle))
    except VibtoolError:
        raise
    except Exception as exc:  # mcap raises its own and struct/EOF errors on damaged files
        raise msgs.damaged(source, exc) from exc
    topics, encodings = {}, {}
    for channel in summary.channels.values():
        schema = summary.schemas.get(channel.schema_id)
        topics[channel.topic] = (
            schema.name if schema is not None and schema.name else (channel.message_encoding)
        )
        encodings[channel.topic] = channel.message_encoding
    counts = None
    if summary.statistics is not None:
        counts = {t: 0 for t in topics}
        for cid, n in summary.statistics.channel_message_counts.items():
            counts[summary.channels[cid].topic] += n
    return McapInfo(topics, encodings, counts)


def _scan(reader: Any) -> McapInfo:
    """Channels and counts of an MCAP without a usable summary, from its messages."""
    topics: dict[str, str] = {}
    encodings: dict[str, str] = {}
    counts: dict[str, int] = {}
    for schema, channel, _message in reader.iter_messages(log_time_order=False):
        if channel.topic not in topics:
            named = schema is not None and schema.name
            topics[channel.topic] = schema.name if named else channel.message_encoding
            encodings[channel.topic] = channel.message_encoding
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
    return McapInfo(topics, encodings, counts, indexed=False)


def _check_ends(path: Path) -> None:
    """Refuse a file that does not end with the magic: mcap's own errors on a cut file
    are about garbage record lengths, which does not tell the user what happened."""
    try:
        with path.open("rb") as handle:
            handle.seek(0, 2)
            size = handle.tell()
            handle.seek(max(0, size - len(MAGIC)))
            tail = handle.read()
    except OSError as exc:
        raise InputError(f"cannot read {path}: {exc.strerror or exc}") from exc
    if size < 2 * len(MAGIC) or tail != MAGIC:
        raise InputError(
            f"cannot read {path}: the file does not end with the MCAP magic bytes, so it is "
            f"truncated (a recording cut off, or still being written; `mcap recover` can "
            f"rescue the complete chunks) or not an MCAP file"
        )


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
    handle: BinaryIO, topics: list[str] | None = None
) -> Iterator[tuple[str, int, Any]]:
    """``(topic, log_ns, decoded message)`` for each message, in log-time order."""
    from mcap.reader import make_reader

    reader = make_reader(handle, decoder_factories=decoder_factories())
    for _schema, channel, message, decoded in reader.iter_decoded_messages(topics=topics):
        yield channel.topic, message.log_time, decoded


# --------------------------------------------------------------------------- decoded objects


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
    """``(path, length)`` of every numeric field of a decoded message.

    ``length`` is None for a scalar and the array's length in this message for
    an array of numbers; arrays of messages, strings and empty arrays (whose
    element type a decoded message does not tell) are left out.
    """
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
    return ", ".join(p if n is None else f"{p}[{n}]" for p, n in leaves) or "(none)"


def _get(obj: Any, name: str) -> Any:
    if isinstance(obj, dict):
        return obj[name]
    return getattr(obj, name)


def decoded_value(message: Any, path: FieldPath) -> Any:
    """The value at ``path`` in a decoded message (attributes, dict keys or protobuf fields).

    Raises
    ------
    LookupError, AttributeError, TypeError
        If the path does not fit this message.
    """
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


# --------------------------------------------------------------------------- reader


class McapReader:
    """MCAP files (``.mcap``), any of the :data:`ENCODINGS`."""

    name = "mcap"
    suffixes = (".mcap",)

    def sniff(self, head: bytes) -> bool:
        """MCAP files start with :data:`MAGIC`."""
        return head.startswith(MAGIC)

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame:
        """MCAP holds messages, not a table: always raises :class:`InputError`."""
        raise msgs.refuse_table(source_name(source), "MCAP file")

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal:
        """Read ``request.signal`` (``/topic.field.path``).

        Raises
        ------
        InputError
            Unknown topic or field (the message lists what exists), an encoding
            vibtool cannot decode, a damaged file.
        """
        if not isinstance(source, Path):
            raise InputError("MCAP cannot be read from standard input; pass the file name")
        info = mcap_info(source)
        if info.all_cdr:
            return msgs.read_rosbags_signal([source], request, source=str(source), storage=[source])
        return _read_decoded(source, info, request)


def _read_decoded(path: Path, info: McapInfo, request: SignalRequest) -> Signal:
    source = str(path)
    msgs.check_request(request, source)
    topic, text = msgs.choose_topic(request.signal, info.topics, source)
    encoding = info.encodings[topic]
    if encoding not in ENCODINGS:
        raise InputError(
            f"{source}: topic {topic} uses the message encoding {encoding!r}, which vibtool "
            f"cannot decode; it reads {', '.join(ENCODINGS)}"
        )
    msgtype = info.topics[topic]
    total = info.counts.get(topic, 0) if info.counts is not None else None
    samples, has_stamp = _collect(path, topic, msgtype, text, request, total)
    if total is not None:
        msgs.warn_partial(len(samples), total, topic, source)
    return msgs.build_signal(
        samples,
        request,
        source=source,
        name=request.signal or topic,
        topic=topic,
        msgtype=msgtype,
        has_stamp=has_stamp,
    )


def _first_path(message: Any, text: str, topic: str, msgtype: str) -> FieldPath:
    """Parse ``text`` and check it on the first message; errors list its numeric fields."""
    leaves = list(decoded_leaves(message))
    if text == "":
        scalars = [p for p, n in leaves if n is None and not p.startswith("header.")]
        text = msgs.single_numeric_field(scalars, topic, msgtype)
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


def _collect(
    path: Path, topic: str, msgtype: str, text: str, request: SignalRequest, total: int | None
) -> tuple[msgs.Samples, bool]:
    samples = msgs.Samples()
    field: FieldPath | None = None
    stamps = request.time_source != "log"
    done = 0
    with path.open("rb") as handle, Progress(f"reading {topic}", total) as progress:
        try:
            for _topic, log_ns, message in open_decoded(handle, [topic]):
                done += 1
                if field is None:
                    field = _first_path(message, text, topic, msgtype)
                    stamps = stamps and msgs.header_stamp_ns(message) is not None
                samples.add(
                    log_ns,
                    _value(message, field, done, str(path)),
                    (msgs.header_stamp_ns(message) or 0) if stamps else 0,
                )
                progress.update()
        except VibtoolError:
            raise
        except Exception as exc:  # decoding or chunk errors in a damaged file
            raise msgs.damaged(str(path), exc, done) from exc
    return samples, stamps


def _value(message: Any, path: FieldPath, number: int, source: str) -> float:
    try:
        return float(decoded_value(message, path))
    except (LookupError, AttributeError, TypeError, ValueError) as exc:
        shown = format_field_path(path)
        why = str(exc) if isinstance(exc, LookupError) else "it is missing or not a number"
        raise InputError(f"{source}: message {number} has no usable {shown}: {why}") from exc
