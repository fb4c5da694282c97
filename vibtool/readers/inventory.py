"""What a log holds, to choose ``--signal``: the library side of ``vibtool topics``.

For bags and MCAP, each topic with its type, message count, time span, mean
rate, jitter and numeric field paths; for CSV and Parquet, the columns with
their types, the row count and the rate of the time column.

Units are in the key names: ``span_s`` (seconds from the first to the last
message or row), ``rate_hz`` (mean rate: intervals per second, ``(n - 1) /
span_s``), ``jitter_s`` (standard deviation of the intervals between
consecutive messages or rows, in seconds). Message times are log times (when
the recorder got each message), so listing a log deserialises only the first
message of each topic. ``start_utc`` is ISO 8601 UTC.
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError, VibtoolError
from ..outputs.progress import Progress

if TYPE_CHECKING:
    import pandas as pd
    from rosbags.highlevel import AnyReader

__all__ = [
    "ColumnInfo",
    "FieldInfo",
    "LogInventory",
    "Timing",
    "TopicInfo",
    "format_inventory",
    "inventory",
]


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
    if ns is None:
        return None
    from ._messages import iso_utc

    return iso_utc(ns)


# --------------------------------------------------------------------------- entry


def inventory(source: str | Path, *, ros_distro: str | None = None) -> LogInventory:
    """List what the log ``source`` holds (``"-"``: a CSV on standard input).

    Parameters
    ----------
    source : str or Path
        A bag (ROS 1 file, ROS 2 folder or ``.db3``), an MCAP, CSV or Parquet file.
    ros_distro : str, optional
        For bags without type definitions: the distribution whose types to assume.

    Returns
    -------
    LogInventory

    Raises
    ------
    InputError
        If the log is missing, damaged or of unknown format.
    """
    from . import format_of
    from .rosbag2 import storage_files

    name = str(source)
    fmt = format_of(source)
    if fmt in ("rosbag1", "rosbag2"):
        path = Path(source)
        storage = storage_files(path) if fmt == "rosbag2" else None
        return _rosbags_inventory(path, fmt, storage, ros_distro)
    if fmt == "mcap":
        return _mcap_inventory(Path(source), ros_distro)
    return _table_inventory(source, name, fmt)


# --------------------------------------------------------------------------- bags


def _rosbags_inventory(
    path: Path, fmt: str, storage: list[Path] | None, ros_distro: str | None
) -> LogInventory:
    from . import _messages as msgs

    source = str(path)
    paths = msgs.folder_or_storage([path], storage, source)
    with msgs.open_rosbags(paths, source, ros_distro) as reader:
        topics = _rosbags_topics(reader, source, ros_distro)
        notes = [n for n in [msgs.types_note(reader, ros_distro)] if n]
    short = [t for t in topics if t.declared_count and t.timing.count < t.declared_count]
    if short and storage and path.is_dir():
        # metadata.yaml disagrees with the storage (QoS, file list): read the storage itself.
        with msgs.open_rosbags(storage, source, ros_distro) as reader:
            direct = {t.name: t for t in _rosbags_topics(reader, source, ros_distro)}
        names = ", ".join(p.name for p in storage)
        notes.append(
            f"reading the folder gave fewer messages than metadata.yaml declares on "
            f"{', '.join(t.name for t in short)} (its QoS or file list disagrees with the "
            f"storage); counted {names} directly instead"
        )
        topics = [_keep_declared(direct.get(t.name, t), t) if t in short else t for t in topics]
    for topic in topics:
        if topic.declared_count is not None and topic.timing.count != topic.declared_count:
            notes.append(
                f"{topic.name}: {topic.declared_count} messages declared, {topic.timing.count} read"
            )
    return LogInventory(source, fmt, tuple(topics), notes=tuple(notes))


def _keep_declared(direct: TopicInfo, declared: TopicInfo) -> TopicInfo:
    return TopicInfo(
        direct.name, direct.type, direct.timing, direct.fields, declared.declared_count
    )


def _rosbags_topics(reader: AnyReader, source: str, ros_distro: str | None) -> list[TopicInfo]:
    """One pass over every message: log times per topic, the first message of each decoded."""
    from . import _messages as msgs

    infos = reader.topics
    times: dict[str, array] = {name: array("q") for name in infos}
    first: dict[str, bytes] = {}
    done = 0
    with Progress(f"listing {source}", reader.message_count) as progress:
        try:
            for conn, log_ns, raw in reader.messages():
                done += 1
                times[conn.topic].append(log_ns)
                first.setdefault(conn.topic, raw)
                progress.update()
        except VibtoolError:
            raise
        except Exception as exc:  # damaged chunk mid-file: never a silent partial count
            raise msgs.damaged(source, exc, done) from exc
    topics = []
    for name, info in sorted(infos.items()):
        msgtype = info.msgtype or "(several types)"
        fields = _rosbags_fields(reader, msgtype, first.get(name), source, ros_distro)
        timing = Timing.of_ns(np.frombuffer(times[name], dtype=np.int64))
        topics.append(TopicInfo(name, msgtype, timing, fields, info.msgcount))
    return topics


def _rosbags_fields(
    reader: AnyReader, msgtype: str, raw: bytes | None, source: str, ros_distro: str | None
) -> tuple[FieldInfo, ...]:
    from . import _messages as msgs
    from .rosmsg import field_value, leaf_fields

    decoder = msgs.Decoder(reader, msgtype, ros_distro, source)
    message = None
    if raw is not None:
        try:
            message = decoder(raw, 1)
        except InputError:
            message = None  # listed from the type alone; reading it will say what is wrong
    try:
        # The decoder's store: the distribution's when the stored definition was truncated.
        leaves = [leaf for leaf in leaf_fields(msgtype, decoder.typestore) if leaf.numeric]
    except InputError:
        return ()
    out = []
    for leaf in leaves:
        length = leaf.count
        if length == -1 and message is not None:
            try:
                length = len(field_value(message, tuple(leaf.path.split("."))))
            except (AttributeError, TypeError, LookupError):
                length = -1
        out.append(FieldInfo(leaf.path, leaf.type, length))
    return tuple(out)


# --------------------------------------------------------------------------- mcap


def _mcap_inventory(path: Path, ros_distro: str | None) -> LogInventory:
    from .mcap import mcap_info

    info = mcap_info(path)
    if info.all_cdr:
        inv = _rosbags_inventory(path, "mcap", [path], ros_distro)
        return inv
    times, firsts = _mcap_pass(path, list(info.topics))
    topics = []
    for name, msgtype in sorted(info.topics.items()):
        timing = Timing.of_ns(np.frombuffer(times[name], dtype=np.int64))
        declared = info.counts.get(name) if info.counts is not None else None
        topics.append(TopicInfo(name, msgtype, timing, _decoded_fields(firsts.get(name)), declared))
    notes = (
        []
        if info.counts is not None
        else [f"{path} has no Statistics record; counts are of the messages read"]
    )
    return LogInventory(str(path), "mcap", tuple(topics), notes=tuple(notes))


def _mcap_pass(path: Path, topics: list[str]) -> tuple[dict[str, array], dict[str, Any]]:
    """Log times of every message; the first message of each topic decoded."""
    from mcap.reader import make_reader

    from . import _messages as msgs

    times = {name: array("q") for name in topics}
    firsts: dict[str, Any] = {}
    done = 0
    with path.open("rb") as handle:
        reader = make_reader(handle)
        try:
            for schema, channel, message in reader.iter_messages():
                done += 1
                times[channel.topic].append(message.log_time)
                if channel.topic not in firsts:
                    firsts[channel.topic] = _decode_first(schema, channel, message.data)
        except VibtoolError:
            raise
        except Exception as exc:  # damaged chunk: never a silent partial count
            raise msgs.damaged(str(path), exc, done) from exc
    return times, firsts


def _decode_first(schema: Any, channel: Any, data: bytes) -> Any:
    from .mcap import decoder_factories

    for factory in decoder_factories():
        decode = factory.decoder_for(channel.message_encoding, schema)
        if decode is not None:
            try:
                return decode(data)
            except Exception:  # listed without fields; reading the topic says what is wrong
                return None
    return None


def _decoded_fields(message: Any) -> tuple[FieldInfo, ...]:
    from .mcap import decoded_leaves, decoded_value
    from .rosmsg import parse_field_path

    if message is None:
        return ()
    out = []
    for path, length in decoded_leaves(message):
        value = decoded_value(message, parse_field_path(path))
        sample = value[0] if length is not None else value
        kind = (
            "bool"
            if isinstance(sample, bool | np.bool_)
            else ("int" if isinstance(sample, int | np.integer) else "float")
        )
        out.append(FieldInfo(path, kind, length))
    return tuple(out)


# --------------------------------------------------------------------------- tables


def _table_inventory(source: str | Path, name: str, fmt: str) -> LogInventory:
    from ..series.timeseries import SignalRequest, header_columns, parse_time_unit
    from . import read_table

    frame = read_table(source)
    names = [str(c) for c in frame.columns]
    try:
        _, time_name = header_columns(names, SignalRequest(), source=name)
    except InputError:
        time_name = None
    notes: list[str] = []
    timing = None
    if time_name is not None and len(frame):
        try:
            seconds, _unit, note = parse_time_unit(frame[time_name], name=time_name, strict=False)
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
        notes.append("no time column found by name; pass --time NAME or --rate HZ to analyze")
    return LogInventory(
        name,
        fmt,
        columns=columns,
        timing=timing,
        rows=len(frame),
        time_column=time_name,
        notes=tuple(notes),
    )


def _numeric(column: pd.Series) -> bool:
    import pandas as pd

    types = pd.api.types
    return bool(types.is_numeric_dtype(column) and not types.is_bool_dtype(column))


# --------------------------------------------------------------------------- text


def _num(value: float | None, digits: int = 4) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}g}"


def _table(rows: list[list[str]], right: set[int]) -> Iterator[str]:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    for row in rows:
        cells = [
            c.rjust(w) if i in right else c.ljust(w) for i, (c, w) in enumerate(zip(row, widths))
        ]
        yield "  ".join(cells).rstrip()


def format_inventory(inv: LogInventory) -> str:
    """The text ``vibtool topics`` prints: a table, then each topic's numeric fields.

    Returns
    -------
    str
        Lines ending in a newline.
    """
    lines = _table_text(inv) if inv.is_table else _topics_text(inv)
    lines += [f"note: {n}" for n in inv.notes]
    return "\n".join(lines) + "\n"


def _topics_text(inv: LogInventory) -> list[str]:
    whole = inv.to_dict()
    head = (
        f"{inv.source}: {inv.format}, {len(inv.topics)} topics, {whole['message_count']} messages"
    )
    if whole["start_utc"] is not None:
        head += f", span {_num(whole['span_s'], 6)} s from {whole['start_utc']}"
    lines = [head, ""]
    if not inv.topics:
        return lines[:1]
    rows = [["topic", "type", "messages", "span (s)", "rate (Hz)", "jitter (s)"]]
    for t in inv.topics:
        rows.append(
            [
                t.name,
                t.type,
                str(t.timing.count),
                _num(t.timing.span_s, 6),
                _num(t.timing.rate_hz),
                _num(t.timing.jitter_s, 3),
            ]
        )
    lines += _table(rows, {2, 3, 4, 5})
    lines += ["", "numeric fields (--signal /topic.field):"]
    for t in inv.topics:
        shown = ", ".join(f.shown() for f in t.fields) or "(none)"
        lines.append(f"  {t.name}: {shown}")
    return lines


def _table_text(inv: LogInventory) -> list[str]:
    timing = inv.timing or Timing(0)
    head = f"{inv.source}: {inv.format}, {inv.rows} rows, {len(inv.columns)} columns"
    if inv.time_column is not None:
        head += (
            f"; time column {inv.time_column!r}: span {_num(timing.span_s, 6)} s, "
            f"rate {_num(timing.rate_hz)} Hz, jitter {_num(timing.jitter_s, 3)} s"
        )
    rows = [["column", "type", ""]]
    for c in inv.columns:
        rows.append(
            [c.name, c.dtype, "time" if c.is_time else ("" if c.numeric else "not numeric")]
        )
    return [head, "", *_table(rows, set())]
