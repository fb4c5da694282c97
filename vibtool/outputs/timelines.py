"""The channels vibtool publishes a result on, in a file (MCAP, ROS 2 bag) or live (Foxglove):
per signal ``/vibtool/<signal>`` with :data:`FIELDS` at each sample and ``.../spans`` with a
message per span of η < 1 (:data:`SPAN_FIELDS`); and the one rule for log times."""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import DataError
from ..observer.summary import SummaryBuilder
from .plotting import index_unit

#: Every vibtool channel's topic starts here.
PREFIX = "/vibtool"
#: What a sample message carries, in this order (signal units, index units, index units, -).
FIELDS = ("value", "index_raw", "index", "eta")
#: What a span message carries: start and end (s, the timeline's time), least η, and the
#: recovery time (s) after the raw index fell back below V_min (NaN: open at the end).
SPAN_FIELDS = ("start", "end", "eta_min", "recovery")
#: The ROS 2 type of a sample message (its definition ships in the file).
SAMPLE_TYPE = "vibtool_msgs/msg/ObserverSample"
#: The ROS 2 type of a span message.
SPAN_TYPE = "vibtool_msgs/msg/EtaSpan"
SAMPLE_DEFINITION = (
    "# One sample of vibtool's time-domain vibration observer; its time is the log time.\n"
    "float64 value      # the signal, in its unit (the channel's metadata 'unit')\n"
    "float64 index_raw  # the vibration index before saturation and rate limits\n"
    "float64 index      # the index that drives eta\n"
    "float64 eta        # the control ratio, in [eta_min, 1]\n"
)
SPAN_DEFINITION = (
    "# One span of eta < 1, sent at its start.\n"
    "float64 start      # s, time of its first sample (the timeline's time)\n"
    "float64 end        # s, time of its last sample\n"
    "float64 eta_min    # the least eta in it\n"
    "float64 recovery   # s, time it went on after the raw index fell to V_min (NaN: at the end)\n"
)
#: CDR encapsulation: plain CDR, little-endian, no options.
CDR_LE_HEADER = b"\x00\x01\x00\x00"

_SEPARATOR = re.compile(r"[.\[\]/]+")
_OTHER = re.compile(r"[^A-Za-z0-9_/]+")


def topic_of(signal: str) -> str:
    """The ROS-valid topic of ``signal``'s channel: field separators become ``/``, other
    characters ``_``, and no token starts with a digit.

    Examples
    --------
    >>> topic_of("/wrench.wrench.force.x")
    '/vibtool/wrench/wrench/force/x'
    >>> topic_of("/joint_states.velocity[elbow_joint]")
    '/vibtool/joint_states/velocity/elbow_joint'
    >>> topic_of("Fx (N)"), topic_of("2")
    ('/vibtool/Fx_N', '/vibtool/_2')
    """
    path = _OTHER.sub("_", _SEPARATOR.sub("/", signal))
    tokens = [re.sub("_+", "_", t).strip("_") or "_" for t in path.split("/") if t]
    tokens = [f"_{t}" if t[0].isdigit() else t for t in tokens] or ["signal"]
    return "/".join((PREFIX, *tokens))


def spans_topic(signal: str) -> str:
    """The topic of ``signal``'s spans of η < 1."""
    return f"{topic_of(signal)}/spans"


def field_units(unit: str | None) -> dict[str, str]:
    """The unit of each of :data:`FIELDS`, given the signal's (the index's empty when unknown).

    Examples
    --------
    >>> field_units("N")
    {'value': 'N', 'index_raw': 'N/s', 'index': 'N/s', 'eta': 'dimensionless'}
    """
    index = index_unit(unit) if unit else ""
    return {"value": unit or "", "index_raw": index, "index": index, "eta": "dimensionless"}


def sample_metadata(signal: str, unit: str | None, *, absolute: bool) -> dict[str, str]:
    """A signal's channels' metadata: the signal, its unit, the index's and the time base."""
    return {
        "signal": signal,
        "unit": unit or "",
        "index_unit": field_units(unit)["index"],
        "time": "absolute" if absolute else "timeline",
    }


def rows_of(columns: Mapping[str, np.ndarray], names: Sequence[str]) -> np.ndarray:
    """The ``names`` of ``columns`` as an ``(n, len(names))`` float64 array (empty: none)."""
    if not columns:
        return np.empty((0, len(names)))
    stacked = np.column_stack([np.asarray(columns[n], dtype=np.float64) for n in names])
    return stacked.reshape(-1, len(names))


def float64_payloads(rows: np.ndarray) -> list[bytes]:
    """The ROS 2 CDR payload of each row of ``rows`` (``(n, k)`` or ``(n,)``) of float64s: no
    padding, so numpy builds them all in one pass, not a serializer call a message."""
    values = np.asarray(rows, dtype="<f8")
    if values.ndim == 1:
        values = values[:, None]
    n, k = values.shape
    size = len(CDR_LE_HEADER) + 8 * k
    buffer = np.empty((n, size), dtype=np.uint8)
    buffer[:, : len(CDR_LE_HEADER)] = np.frombuffer(CDR_LE_HEADER, dtype=np.uint8)
    buffer[:, len(CDR_LE_HEADER) :] = np.ascontiguousarray(values).view(np.uint8).reshape(n, 8 * k)
    blob = buffer.tobytes()
    return [blob[i : i + size] for i in range(0, n * size, size)]


