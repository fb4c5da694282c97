"""A copy of an MCAP log with vibtool's channels added (in log time), so one file holds both.

Every schema, channel, message (byte for byte), attachment and metadata record of the
source is copied with the ``mcap`` writer, which numbers schemas and channels itself: the
source's are registered first, in the order of their ids, so a source numbered 1, 2, 3...
keeps its ids. Indexes, statistics and summary are the writer's own; chunks are zstd.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO

from ..errors import DataError, InputError, quote
from ..readers.messages.reader import is_damage, mapped
from .mcapout import TimelineChannels, library_name
from .timelines import SignalTimeline

if TYPE_CHECKING:
    from mcap.writer import Writer

__all__ = ["merge_into"]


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
