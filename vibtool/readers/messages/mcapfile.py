"""MCAP files: what their summary says, and ``mcap``'s decoders for every message encoding."""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ...errors import quote
from .damage import MAX_NAME_CHARS, DamagedLogError, damaged, guarded, mcap_errors
from .files import log_file

__all__ = ["MAGIC"]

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
