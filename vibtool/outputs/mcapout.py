"""Timelines as MCAP (``ros2msg`` schemas, ``cdr`` messages: Foxglove, PlotJuggler and rosbags
decode them with nothing installed), in a file of their own or in a copy of an MCAP log that
holds every record of the source, messages byte for byte and its ids first, in order."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO

import numpy as np

from .._version import __version__
from ..errors import DataError, InputError, quote
from ..readers.messages.reader import is_damage, mapped
from .timelines import (
    SAMPLE_DEFINITION,
    SAMPLE_TYPE,
    SPAN_DEFINITION,
    SPAN_TYPE,
    SignalTimeline,
    float64_payloads,
    interleave,
    sample_metadata,
)

if TYPE_CHECKING:
    from mcap.writer import Writer


class TimelineChannels:
    """vibtool's schemas and channels (a pair per timeline) on a started ``mcap`` writer,
    and their messages by log time; DataError if two signals share a topic."""

    def __init__(self, writer: Writer, timelines: Sequence[SignalTimeline]) -> None:
        seen: dict[str, str] = {}
        for timeline in timelines:
            for topic in (timeline.topic, timeline.spans_topic):
                if topic in seen:
                    raise DataError(
                        f"signals {quote(seen[topic])} and {quote(timeline.signal)} would both "
                        f"be written on {topic}; rename one of them"
                    )
                seen[topic] = timeline.signal
        self._writer = writer
        sample = writer.register_schema(SAMPLE_TYPE, "ros2msg", SAMPLE_DEFINITION.encode())
        span = writer.register_schema(SPAN_TYPE, "ros2msg", SPAN_DEFINITION.encode())
        ids: list[int] = []
        streams: list[tuple[np.ndarray, list[bytes]]] = []
        for timeline in timelines:
            absolute = timeline.start_utc_ns is not None
            meta = sample_metadata(timeline.signal, timeline.unit, absolute=absolute)
            for topic, schema, stamps, rows in (
                (timeline.topic, sample, timeline.log_times(), timeline.samples()),
                (timeline.spans_topic, span, timeline.log_times(spans=True), timeline.span_rows()),
            ):
                ids.append(writer.register_channel(topic, "cdr", schema, meta))
                streams.append((stamps, float64_payloads(rows)))
        self._times, owners, self._payloads = interleave(streams)
        self._channels = np.asarray(ids, dtype=np.int64)[owners].tolist()
        self._next = 0

    def write_until(self, log_time: int | None = None) -> None:
        """Write the messages not yet written whose log time is at most ``log_time`` ns (None: all)."""
        stop = (
            len(self._times)
            if log_time is None
            else int(np.searchsorted(self._times, log_time, side="right"))
        )
        add, payloads, channels = self._writer.add_message, self._payloads, self._channels
        for i in range(self._next, stop):
            t = int(self._times[i])
            add(channels[i], t, payloads[i], t)
        self._next = max(self._next, stop)

    def finish(self, metadata: Mapping[str, str] | None) -> None:
        """Write the rest of the messages, ``metadata`` as the ``vibtool`` record; finish."""
        self.write_until(None)
        self._writer.add_metadata("vibtool", {"vibtool": __version__, **(metadata or {})})
        self._writer.finish()


def library_name() -> str:
    """The writer's name in an MCAP header: vibtool and the ``mcap`` library."""
    from mcap.writer import LIBRARY_IDENTIFIER

    return f"vibtool {__version__}; {LIBRARY_IDENTIFIER}"


def write_mcap(
    path: str | Path,
    timelines: Sequence[SignalTimeline],
    *,
    metadata: Mapping[str, str] | None = None,
) -> None:
    """Write ``timelines`` as an MCAP file (zstd chunks, indexed, with a summary), ``metadata``
    as its ``vibtool`` metadata record; the caller makes the file atomic."""
    from mcap.writer import CompressionType, Writer

    with open(path, "wb") as handle:
        writer = Writer(handle, compression=CompressionType.ZSTD)
        writer.start(profile="ros2", library=library_name())
        TimelineChannels(writer, timelines).finish(metadata)


