"""MCAP files: what their summary says, and ``mcap``'s decoders for every message encoding.

:func:`mcap_info` reads the channels (topics, schemas, encodings) and counts of
a file, refusing a truncated one with a message that says so;
:func:`open_decoded` decodes its messages with ``mcap-ros1-support``,
``mcap-ros2-support``, ``mcap-protobuf-support`` or :mod:`json`.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

from ...errors import InputError, VibtoolError
from .choice import damaged

__all__ = ["ENCODINGS", "MAGIC", "McapInfo", "decoder_factories", "mcap_info", "open_decoded"]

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

    Parameters
    ----------
    path : Path
        An MCAP file.

    Returns
    -------
    McapInfo
        From the summary, or from one pass over the messages when the file has
        no summary listing its channels.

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
        raise damaged(source, exc) from exc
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
    """mcap decoder factories for every encoding in :data:`ENCODINGS`.

    Returns
    -------
    list
        ROS 2, ROS 1, protobuf and JSON decoder factories.
    """
    from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoders
    from mcap_ros1.decoder import DecoderFactory as Ros1Decoders
    from mcap_ros2.decoder import DecoderFactory as Ros2Decoders

    return [Ros2Decoders(), Ros1Decoders(), ProtobufDecoders(), _JsonDecoderFactory()]


def open_decoded(
    handle: BinaryIO, topics: list[str] | None = None
) -> Iterator[tuple[str, int, Any]]:
    """Decode the messages of an MCAP file.

    Parameters
    ----------
    handle : binary file
        The open file.
    topics : list of str, optional
        Only these topics (default: all).

    Yields
    ------
    tuple
        ``(topic, log_ns, decoded message)`` for each message, in log-time order.
    """
    from mcap.reader import make_reader

    reader = make_reader(handle, decoder_factories=decoder_factories())
    for _schema, channel, message, decoded in reader.iter_decoded_messages(topics=topics):
        yield channel.topic, message.log_time, decoded
