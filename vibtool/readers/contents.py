"""What a log holds, to choose ``--signal``: the records ``vibtool topics`` shows.

For bags and MCAP, each topic with its type, message count, time span, mean
rate, jitter and numeric field paths; for CSV and Parquet, the columns with
their types, the row count and the rate of the time column. Readers build these
(their ``inventory`` capability); :mod:`vibtool.readers.inventory` lists a log
and formats the result.

Units are in the key names: ``span_s`` (seconds from the first to the last
message or row), ``rate_hz`` (mean rate: intervals per second, ``(n - 1) /
span_s``), ``jitter_s`` (standard deviation of the intervals between
consecutive messages or rows, in seconds). Message times are log times (when
the recorder got each message), so listing a log deserialises only the first
message of each topic. ``start_utc`` is ISO 8601 UTC.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from datetime import UTC, datetime
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError, VibtoolError
from ..series.columns import header_columns
from ..series.request import SignalRequest
from ..series.timebase import parse_time_unit
from .tabular.dialects import LOG_NAMING

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["ColumnInfo", "FieldInfo", "LogInventory", "Timing", "TopicInfo", "iso_utc"]


def iso_utc(ns: int) -> str:
    """ISO 8601 UTC with nanoseconds, from integer ns (no float rounding).

    Parameters
    ----------
    ns : int
        Nanoseconds since the epoch.

    Returns
    -------
    str
        E.g. ``"2024-03-01T12:00:00.000000001Z"``.
    """
    sec, frac = divmod(int(ns), 1_000_000_000)
    return datetime.fromtimestamp(sec, UTC).strftime("%Y-%m-%dT%H:%M:%S") + f".{frac:09d}Z"


@dataclass(frozen=True)
class Timing:
    """When the messages (or rows) of a series were logged.

    Attributes
    ----------
    count : int
        Number of messages or rows with a time.
    start_ns, end_ns : int or None
        First and last message time, ns since the epoch (None for tables and
        without messages).
    span_s, rate_hz, jitter_s : float or None
        See the module docstring; None when there are fewer than 2 times.
    """

    count: int
    start_ns: int | None = None
    end_ns: int | None = None
    span_s: float | None = None
    rate_hz: float | None = None
    jitter_s: float | None = None

    @classmethod
    def of_seconds(cls, seconds: np.ndarray) -> Timing:
        """Timing of a table's times in seconds, in row order (NaN left out)."""
        seconds = seconds[np.isfinite(seconds)]
        if seconds.size < 2:
            return cls(int(seconds.size))
        steps = np.diff(seconds)
        span = float(seconds[-1] - seconds[0])
        rate = (seconds.size - 1) / span if span > 0 else None
        jitter = float(np.std(steps))
        # Decimal times (0.001 * k printed and read back) do not subtract exactly:
        # noise at the float rounding level is no jitter.
        if jitter <= 1e-9 * float(np.median(np.abs(steps))):
            jitter = 0.0
        return cls(int(seconds.size), span_s=span, rate_hz=rate, jitter_s=jitter)

    @classmethod
    def of_ns(cls, log_ns: np.ndarray) -> Timing:
        """Timing of integer ns epoch times (sorted here: storage order may differ)."""
        if log_ns.size == 0:
            return cls(0)
        log_ns = np.sort(log_ns)
        first, last = int(log_ns[0]), int(log_ns[-1])
        if log_ns.size < 2:
            return cls(1, first, last)
        # Integer steps first: float epoch ns would lose the sub-µs digits, and a
        # perfectly regular log then has a jitter of exactly 0, not rounding noise.
        steps = np.diff(log_ns)
        span = (last - first) / 1e9
        rate = (log_ns.size - 1) / span if span > 0 else None
        jitter = float(np.std(steps - int(np.median(steps)))) / 1e9
        return cls(int(log_ns.size), first, last, span, rate, jitter)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able: finite floats or None."""
        return {
            "start_utc": _iso(self.start_ns),
            "span_s": _finite(self.span_s),
            "rate_hz": _finite(self.rate_hz),
            "jitter_s": _finite(self.jitter_s),
        }


@dataclass(frozen=True)
class FieldInfo:
    """One numeric field of a topic.

    Attributes
    ----------
    path : str
        What to write after the topic in ``--signal /topic.path``.
    type : str
        ROS primitive type (``float64``, ...) or, for decoded MCAP messages,
        the Python type of the value in the first message.
    length : int or None
        None for a scalar; for an array, its length in the first message (or
        its fixed size); -1 when unknown (a topic without messages).
    """

    path: str
    type: str
    length: int | None = None

    def shown(self) -> str:
        """``path``, or ``path[n]`` for an array (``path[]`` when the length is unknown)."""
        if self.length is None:
            return self.path
        return f"{self.path}[{self.length if self.length >= 0 else ''}]"


@dataclass(frozen=True)
class TopicInfo:
    """One topic of a bag or MCAP file.

    Attributes
    ----------
    name, type : str
        Topic name and message type (schema name for decoded MCAP).
    timing : Timing
        Count and log times of the messages read.
    fields : tuple of FieldInfo
        Numeric fields, in declaration order.
    declared_count : int or None
        The count the log's index or metadata declares (None when it has none).
    """

    name: str
    type: str
    timing: Timing
    fields: tuple[FieldInfo, ...]
    declared_count: int | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-able description of the topic."""
        return {
            "name": self.name,
            "type": self.type,
            "message_count": self.timing.count,
            "declared_count": self.declared_count,
            **self.timing.to_dict(),
            "fields": [{"path": f.path, "type": f.type, "length": f.length} for f in self.fields],
        }


