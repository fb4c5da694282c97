"""Timelines as MCAP: the channels of :mod:`vibtool.outputs.timelines`, ``ros2msg`` schemas and
``cdr`` messages (profile ``ros2``) that Foxglove, PlotJuggler and rosbags decode with
nothing installed. :class:`TimelineChannels` registers them on any ``mcap`` writer (a
merged copy's too)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .._version import __version__
from ..errors import DataError, quote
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
