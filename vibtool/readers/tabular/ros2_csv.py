"""``ros2 topic echo --csv`` output: one message a line, no header (``--ros2-csv TYPE``).

ros2cli writes each message as its fields in declaration order, nested
messages flattened, each array or sequence inline with its elements
comma-separated, strings unquoted, numbers as Python's ``str()``. Nothing is
quoted or named, so the columns come from the type definition
(:mod:`vibtool.readers.messages.rosmsg`), and where a message has sequences the number
of fields varies from line to line.

How a line is split into the type's fields is :mod:`vibtool.readers.tabular.ros2_layout`'s
concern (:func:`~vibtool.readers.tabular.ros2_layout.layout`).

Times are ``header.stamp`` (``sec`` and ``nanosec``, exact integer nanoseconds)
in seconds since the first message, whose absolute time a note gives in UTC;
a type without a header needs ``--rate``. The offline reader and the stream
(:class:`Ros2CsvStream`) parse lines with the same :class:`Ros2CsvParser` and
check samples with the same :class:`~vibtool.series.builder.SampleBuilder`, so they
give the same samples, notes and errors (rows count non-blank lines from 1).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import replace
from datetime import UTC, datetime
from typing import TYPE_CHECKING, BinaryIO

import numpy as np

from ...errors import DataError, InputError, arg, quote
from ...series.builder import SampleBuilder
from ...series.request import Signal, SignalRequest
from ...series.whole import signal_from_frame
from ..messages.rosmsg import (
    NameKey,
    format_field_path,
    has_header,
    leaf_fields,
    numeric_paths,
    parse_field_path,
    resolve_path,
    typestore_for,
)
from .decoding import MAX_CELL_BYTES, cell_error, decode, decode_log
from .line_input import LineInput
from .ros2_layout import Layout, layout, message_tree, token_kind, token_value

if TYPE_CHECKING:
    import pandas as pd
    from rosbags.typesys.store import Typestore

__all__ = [
    "TIME_NAME",
    "Ros2CsvParser",
    "Ros2CsvStream",
    "read_ros2_csv",
    "read_ros2_csv_signals",
]

#: The name of the time column: seconds since the first message's header stamp.
TIME_NAME = "header.stamp"
_STAMP = ("header.stamp.sec", "header.stamp.nanosec")
# Layouts kept per line shape (the token classes of a line), of shapes up to this long.
_CACHE_SIZE = 4096
_CACHE_SHAPE = 4096
# builtin_interfaces/msg/Time: sec is an int32, nanosec a uint32.
_SEC_RANGE = (-(2**31), 2**31)
_NANOSEC_RANGE = (0, 2**32)


def _msgtype(name: str) -> str:
    """``pkg/msg/Type``; ``pkg/Type`` (ROS 1 style) is taken as that."""
    parts = name.strip().split("/")
    return f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 else name.strip()


def _iso(ns: int) -> str:
    """Nanoseconds since the epoch as ISO 8601 UTC, to the nanosecond."""
    sec, frac = divmod(ns, 10**9)
    return datetime.fromtimestamp(sec, UTC).strftime("%Y-%m-%dT%H:%M:%S") + f".{frac:09d}Z"


class Ros2CsvParser:
    """Lines of ``ros2 topic echo --csv`` output into ``(time, value)`` rows.

    Parameters
    ----------
    request : SignalRequest
        ``ros2_csv`` is the type; ``signal`` a field path such as
        ``wrench.force.x``, ``position[2]`` or ``position[elbow_joint]``; ``rate``
        for types without a header.
    source : str
        Name for messages.

    Attributes
    ----------
    signal_name : str
        The field path read.
    time_name : str or None
        :data:`TIME_NAME`, or None when times come from ``rate``.
    request : SignalRequest
        What the sample checks get: the two columns of :meth:`frame`, times in s.

    Raises
    ------
    InputError
        On an unknown type, a field that is not one number, ``time`` or
        ``time_source='log'``, or a type without a header and no ``rate``.
    """

    def __init__(self, request: SignalRequest, *, source: str) -> None:
        assert request.ros2_csv is not None
        self.source = source
        self.msgtype = _msgtype(request.ros2_csv)
        typestore = typestore_for(request.ros_distro)
        try:
            leaves = leaf_fields(self.msgtype, typestore)
        except InputError as exc:
            raise InputError(f"{arg('ros2_csv')}: {Exception.__str__(exc)}") from None
        self._tree = message_tree(leaves, typestore)
        self._types = {leaf.path: leaf.type for leaf in leaves}
        self._check_time(request, has_header(self.msgtype, typestore))
        self.time_name = None if request.rate is not None else TIME_NAME
        self._path = self._signal_path(request, typestore)
        self.signal_name = format_field_path(self._path)
        self.request = replace(
            request, signal=self.signal_name, time=self.time_name, time_unit="s", ros2_csv=None
        )
        self.rows = 0
        self._origin: int | None = None
        self._layouts: dict[str, Layout] = {}

    def _check_time(self, request: SignalRequest, header: bool) -> None:
        kind = f"ros2 topic echo --csv of {self.msgtype}"
        if request.time is not None:
            raise InputError(
                f"{arg('time')} does not apply to {kind}: times are its header stamps (or pass "
                f"{arg('rate', 'HZ')})"
            )
        if request.time_source == "log":
            raise InputError(
                f"{kind} has no log times, only header stamps; pass "
                f"{arg('time_source', 'header')} (or auto), or {arg('rate', 'HZ')}"
            )
        if not header and request.rate is None:
            raise InputError(
                f"{self.msgtype} has no header stamp, so {kind} has no times; "
                f"pass {arg('rate', 'HZ')} (the rate it was published at)"
            )

    def _signal_path(self, request: SignalRequest, typestore: Typestore) -> tuple:
        topic = f"{self.source} as {arg('ros2_csv')}"
        if request.signal is not None:
            path = parse_field_path(request.signal)
            resolve_path(self.msgtype, path, typestore, topic=topic)
            return path
        numbers = [p for p in numeric_paths(self.msgtype, typestore) if not p.startswith("header.")]
        if len(numbers) == 1 and not numbers[0].endswith("]"):
            return parse_field_path(numbers[0])
        raise InputError(
            f"{self.source}: choose the field of {self.msgtype} to analyse with {arg('signal')}, "
            f"e.g. {arg('signal', numbers[0] if numbers else 'FIELD')}; its numeric fields are: "
            f"{', '.join(numbers) or '(none)'}"
        )

    @property
    def start_note(self) -> list[str]:
        """The note giving the absolute time of the first message (once one was read)."""
        if self._origin is None or self.time_name is None:
            return []
        return [
            f"times are header.stamp in seconds since the first message, stamped "
            f"{_iso(self._origin)} ({self._origin} ns since the epoch)"
        ]

    def parse(self, text: str) -> tuple[dict[str, np.ndarray], InputError | DataError | None]:
        """Columns for the complete lines of ``text``, and the error of the first bad one.

        The columns hold the lines before that error, so a caller can check
        them (an earlier bad sample is reported first) before raising it.
        """
        times: list[float] = []
        values: list[float] = []
        error = None
        for line in text.split("\n"):
            line = line.rstrip("\r")
            if not line.strip(" \t"):
                continue
            self.rows += 1
            try:
                t, y = self._line(line)
            except (InputError, DataError) as exc:
                error = exc
                break
            times.append(t)
            values.append(y)
        columns = {self.signal_name: np.array(values, dtype=np.float64)}
        if self.time_name is not None:
            columns = {self.time_name: np.array(times, dtype=np.float64), **columns}
        return columns, error

    def _line(self, line: str) -> tuple[float, float]:
        tokens = line.split(",")
        if len(line) > MAX_CELL_BYTES:
            longest = max(tokens, key=len)
            size = len(longest.encode("utf-8", "surrogatepass"))
            if size > MAX_CELL_BYTES:
                raise cell_error(self.source, f"row {self.rows}", longest, size)
        kinds = "".join(token_kind(t) for t in tokens)
        found = self._layouts.get(kinds)
        if found is None:
            found = layout(
                self._tree, kinds, msgtype=self.msgtype, source=self.source, row=self.rows
            )
            if len(self._layouts) < _CACHE_SIZE and len(kinds) <= _CACHE_SHAPE:
                self._layouts[kinds] = found
        return self._time(tokens, found), self._value(tokens, found)

    def _time(self, tokens: list[str], found: Layout) -> float:
        if self.time_name is None:
            return float("nan")
        sec_text, nanosec_text = (tokens[found.slots[name]] for name in _STAMP)
        # Lengths first: int() of a long run of digits is slow, and no int32 is long.
        sec = int(sec_text) if len(sec_text) <= 12 else _SEC_RANGE[1]
        nanosec = int(nanosec_text) if len(nanosec_text) <= 12 else _NANOSEC_RANGE[1]
        if not (
            _SEC_RANGE[0] <= sec < _SEC_RANGE[1]
            and _NANOSEC_RANGE[0] <= nanosec < _NANOSEC_RANGE[1]
        ):
            raise DataError(
                f"{self.source}: row {self.rows}: header.stamp is sec {quote(sec_text)}, nanosec "
                f"{quote(nanosec_text)}, not a ROS 2 time (sec is an int32, nanosec a uint32); "
                f"check the type passed to {arg('ros2_csv')}"
            )
        ns = sec * 10**9 + nanosec
        if self._origin is None:
            self._origin = ns
        return (ns - self._origin) / 10**9  # exact integers, one rounding

    def _value(self, tokens: list[str], found: Layout) -> float:
        *fields, last = self._path
        if isinstance(last, NameKey):
            holder = ".".join([str(f) for f in fields[:-1]] + ["name"])
            names = _elements(tokens, found, holder)
            if last.name not in names:
                listed = ", ".join(names[:20]) + (", ..." if len(names) > 20 else "")
                listed = listed if len(listed) <= 200 else listed[:199] + "…"
                raise DataError(
                    f"{self.source}: row {self.rows}: {quote(last.name)} is not in {holder} "
                    f"({listed or 'empty'}); choose a joint that is"
                )
            last = names.index(last.name)
        key = format_field_path((*fields, last))
        if key not in found.slots:
            array = format_field_path(tuple(fields))
            count = len(_elements(tokens, found, array))
            raise DataError(
                f"{self.source}: row {self.rows}: {array} has {count} elements here, so "
                f"{self.signal_name} does not exist; choose an index below {count}"
            )
        base = format_field_path(tuple(f for f in self._path if isinstance(f, str)))
        return token_value(tokens[found.slots[key]], self._types[base])


def _elements(tokens: list[str], found: Layout, path: str) -> list[str]:
    """The tokens of array ``path`` in this line."""
    out: list[str] = []
    while f"{path}[{len(out)}]" in found.slots:
        out.append(tokens[found.slots[f"{path}[{len(out)}]"]])
    return out


def _frame(columns: dict[str, np.ndarray]) -> pd.DataFrame:
    import pandas as pd

    return pd.DataFrame(columns)


def _with_notes(signal: Signal, notes: list[str]) -> Signal:
    return replace(signal, notes=(*notes, *signal.notes)) if notes else signal


def read_ros2_csv(data: bytes, request: SignalRequest, *, source: str) -> Signal:
    """Read a whole ``ros2 topic echo --csv`` log (see the module).

    Parameters
    ----------
    data : bytes
        The whole log.
    request : SignalRequest
        ``ros2_csv`` is the message type, ``signal`` the field (see
        :class:`Ros2CsvParser`).
    source : str
        Name for messages.

    Returns
    -------
    Signal

    Raises
    ------
    InputError
        As :class:`Ros2CsvParser`, on no lines, or on a line that does not fit the type.
    DataError
        As :func:`~vibtool.series.whole.signal_from_frame`.
    """
    return _read_text(decode_log(data, source=source), request, source=source)


def read_ros2_csv_signals(
    data: bytes, requests: Sequence[SignalRequest], *, source: str
) -> list[Signal]:
    """Several fields of one ``ros2 topic echo --csv`` log, decoded once.

    Parameters
    ----------
    data : bytes
        The whole log.
    requests : sequence of SignalRequest
        One per field (they differ only in ``signal``).
    source : str
        Name for messages.

    Returns
    -------
    list of Signal
        Each as :func:`read_ros2_csv` gives it alone.

    Raises
    ------
    InputError, DataError
        As :func:`read_ros2_csv`, for the first field that cannot be read.
    """
    if not requests:
        return []
    text = decode_log(data, source=source)
    return [_read_text(text, request, source=source) for request in requests]


def _read_text(text: str, request: SignalRequest, *, source: str) -> Signal:
    parser = Ros2CsvParser(request, source=source)
    columns, error = parser.parse(text)
    if error is not None:
        # Samples before the bad line may hold an earlier error: it wins, as in a stream.
        SampleBuilder(parser.request, source=source).add_frame(_frame(columns))
        raise error
    if not parser.rows:
        raise InputError(f"{source} has no lines: pipe 'ros2 topic echo --csv TOPIC' in")
    signal = signal_from_frame(_frame(columns), parser.request, source=source)
    return _with_notes(signal, parser.start_note)


class Ros2CsvStream(LineInput):
    """``ros2 topic echo --csv`` from a byte stream, chunk by chunk (``--stream``).

    The same interface as :class:`~vibtool.readers.tabular.csv_stream.CsvStream`: the
    samples, notes and errors are those of :func:`read_ros2_csv`.

    Raises
    ------
    InputError
        As :class:`Ros2CsvParser`; ``nan='interpolate'`` needs the whole log.
    """

    def __init__(self, raw: BinaryIO, request: SignalRequest, *, source: str = "<stdin>") -> None:
        if request.nan == "interpolate":
            raise InputError(
                f"{arg('nan', 'interpolate')} needs the whole log; use {arg('nan', 'drop')} "
                f"with {arg('stream', True)}"
            )
        super().__init__(raw, source=source)
        self.source = source
        self._parser = Ros2CsvParser(request, source=source)
        self._builder = SampleBuilder(self._parser.request, source=source)
        self.signal_name = self._parser.signal_name
        self.time_name = self._parser.time_name

    @property
    def notes(self) -> list[str]:
        """How the data were read, as the offline reader says it."""
        return [*self._parser.start_note, *self._builder.notes]

    def chunks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Yield ``(t, y)`` float64 arrays, one per block of complete lines.

        Raises
        ------
        InputError, DataError
            As the offline reader would for the same lines, when the stream reaches them.
        """
        while True:
            block = self._take_lines()
            if block:
                columns, error = self._parser.parse(decode(block))
                if len(next(iter(columns.values()))):
                    s = self._builder.add_frame(_frame(columns))
                    yield s.t, s.y
                if error is not None:
                    raise error
            if self._eof and not self._buf:
                break
            self._fill()
        if not self._parser.rows:
            raise InputError(f"{self.source} has no lines: pipe 'ros2 topic echo --csv TOPIC' in")
        self._builder.check_length()