@dataclass(frozen=True)
class ColumnInfo:
    """One column of a table.

    Attributes
    ----------
    name, dtype : str
        Column name and pandas dtype.
    numeric : bool
        Numbers (not text, dates or true/false).
    is_time : bool
        The column ``analyze`` takes as the time when ``--time`` is not given.
    """

    name: str
    dtype: str
    numeric: bool
    is_time: bool = False


@dataclass(frozen=True)
class LogInventory:
    """What a log holds.

    Attributes
    ----------
    source : str
        The path as given.
    format : str
        Reader name: ``rosbag1``, ``rosbag2``, ``mcap``, ``csv``, ``parquet``.
    topics : tuple of TopicInfo
        For message logs, sorted by name; empty for tables.
    columns : tuple of ColumnInfo
        For tables; empty for message logs.
    timing : Timing or None
        For a table, of its time column; None without one or for message logs.
    rows : int or None
        For tables.
    time_column : str or None
        For tables: the time column found by name.
    notes : tuple of str
        How the log was read (fallbacks, guesses).
    """

    source: str
    format: str
    topics: tuple[TopicInfo, ...] = ()
    columns: tuple[ColumnInfo, ...] = ()
    timing: Timing | None = None
    rows: int | None = None
    time_column: str | None = None
    notes: tuple[str, ...] = field(default_factory=tuple)

    @classmethod
    def of_table(cls, frame: pd.DataFrame, source: str, fmt: str) -> LogInventory:
        """The inventory of a table: its columns, rows and the time column found by name."""
        names = [str(c) for c in frame.columns]
        try:
            _, time_name = header_columns(names, SignalRequest(), source=source, naming=LOG_NAMING)
        except InputError:
            time_name = None
        notes: list[str] = []
        timing = None
        if time_name is not None and len(frame):
            try:
                seconds, _unit, note = parse_time_unit(
                    frame[time_name], name=time_name, strict=False, naming=LOG_NAMING
                )
                timing = Timing.of_seconds(np.asarray(seconds, dtype=np.float64))
                if note:
                    notes.append(note)
            except VibtoolError as exc:
                notes.append(f"time column {time_name!r} could not be read: {exc}")
        columns = tuple(
            ColumnInfo(str(c), str(frame[c].dtype), _numeric(frame[c]), str(c) == time_name)
            for c in frame.columns
        )
        if time_name is None:
            # A note, not an error, and shown as is (not spelled), so it names the flags.
            notes.append("no time column found by name; pass --time NAME or --rate HZ to analyze")
        return cls(
            source,
            fmt,
            columns=columns,
            timing=timing,
            rows=len(frame),
            time_column=time_name,
            notes=tuple(notes),
        )

    @property
    def is_table(self) -> bool:
        """True for CSV and Parquet."""
        return self.rows is not None

    def to_dict(self) -> dict[str, Any]:
        """JSON-able (finite floats only; None where a value is not defined)."""
        out: dict[str, Any] = {"source": self.source, "format": self.format}
        if self.is_table:
            out["rows"] = self.rows
            out["time_column"] = self.time_column
            out.update((self.timing or Timing(0)).to_dict())
            out["columns"] = [
                {"name": c.name, "dtype": c.dtype, "numeric": c.numeric, "time": c.is_time}
                for c in self.columns
            ]
        else:
            out["message_count"] = sum(t.timing.count for t in self.topics)
            starts = [t.timing.start_ns for t in self.topics if t.timing.start_ns is not None]
            ends = [t.timing.end_ns for t in self.topics if t.timing.end_ns is not None]
            out["start_utc"] = _iso(min(starts)) if starts else None
            out["span_s"] = (max(ends) - min(starts)) / 1e9 if starts else None
            out["topics"] = [t.to_dict() for t in self.topics]
        out["notes"] = list(self.notes)
        return out


def _finite(value: float | None) -> float | None:
    return value if value is not None and math.isfinite(value) else None


def _iso(ns: int | None) -> str | None:
    return None if ns is None else iso_utc(ns)


def _numeric(column: pd.Series) -> bool:
    import pandas as pd

    types = pd.api.types
    return bool(types.is_numeric_dtype(column) and not types.is_bool_dtype(column))
