"""The channels vibtool publishes a result on, in a file (MCAP, ROS 2 bag) or live (Foxglove).

One place names them, so a result written to a file and the same result served live line
up in a viewer: per signal ``/vibtool/<signal>`` with :data:`FIELDS` at each sample, and
``/vibtool/<signal>/spans`` with a message per span of η < 1 (:data:`SPAN_FIELDS`). MCAP
and the live view type them with ROS 2 ``.msg`` definitions shipped in the file, so a
viewer decodes them with nothing installed; a ROS 2 bag carries them as ``std_msgs``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence

import numpy as np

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
    """What a viewer shows of a signal's channels: the signal, its unit, the index's, and
    the time base (``absolute``, or ``timeline`` without an absolute time)."""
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
    """The ROS 2 CDR payload of each row of ``rows`` (``(n, k)`` or ``(n,)``): a message of
    ``k`` float64 fields, each at a multiple of 8 from the data (no padding), so numpy builds
    every payload in one pass instead of a serializer call per message."""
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
    """The messages of several channels (each its log times and payloads) in log-time order,
    a channel's after an earlier one's at the same time (a span after its first sample):
    their log times, channel numbers (positions in ``streams``) and payloads."""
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
    """Spans of ``eta < 1`` (:data:`SPAN_FIELDS`) from consecutive timeline chunks, as they
    close: a view on :class:`~vibtool.observer.summary.SummaryBuilder`, the one definition of
    a span and its recovery, so the summary, the files and the live view agree."""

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