def interleave(
    streams: Sequence[tuple[np.ndarray, list[bytes]]],
) -> tuple[np.ndarray, np.ndarray, list[bytes]]:
    """The log times, channel numbers (positions in ``streams``) and payloads of several
    channels' messages in log-time order (at one time: in channel order, stable)."""
    if not streams:
        return np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64), []
    times = np.concatenate([stamps for stamps, _ in streams])
    owners = np.concatenate(
        [np.full(len(s), k, dtype=np.int64) for k, (s, _) in enumerate(streams)]
    )
    payloads = [p for _, chunk in streams for p in chunk]
    order = np.argsort(times, kind="stable")
    return times[order], owners[order], [payloads[i] for i in order.tolist()]


def _spans(rows: list[tuple[float, float, float, float]]) -> dict[str, np.ndarray]:
    table = np.array(rows, dtype=np.float64).reshape(len(rows), len(SPAN_FIELDS))
    return {name: table[:, k].copy() for k, name in enumerate(SPAN_FIELDS)}


class SpanTracker:
    """Spans of ``eta < 1`` (:data:`SPAN_FIELDS`) of consecutive chunks as they close, by the
    summary's one definition (:class:`~vibtool.observer.summary.SummaryBuilder`)."""

    def __init__(self, v_min: float, sample_period: float) -> None:
        self._builder = SummaryBuilder("spans", float(sample_period), v_min=float(v_min))
        self._sent = 0

    def add(
        self, time: np.ndarray, index_raw: np.ndarray, eta: np.ndarray
    ) -> dict[str, np.ndarray]:
        """Add consecutive rows; return the spans they close."""
        self._builder.add(time, index_raw, index_raw, eta, ())
        ended = self._builder.ended()
        rows = [self._builder.span(k) for k in range(self._sent, ended)]
        self._sent = ended
        return _spans(rows)

    def close(self) -> dict[str, np.ndarray]:
        """The span still open at the end of the log, if any (its recovery NaN)."""
        open_span = len(self._builder.spans()) > self._builder.ended()
        return _spans([self._builder.span(self._sent)] if open_span else [])


def eta_spans(
    time: np.ndarray, index_raw: np.ndarray, eta: np.ndarray, *, v_min: float, sample_period: float
) -> dict[str, np.ndarray]:
    """Every span of ``eta < 1`` of a whole timeline, a row per span in time order."""
    tracker = SpanTracker(v_min, sample_period)
    closed = tracker.add(time, index_raw, eta)
    last = tracker.close()
    return {name: np.concatenate((closed[name], last[name])) for name in SPAN_FIELDS}


#: The largest log time MCAP and rosbag2 hold (uint64 there; int64 in rosbags and numpy).
_MAX_NS = 2**63 - 1


@dataclass(frozen=True)
class SignalTimeline:
    """One signal's timeline as the message outputs write it: ``columns`` ``time`` (s) and
    :data:`FIELDS`, ``spans`` by :data:`SPAN_FIELDS`, and what :class:`LogClock` takes."""

    signal: str
    columns: Mapping[str, np.ndarray]
    spans: Mapping[str, np.ndarray] = field(default_factory=dict)
    unit: str | None = None
    start_utc_ns: int | None = None
    log_clock: tuple[np.ndarray, np.ndarray] | None = None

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
        """An observer run's timeline, its spans found with its ``v_min`` and sample period (s)."""
        t, raw, eta = columns["time"], columns["index_raw"], columns["eta"]
        spans = eta_spans(t, raw, eta, v_min=v_min, sample_period=sample_period)
        return cls(signal, columns, spans, unit, start_utc_ns, log_clock)

    @property
    def topic(self) -> str:
        return topic_of(self.signal)

    @property
    def spans_topic(self) -> str:
        return spans_topic(self.signal)

    def samples(self) -> np.ndarray:
        return rows_of(self.columns, FIELDS)

    def span_rows(self) -> np.ndarray:
        return rows_of(self.spans, SPAN_FIELDS)

    def log_times(self, spans: bool = False) -> np.ndarray:
        """Each sample's log time, or each span's (its first sample's); DataError if one
        does not fit (before 1970, after 2262)."""
        t = np.asarray(self.columns["time"], dtype=np.float64)
        times = self.spans.get("start", np.empty(0)) if spans else t
        if t.size == 0 or np.asarray(times).size == 0:
            return np.empty(0, dtype=np.int64)
        clock = LogClock(self.signal, float(t[0]), self.start_utc_ns, self.log_clock)
        return clock(times, "MCAP's")


class LogClock:
    """The log times (int64 ns since 1970) of a signal's samples, one rule for every output:
    ``start_ns`` (the first sample's, at ``first`` s) plus the offset from it; with the
    messages' ``log_clock``, their log time at that time (interpolated, and beyond them their
    offsets). Without ``start_ns``, the timeline's own times (from 0 if they start before)."""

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
