"""One signal's timeline as the message outputs write it, and the one rule for log times.

Log times are int64 ns since the Unix epoch: the first sample's absolute time plus each
sample's offset from it; for a message log timed by ``header.stamp``, the log time of the
message at that time (interpolated between messages), so a sample sits where its message
sits in a viewer however the stamps drift from the logging clock. A signal without an
absolute time is stamped with its own times (``time`` in ns), so the file reads like the CSV.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..errors import DataError
from .channels import FIELDS, SPAN_FIELDS, eta_spans, rows_of, spans_topic, topic_of

__all__ = ["LogClock", "SignalTimeline", "relative_time_note"]

#: The largest log time MCAP and rosbag2 hold (uint64 there; int64 in rosbags and numpy).
_MAX_NS = 2**63 - 1


@dataclass(frozen=True)
class SignalTimeline:
    """One signal's timeline, ready to be written as messages (a channel pair per signal).

    Attributes
    ----------
    signal : str
        The signal's name (its channels are :func:`~vibtool.outputs.channels.topic_of` it).
    columns : mapping of str to ndarray
        ``time`` (s) and :data:`~vibtool.outputs.channels.FIELDS`, equal lengths.
    spans : mapping of str to ndarray
        :data:`~vibtool.outputs.channels.SPAN_FIELDS`, a row per span of η < 1.
    unit : str or None
        The signal's unit, where the log says it.
    start_utc_ns : int or None
        Absolute time of the first sample (ns since the Unix epoch); None: unknown.
    log_clock : tuple of ndarray, or None
        Times (s, increasing) and log times (int64 ns) of the messages the samples came
        from (:attr:`vibtool.series.request.Signal.log_clock`); None: offsets from
        ``start_utc_ns``.
    """

    signal: str
    columns: Mapping[str, np.ndarray]
    spans: Mapping[str, np.ndarray] = field(default_factory=dict)
    unit: str | None = None
    start_utc_ns: int | None = None
    log_clock: tuple[np.ndarray, np.ndarray] | None = None

    def __post_init__(self) -> None:
        missing = [n for n in ("time", *FIELDS) if n not in self.columns]
        if missing:
            raise ValueError(f"a timeline needs the columns {', '.join(missing)}")
        if self.spans and set(self.spans) != set(SPAN_FIELDS):
            raise ValueError(f"spans need exactly the columns {', '.join(SPAN_FIELDS)}")

    @classmethod
    def of(
        cls,
        signal: str,
        columns: Mapping[str, np.ndarray],
        *,
        v_min: float,
        sample_period: float,
        unit: str | None = None,
        start_utc_ns: int | None = None,
        log_clock: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> SignalTimeline:
        """The timeline of an observer run (``columns`` as :meth:`vibtool.ObserverResult.columns`),
        its spans found with the observer's ``v_min`` and the sample period (s)."""
        spans = eta_spans(
            columns["time"],
            columns["index_raw"],
            columns["eta"],
            v_min=v_min,
            sample_period=sample_period,
        )
        return cls(signal, columns, spans, unit, start_utc_ns, log_clock)

    @property
    def topic(self) -> str:
        return topic_of(self.signal)

    @property
    def spans_topic(self) -> str:
        return spans_topic(self.signal)

    @property
    def absolute(self) -> bool:
        """Whether the log times are absolute (the log knew when its first sample was)."""
        return self.start_utc_ns is not None

    def __len__(self) -> int:
        return len(self.columns["time"])

    def samples(self) -> np.ndarray:
        return rows_of(self.columns, FIELDS)

    def span_rows(self) -> np.ndarray:
        return rows_of(self.spans, SPAN_FIELDS)

    def log_times(self) -> np.ndarray:
        """Each sample's log time; DataError if one does not fit (before 1970, after 2262)."""
        return self._ns(self.columns["time"])

    def span_log_times(self) -> np.ndarray:
        """Each span's log time, that of its first sample."""
        return self._ns(self.spans.get("start", np.empty(0)))

    def _ns(self, times: np.ndarray) -> np.ndarray:
        all_t = np.asarray(self.columns["time"], dtype=np.float64)
        if np.asarray(times).size == 0 or all_t.size == 0:
            return np.empty(0, dtype=np.int64)
        clock = LogClock(self.signal, float(all_t[0]), self.start_utc_ns, self.log_clock)
        return clock(times, "MCAP's")


class LogClock:
    """The log times (int64 ns since 1970) of a signal's samples: one rule for every output.

    With the absolute time ``start_ns`` of the first sample (at ``first`` s), a time is that
    start plus its offset from the first sample; with the messages' ``log_clock`` too, the
    log time at that time (a message's own, interpolated between two, the offset from the
    first or last message outside them). Without ``start_ns``, the timeline's own times,
    moved to 0 if they begin before it. The live view's input is a stream of rows, without
    messages' log times: it stamps by the start.
    """

    def __init__(
        self,
        signal: str,
        first: float,
        start_ns: int | None,
        log_clock: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        self.signal = signal
        self.start_ns = start_ns
        self._origin = first if start_ns is not None else min(first, 0.0)
        self._clock: tuple[np.ndarray, np.ndarray, int] | None = None
        if start_ns is not None and log_clock is not None and len(log_clock[0]):
            times, log_ns = (np.asarray(a) for a in log_clock)
            base = int(log_ns[0])  # offsets from it are exact in float64 (< 104 days)
            self._clock = (times.astype(np.float64), (log_ns - base).astype(np.float64), base)

    def __call__(self, times: np.ndarray, what: str = "the") -> np.ndarray:
        """The log times of ``times`` (s); DataError if one does not fit ``what`` log times."""
        t = np.asarray(times, dtype=np.float64)
        if self._clock is None:
            return self._checked(np.rint((t - self._origin) * 1e9), self.start_ns or 0, what)
        xs, offsets, base = self._clock
        at = np.interp(t, xs, offsets)
        before, after = t < xs[0], t > xs[-1]  # beyond the messages: their own offsets
        at[before] = offsets[0] + (t[before] - xs[0]) * 1e9
        at[after] = offsets[-1] + (t[after] - xs[-1]) * 1e9
        return self._checked(np.rint(at), base, what)

    def _checked(self, offsets: np.ndarray, base: int, what: str) -> np.ndarray:
        ns = offsets + float(base)
        if ns.size and not (np.isfinite(ns).all() and ns.min() >= 0 and ns.max() < _MAX_NS):
            raise DataError(
                f"the times of {self.signal} do not fit {what} log times (ns from 1970 to 2262)"
            )
        return offsets.astype(np.int64) + np.int64(base)


def relative_time_note(what: str) -> str:
    """The note for a message output (``what``: "the MCAP file") of a log without absolute time."""
    return (
        f"the log has no absolute time, so the log times in {what} are the timeline's own "
        "(its time column as ns since 1970-01-01): it will not line up with another log"
    )
