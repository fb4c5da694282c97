"""Timelines as MCAP: ROS 2 messages whose definitions ship in the file.

Per signal two channels (:mod:`vibtool.outputs.channels`): ``/vibtool/<signal>``
with a :data:`~vibtool.outputs.channels.SAMPLE_TYPE` message at each sample's
log time, and ``/vibtool/<signal>/spans`` with a
:data:`~vibtool.outputs.channels.SPAN_TYPE` message at the start of each span of
η < 1. The schemas are ``ros2msg`` and the messages ``cdr`` (profile ``ros2``):
Foxglove, PlotJuggler, rosbags and ``mcap-ros2-support`` decode them from the
definitions in the file, with nothing installed. Each channel's metadata holds
the signal's name and unit; a ``vibtool`` metadata record says how the file was
made. Messages are written in log-time order.

:class:`TimelineChannels` registers the channels on any ``mcap`` writer, which
is how :mod:`vibtool.outputs.merge` adds them to a copy of another file.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .._version import __version__
from ..errors import DataError, quote
from .cdr import float64_payloads
from .channels import (
    SAMPLE_DEFINITION,
    SAMPLE_TYPE,
    SPAN_DEFINITION,
    SPAN_TYPE,
    sample_metadata,
)
from .timelines import SignalTimeline

if TYPE_CHECKING:
    from mcap.writer import Writer

__all__ = ["TimelineChannels", "channel_metadata", "library_name", "write_mcap"]


def channel_metadata(timeline: SignalTimeline) -> dict[str, str]:
    """What a viewer shows of a channel: the signal, its units and the time base.

    Parameters
    ----------
    timeline : SignalTimeline
        The channel's timeline.

    Returns
    -------
    dict of str to str
        :func:`~vibtool.outputs.channels.sample_metadata`: ``signal``, ``unit``
        (empty when unknown), ``index_unit`` and ``time`` (``absolute``, or
        ``timeline`` when the log had no absolute time).
    """
    return sample_metadata(timeline.signal, timeline.unit, absolute=timeline.absolute)


def _check_topics(timelines: Sequence[SignalTimeline]) -> None:
    seen: dict[str, str] = {}
    for timeline in timelines:
        for topic in (timeline.topic, timeline.spans_topic):
            if topic in seen:
                raise DataError(
                    f"signals {quote(seen[topic])} and {quote(timeline.signal)} would both be "
                    f"written on {topic}; rename one of them"
                )
            seen[topic] = timeline.signal


class TimelineChannels:
    """vibtool's schemas and channels on an ``mcap`` writer, and their messages by log time.

    Parameters
    ----------
    writer : mcap.writer.Writer
        A started writer.
    timelines : sequence of SignalTimeline
        A channel pair each.

    Raises
    ------
    DataError
        If two signals share a topic, or a time does not fit MCAP's log times.
    """

    def __init__(
        self,
        writer: Writer,
        timelines: Sequence[SignalTimeline],
    ) -> None:
        _check_topics(timelines)
        self._writer = writer
        sample = writer.register_schema(SAMPLE_TYPE, "ros2msg", SAMPLE_DEFINITION.encode())
        span = writer.register_schema(SPAN_TYPE, "ros2msg", SPAN_DEFINITION.encode())
        times: list[np.ndarray] = []
        channels: list[np.ndarray] = []
        self._payloads: list[bytes] = []
        for timeline in timelines:
            meta = channel_metadata(timeline)
            for topic, schema, stamps, rows in (
                (timeline.topic, sample, timeline.log_times(), timeline.samples()),
                (timeline.spans_topic, span, timeline.span_log_times(), timeline.span_rows()),
            ):
                cid = writer.register_channel(topic, "cdr", schema, meta)
                times.append(stamps)
                channels.append(np.full(len(stamps), cid, dtype=np.int64))
                self._payloads += float64_payloads(rows)
        stamps = np.concatenate(times) if times else np.empty(0, dtype=np.int64)
        self._order = np.argsort(stamps, kind="stable")  # a span after its first sample
        self._times = stamps[self._order]
        self._channels = (np.concatenate(channels) if channels else stamps)[self._order]
        self._next = 0

    def __len__(self) -> int:
        return len(self._times)

    def write_until(self, log_time: int | None = None) -> None:
        """Write the messages not yet written whose log time is at most ``log_time``.

        Parameters
        ----------
        log_time : int, optional
            ns; None writes all that are left.
        """
        stop = (
            len(self._times)
            if log_time is None
            else int(np.searchsorted(self._times, log_time, side="right"))
        )
        add, payloads = self._writer.add_message, self._payloads
        order, times, channels = self._order, self._times, self._channels
        for i in range(self._next, stop):
            t = int(times[i])
            add(int(channels[i]), t, payloads[order[i]], t)
        self._next = max(self._next, stop)


def library_name() -> str:
    """The writer's name in an MCAP header: vibtool and the ``mcap`` library.

    Returns
    -------
    str
    """
    from mcap.writer import LIBRARY_IDENTIFIER

    return f"vibtool {__version__}; {LIBRARY_IDENTIFIER}"


def write_mcap(
    path: str | Path,
    timelines: Sequence[SignalTimeline],
    *,
    metadata: Mapping[str, str] | None = None,
) -> None:
    """Write ``timelines`` as an MCAP file (zstd chunks, indexed, with a summary).

    Parameters
    ----------
    path : str or Path
        The file to create (the caller makes it atomic: see :mod:`vibtool.outputs.files`).
    timelines : sequence of SignalTimeline
        One per signal.
    metadata : mapping of str to str, optional
        Written as the file's ``vibtool`` metadata record (how the file was made).

    Raises
    ------
    DataError
        As :class:`TimelineChannels`.
    """
    from mcap.writer import CompressionType, Writer

    with open(path, "wb") as handle:
        writer = Writer(handle, compression=CompressionType.ZSTD)
        writer.start(profile="ros2", library=library_name())
        channels = TimelineChannels(writer, timelines)
        channels.write_until(None)
        writer.add_metadata("vibtool", {"vibtool": __version__, **(metadata or {})})
        writer.finish()
