"""The channels vibtool publishes a result on, in a file (MCAP, ROS 2 bag) or live (Foxglove).

One place names them so that a result written to a file and the same result
served live line up in a viewer: per signal a channel ``/vibtool/<signal>``
whose messages carry :data:`FIELDS` at each sample, and ``/vibtool/<signal>/spans``
with one message per span of η < 1 (:data:`SPAN_FIELDS`, :class:`SpanTracker`).
Files that carry message definitions (MCAP, the live view) type them with
:data:`SAMPLE_TYPE` and :data:`SPAN_TYPE`, whose ROS 2 ``.msg`` definitions ship
in the file, so a viewer decodes them with no package installed; a ROS 2 bag
carries the same numbers as ``std_msgs`` (:mod:`vibtool.outputs.bagout`).
"""

from __future__ import annotations

import re

import numpy as np

from ..observer.summary import SummaryBuilder
from .plotting import index_unit

#: Every vibtool channel's topic starts here.
PREFIX = "/vibtool"
#: What a sample message carries, in this order (signal units, index units, index units, -).
FIELDS = ("value", "index_raw", "index", "eta")
#: What a span message carries: start and end (s, the timeline's time: from the log's first
#: sample for a bag or MCAP), least η, and the recovery time (s) after the raw index fell
#: back below V_min (:attr:`~vibtool.observer.summary.Summary.eta_recovery_s`; NaN for a
#: span still open at the end).
SPAN_FIELDS = ("start", "end", "eta_min", "recovery")
#: The unit vibtool writes for η, which has none.
DIMENSIONLESS = "dimensionless"
#: The ROS 2 type of a sample message (its definition ships in the file).
SAMPLE_TYPE = "vibtool_msgs/msg/ObserverSample"
#: The ROS 2 type of a span message.
SPAN_TYPE = "vibtool_msgs/msg/EtaSpan"
#: ``SAMPLE_TYPE``'s definition: :data:`FIELDS` as float64, in order.
SAMPLE_DEFINITION = (
    "# One sample of vibtool's time-domain vibration observer; its time is the log time.\n"
    "float64 value      # the signal, in its unit (the channel's metadata 'unit')\n"
    "float64 index_raw  # the vibration index before saturation and rate limits\n"
    "float64 index      # the index that drives eta\n"
    "float64 eta        # the control ratio, in [eta_min, 1]\n"
)
#: ``SPAN_TYPE``'s definition: :data:`SPAN_FIELDS` as float64, in order.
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
    """The ROS-valid topic of ``signal``'s channel (a column, or ``/topic.field.path``).

    Field separators become ``/`` and other characters ``_``; no token starts
    with a digit.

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
    """The topic of ``signal``'s spans of η < 1: :func:`topic_of` and ``/spans``."""
    return f"{topic_of(signal)}/spans"


def field_units(unit: str | None) -> dict[str, str]:
    """The unit of each of :data:`FIELDS`, given the signal's (the index's empty when unknown).

    Examples
    --------
    >>> field_units("N")
    {'value': 'N', 'index_raw': 'N/s', 'index': 'N/s', 'eta': 'dimensionless'}
    """
    index = index_unit(unit) if unit else ""
    return {"value": unit or "", "index_raw": index, "index": index, "eta": DIMENSIONLESS}


def sample_metadata(signal: str, unit: str | None, *, absolute: bool) -> dict[str, str]:
    """What a viewer shows of a signal's channels, in files and live: the signal, its unit,
    the index's, and the time base (``absolute``, or ``timeline`` without an absolute time)."""
    return {
        "signal": signal,
        "unit": unit or "",
        "index_unit": field_units(unit)["index"],
        "time": "absolute" if absolute else "timeline",
    }


def float64_payloads(rows: np.ndarray) -> list[bytes]:
    """The ROS 2 CDR payload of each row of ``rows`` (``(n, k)``, or ``(n,)``): a message of
    ``k`` float64 fields.

    The header and fields in order, each at a multiple of 8 from the data's
    start, so no padding: numpy builds every payload in one pass instead of a
    serializer call per message.
    """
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


def _columns(rows: list[tuple[float, float, float, float]]) -> dict[str, np.ndarray]:
    table = np.array(rows, dtype=np.float64).reshape(len(rows), len(SPAN_FIELDS))
    return {name: table[:, k].copy() for k, name in enumerate(SPAN_FIELDS)}


class SpanTracker:
    """Spans of ``eta < 1`` (:data:`SPAN_FIELDS`) from consecutive timeline chunks, as they close.

    A view on :class:`~vibtool.observer.summary.SummaryBuilder`, which holds the
    one definition of a span and its recovery, so the summary, the files and the
    live view publish the same spans, whole or streamed, in constant memory.
    """

    def __init__(self, v_min: float, sample_period: float) -> None:
        self._builder = SummaryBuilder("spans", float(sample_period), v_min=float(v_min))
        self._sent = 0  # spans returned so far

    def add(
        self, time: np.ndarray, index_raw: np.ndarray, eta: np.ndarray
    ) -> dict[str, np.ndarray]:
        """Add consecutive rows; return the spans they close."""
        self._builder.add(time, index_raw, index_raw, eta, ())
        ended = self._builder.ended()
        rows = [self._builder.span(k) for k in range(self._sent, ended)]
        self._sent = ended
        return _columns(rows)

    def close(self) -> dict[str, np.ndarray]:
        """The span still open at the end of the log, if any (its recovery NaN)."""
        open_span = len(self._builder.spans()) > self._builder.ended()
        return _columns([self._builder.span(self._sent)] if open_span else [])


def eta_spans(
    time: np.ndarray,
    index_raw: np.ndarray,
    eta: np.ndarray,
    *,
    v_min: float,
    sample_period: float,
) -> dict[str, np.ndarray]:
    """Every span of ``eta < 1`` of a whole timeline, a row per span in time order."""
    tracker = SpanTracker(v_min, sample_period)
    closed = tracker.add(time, index_raw, eta)
    last = tracker.close()
    return {name: np.concatenate((closed[name], last[name])) for name in SPAN_FIELDS}
