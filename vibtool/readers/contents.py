"""What a log holds, to choose ``--signal``: the records ``vibtool topics`` shows."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError, VibtoolError
from ..series.clock import TableClock, start_utc
from ..series.columns import LOG_NAMING, header_columns, number_columns, present
from ..series.request import SignalRequest
from ..series.sampling import sample_rate

if TYPE_CHECKING:
    import pandas as pd


@dataclass(frozen=True)
class Timing:
    """When the messages (or rows) of a series were logged, and the samples ``analyze`` reads."""

    count: int
    start_ns: int | None = None
    end_ns: int | None = None
    span_s: float | None = None
    rate_hz: float | None = None
    jitter_s: float | None = None
    samples: int | None = None
    mean_rate_hz: float | None = None

    @classmethod
    def of_seconds(cls, seconds: np.ndarray, start_ns: int | None = None) -> Timing:
        """Timing of a table's times in seconds, in row order (NaN left out)."""
        seconds = seconds[np.isfinite(seconds)]
        n = int(seconds.size)
        if n < 2:
            return cls(n, start_ns, start_ns, samples=n)
        steps = np.diff(seconds)
        span = float(seconds[-1] - seconds[0])
        jitter = float(np.std(steps))
        # Decimal times (0.001 * k printed and read back) do not subtract exactly:
        # noise at the float rounding level is no jitter.
        if jitter <= 1e-9 * float(np.median(np.abs(steps))):
            jitter = 0.0
        end = None if start_ns is None else start_ns + round(span * 1e9)
        mean = (n - 1) / span if span > 0 else None
        return cls(n, start_ns, end, span, sample_rate(seconds), jitter, n, mean)

    @classmethod
    def of_ns(cls, log_ns: np.ndarray) -> Timing:
        """Timing of integer ns epoch times (sorted here: storage order may differ)."""
        if log_ns.size == 0:
            return cls(0, samples=0)
        log_ns = np.sort(log_ns)
        count = int(log_ns.size)
        # One sample per log time, the last message of a burst (as analyze reads them).
        kept = log_ns[np.concatenate((log_ns[1:] != log_ns[:-1], [True]))]
        first, last = int(kept[0]), int(kept[-1])
        whole = (int(log_ns[-1]) - int(log_ns[0])) / 1e9
        mean = (count - 1) / whole if whole > 0 else None
        if kept.size < 2:
            return cls(count, first, last, samples=int(kept.size), mean_rate_hz=mean)
        # Integer steps first: float epoch ns would lose the sub-µs digits, and a
        # perfectly regular log then has a jitter of exactly 0, not rounding noise.
        steps = np.diff(kept)
        span = (last - first) / 1e9
        rate = sample_rate((kept - first) / 1e9)
        jitter = float(np.std(steps - int(np.median(steps)))) / 1e9
        return cls(count, first, last, span, rate, jitter, int(kept.size), mean)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able: finite floats or None."""
        floats = ("span_s", "rate_hz", "mean_rate_hz", "jitter_s")
        shown = {k: _finite(getattr(self, k)) for k in floats}
        return {"start_utc": start_utc(self.start_ns), "samples": self.samples, **shown}


@dataclass(frozen=True)
class FieldInfo:
    """One numeric field of a topic."""

    path: str
    type: str
    length: int | None = None
    names: tuple[str, ...] | None = None

    def shown(self) -> str:
        """``path``, or ``path[n]`` for an array (``path[]`` when the length is unknown)."""
        if self.length is None:
            return self.path
        return f"{self.path}[{self.length if self.length >= 0 else ''}]"

    def elements(self) -> list[str]:
        """What to write after the topic for each element: ``path[name]``, else ``path[i]``."""
        if self.length is None:
            return []
        if self.names is not None:
            return [f"{self.path}[{n}]" for n in self.names]
        return [f"{self.path}[{k}]" for k in range(max(self.length, 0))]

    def to_dict(self) -> dict[str, Any]:
        """JSON-able: path, type, length, and ``names`` where the elements have names."""
        out: dict[str, Any] = {"path": self.path, "type": self.type, "length": self.length}
        return out if self.names is None else {**out, "names": list(self.names)}


#: Characters a name cannot hold and still be read back in ``field[name]``.
_NOT_IN_NAMES = frozenset("[].*?")


def element_names(names: object, length: int | None) -> tuple[str, ...] | None:
    """The names of an array's elements, if they can name them in ``field[name]``."""
    if length is None or length <= 0 or isinstance(names, str | bytes):
        return None
    try:
        listed = list(names)  # type: ignore[call-overload]
    except TypeError:
        return None
    for name in listed:
        if not isinstance(name, str) or not name or name != name.strip() or name.isdigit():
            return None
        if _NOT_IN_NAMES & set(name):
            return None
    return tuple(listed) if len(listed) == length == len(set(listed)) else None