class _Copy:
    """The source's schemas and channels on the writer, by their ids in the source."""

    def __init__(self, writer: Writer, timelines: Sequence[SignalTimeline]) -> None:
        self.writer = writer
        self.schemas: dict[int, int] = {0: 0}  # 0: no schema
        self.channels: dict[int, int] = {}
        self.ours = {t.topic: t.signal for t in timelines}
        self.ours.update({t.spans_topic: t.signal for t in timelines})

    def schema(self, record: Any) -> None:
        if record.id not in self.schemas:
            self.schemas[record.id] = self.writer.register_schema(
                record.name, record.encoding, record.data
            )

    def channel(self, record: Any, source: str) -> None:
        if record.id in self.channels:
            return
        if record.topic in self.ours:
            raise DataError(
                f"{quote(source)} has a channel {record.topic} already, where vibtool would "
                f"write {quote(self.ours[record.topic])} (a file vibtool merged into before?); "
                "merge into the original log"
            )
        if record.schema_id not in self.schemas:
            raise InputError(
                f"cannot copy {quote(source)}: channel {record.topic} names schema "
                f"{record.schema_id}, which the file does not define"
            )
        self.channels[record.id] = self.writer.register_channel(
            record.topic,
            record.message_encoding,
            self.schemas[record.schema_id],
            dict(record.metadata),
        )


def _summary(handle: BinaryIO) -> Any:
    from mcap.reader import make_reader

    try:
        summary = make_reader(handle).get_summary()
    except Exception as exc:
        if not is_damage(exc):
            raise
        summary = None  # the record-by-record copy reports what is wrong
    handle.seek(0)
    return summary


def merge_into(
    source: str | Path,
    target: str | Path,
    timelines: Sequence[SignalTimeline],
    *,
    metadata: Mapping[str, str] | None = None,
) -> None:
    """Write ``target``: the MCAP file ``source`` with ``timelines``' channels added, and
    ``metadata`` as a ``vibtool`` record after the source's own (the caller makes it atomic).
    InputError if ``source`` is damaged or unreadable; DataError if it has one of the topics
    already (a file merged into before)."""
    from mcap.records import Attachment, Channel, DataEnd, Header, Message, Metadata, Schema
    from mcap.stream_reader import StreamReader
    from mcap.writer import CompressionType, Writer

    name = str(source)
    try:
        handle = open(source, "rb")
    except OSError as exc:
        raise InputError(f"cannot read {quote(name)}: {exc.strerror}") from None
    with handle, open(target, "wb") as out:
        summary = _summary(handle)
        writer = Writer(out, compression=CompressionType.ZSTD)
        copy = _Copy(writer, timelines)
        ours: TimelineChannels | None = None
        with mapped(name):  # a damaged record is the reader's error
            for record in StreamReader(handle, validate_crcs=True).records:
                if isinstance(record, Header):
                    library = f"{record.library}; {library_name()}" if record.library else None
                    writer.start(profile=record.profile, library=library or library_name())
                    if summary is not None:  # the source's ids first, in order
                        for schema in sorted(summary.schemas.values(), key=lambda s: s.id):
                            copy.schema(schema)
                        for channel in sorted(summary.channels.values(), key=lambda c: c.id):
                            copy.channel(channel, name)
                    ours = TimelineChannels(writer, timelines)
                elif ours is None:
                    continue  # nothing comes before the header in a valid file
                elif isinstance(record, Schema):
                    copy.schema(record)
                elif isinstance(record, Channel):
                    copy.channel(record, name)
                elif isinstance(record, Message):
                    ours.write_until(record.log_time)
                    channel = copy.channels.get(record.channel_id)
                    if channel is None:
                        raise InputError(
                            f"cannot copy {quote(name)}: a message is on channel "
                            f"{record.channel_id}, which the file does not define before it"
                        )
                    writer.add_message(
                        channel, record.log_time, record.data, record.publish_time, record.sequence
                    )
                elif isinstance(record, Attachment):
                    writer.add_attachment(
                        record.create_time,
                        record.log_time,
                        record.name,
                        record.media_type,
                        record.data,
                    )
                elif isinstance(record, Metadata):
                    writer.add_metadata(record.name, dict(record.metadata))
                elif isinstance(record, DataEnd):
                    break  # what follows is the summary, which the writer makes anew
        if ours is None:
            raise InputError(f"cannot copy {quote(name)}: it has no MCAP header")
        ours.finish(metadata)