@dataclass(frozen=True)
class TopicInfo:
    """One topic of a bag or MCAP file."""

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
            "fields": [f.to_dict() for f in self.fields],
        }


@dataclass(frozen=True)
class ColumnInfo:
    """One column of a table."""

    name: str
    dtype: str
    numeric: bool
    is_time: bool = False
    timing: Timing | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-able description of the column."""
        out = {
            "name": self.name,
            "dtype": self.dtype,
            "numeric": self.numeric,
            "time": self.is_time,
        }
        return {**out, **(self.timing.to_dict() if self.timing is not None else {})}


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
    warnings : tuple of str
        What listing it warned of (a type definition that does not fit), to say once.
    """

    source: str
    format: str
    topics: tuple[TopicInfo, ...] = ()
    columns: tuple[ColumnInfo, ...] = ()
    timing: Timing | None = None
    rows: int | None = None
    time_column: str | None = None
    notes: tuple[str, ...] = field(default_factory=tuple)
    warnings: tuple[str, ...] = ()

    @classmethod
    def of_table(
        cls,
        frame: pd.DataFrame,
        source: str,
        fmt: str,
        *,
        request: SignalRequest | None = None,
        notes: Sequence[str] = (),
    ) -> LogInventory:
        """The inventory of a table: its columns, rows and the time column found by name."""
        request = request or SignalRequest()
        names = [str(c) for c in frame.columns]
        try:
            _, time_name = header_columns(names, request, source=source)
        except InputError:
            time_name = None
        found, timing, clock = list(notes), None, None
        if time_name is None:
            # A note, not an error, and shown as is (not spelled), so it names the flags.
            found.append("no time column found by name; pass --time NAME or --rate HZ to analyze")
        elif len(frame):
            try:
                clock = TableClock(time_name, request.time_unit)
                timing = Timing.of_seconds(clock.whole(frame[time_name]), clock.start_ns)
                found += [n for n in (clock.note, clock.start_note) if n]
            except VibtoolError as exc:
                clock = None
                found.append(f"time column {time_name!r} could not be read: {exc}")
        # a sparse table's column (PlotJuggler): the rows where it has a value are its samples
        sparse = clock if LOG_NAMING.sparse_rows(time_name) else None
        numeric = number_columns(frame)
        columns = []
        for c, name in zip(frame.columns, names):
            own = None
            if sparse is not None and name != time_name and name in numeric:
                times = TableClock(sparse.name, sparse.unit)  # the unit of all the times
                at = frame[sparse.name][present(frame[c])]
                own = Timing.of_seconds(times.whole(at), times.start_ns)
            is_time = name == time_name
            columns.append(ColumnInfo(name, str(frame[c].dtype), name in numeric, is_time, own))
        return cls(source, fmt, (), tuple(columns), timing, len(frame), time_name, tuple(found))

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
            out["columns"] = [c.to_dict() for c in self.columns]
        else:
            out["message_count"] = sum(t.timing.count for t in self.topics)
            starts = [t.timing.start_ns for t in self.topics if t.timing.start_ns is not None]
            ends = [t.timing.end_ns for t in self.topics if t.timing.end_ns is not None]
            out["start_utc"] = start_utc(min(starts)) if starts else None
            out["span_s"] = (max(ends) - min(starts)) / 1e9 if starts else None
            out["topics"] = [t.to_dict() for t in self.topics]
        out["notes"] = list(self.notes)
        return out


def _finite(value: float | None) -> float | None:
    return value if value is not None and math.isfinite(value) else None
