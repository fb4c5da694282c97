"""``ros2 topic echo --csv`` output: one message a line, no header (``--ros2-csv TYPE``).

Only types whose lines all have the same fields are read: no variable-length sequence
anywhere in the type (a fixed array is fine), so column k of every line is one field.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Sequence
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

import numpy as np

from ...errors import DataError, InputError, VibtoolError, arg, quote
from ...series.clock import iso_utc
from ...series.request import Signal, SignalRequest
from ...series.whole import SampleBuilder, signal_from_frame
from ..base import (
    BaseReader,
    SignalOutcome,
    attempt,
    read_bytes,
    source_name,
)
from ..messages.rosmsg import (
    NUMERIC_TYPES,
    cut_list,
    format_field_path,
    has_header,
    leaf_fields,
    numeric_paths,
    parse_field_path,
    resolve_path,
    typestore_for,
)
from .csv import data_lines, field_counts, parse_columns, typed
from .text import Dialect, LineInput, decode, decode_log

if TYPE_CHECKING:
    import pandas as pd
    from rosbags.typesys.store import Typestore

#: The name of the time column: seconds since the first message's header stamp.
TIME_NAME = "header.stamp"
_STAMP = re.compile(r"-?\d{1,10}")
_BOOLS = {"True": "1", "False": "0"}
_NO_LINES = "has no lines: pipe 'ros2 topic echo --csv TOPIC' in"


def _columns(msgtype: str, typestore: Typestore, prefix: str = "") -> list[tuple[str, str]]:
    """``(path, type)`` of each field of a line of ``msgtype`` (type ``[]``: variable length)."""
    out: list[tuple[str, str]] = []
    for leaf in leaf_fields(msgtype, typestore):
        path = prefix + leaf.path
        if leaf.count is None or leaf.count < 0:
            out.append((path + "[]" if leaf.count else path, "[]" if leaf.count else leaf.type))
        elif leaf.type in NUMERIC_TYPES | {"string", "wstring", "bounded_string"}:
            out += [(f"{path}[{k}]", leaf.type) for k in range(leaf.count)]
        else:
            for k in range(leaf.count):
                out += _columns(leaf.type, typestore, f"{path}[{k}].")
    return out


def _ints(cells: list[str]) -> np.ndarray:
    """A column of integers as int64; 2**40 (no int32, no uint32) where a cell is not one."""
    column = typed(cells, decimal_comma=False)
    if isinstance(column, np.ndarray) and column.dtype == np.int64:
        return column
    # The pattern first: int() of a long run of digits is slow, and no stamp is long.
    return np.array([int(c) if _STAMP.fullmatch(c) else 2**40 for c in cells], dtype=np.int64)


def _first(mask: np.ndarray) -> int:
    """The index of the first True of ``mask`` (its length if none)."""
    return int(np.argmax(mask)) if mask.any() else mask.size


class Ros2CsvParser:
    """Lines of ``ros2 topic echo --csv`` output into ``(time, value)`` columns."""

    def __init__(self, request: SignalRequest, *, source: str) -> None:
        assert request.ros2_csv is not None
        self.source = source
        parts = request.ros2_csv.strip().split("/")  # pkg/Type (ROS 1 style) is pkg/msg/Type
        self.msgtype = msgtype = (
            f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 else "/".join(parts)
        )
        typestore = typestore_for(request.ros_distro)
        try:
            columns = _columns(msgtype, typestore)
        except InputError as exc:
            raise InputError(f"{arg('ros2_csv')}: {exc.unspelled}") from None
        sequences = list(dict.fromkeys(path for path, type_ in columns if type_ == "[]"))
        if sequences:
            raise InputError(
                f"{arg('ros2_csv')} reads only types whose lines have a fixed number of fields, "
                f"and {msgtype} has the variable-length {', '.join(sequences)}; record the "
                f"topic with 'ros2 bag record TOPIC' and analyze the bag instead"
            )
        kind = f"ros2 topic echo --csv of {msgtype}"
        if request.time is not None or request.time_source == "log":
            raise InputError(
                f"{kind} has no time column and no log times, only header stamps: pass neither "
                f"{arg('time')} nor {arg('time_source', 'log')} (or pass {arg('rate', 'HZ')})"
            )
        if not has_header(msgtype, typestore) and request.rate is None:
            raise InputError(
                f"{msgtype} has no header stamp, so {kind} has no times; "
                f"pass {arg('rate', 'HZ')} (the rate it was published at)"
            )
        self.time_name = None if request.rate is not None else TIME_NAME
        self.signal_name = self._signal(request, typestore)
        names = [path for path, _ in columns]
        self.dialect = Dialect(",", tuple(names), True)
        self._at = names.index(self.signal_name)
        self._type = columns[self._at][1]
        stamp = ("header.stamp.sec", "header.stamp.nanosec") if self.time_name else ()
        self._stamp = [names.index(name) for name in stamp]
        #: What the sample checks get: the two columns of the rows, times in s.
        self.request = replace(
            request, signal=self.signal_name, time=self.time_name, time_unit="s", ros2_csv=None
        )
        self.rows = 0
        self._origin: int | None = None
        self._check_type = f"check the type passed to {arg('ros2_csv')}"

    def _signal(self, request: SignalRequest, typestore: Typestore) -> str:
        if request.signal is not None:
            path = parse_field_path(request.signal)
            topic = f"{self.source} as {arg('ros2_csv')}"
            leaf = resolve_path(self.msgtype, path, typestore, topic=topic)
            n = leaf.count
            if n is not None and not (isinstance(path[-1], int) and path[-1] < n):
                raise InputError(
                    f"{leaf.path} of {self.msgtype} has {n} elements, so "
                    f"{format_field_path(path)} does not exist; choose an index below {n}"
                )
            return format_field_path(path)
        numbers = [p for p in numeric_paths(self.msgtype, typestore) if not p.startswith("header.")]
        if len(numbers) == 1 and not numbers[0].endswith("]"):
            return numbers[0]
        raise InputError(
            f"{self.source}: choose the field of {self.msgtype} to analyse with {arg('signal')}, "
            f"e.g. {arg('signal', numbers[0] if numbers else 'FIELD')}; its numeric fields are: "
            f"{', '.join(numbers) or '(none)'}"
        )

    def notes(self) -> list[str]:
        """The note giving the absolute time of the first message (once one was read)."""
        if self._origin is None or self.time_name is None:
            return []
        return [
            f"times are header.stamp in seconds since the first message, stamped "
            f"{iso_utc(self._origin)} ({self._origin} ns since the epoch)"
        ]

    def parse(self, text: str) -> tuple[pd.DataFrame, InputError | DataError | None]:
        """The rows of the complete lines of ``text`` before the first bad one, and its error
        (a caller checks the rows before it first: an earlier bad sample is reported first)."""
        import pandas as pd

        text, row, names = data_lines(text), self.rows + 1, self.dialect.names
        counts = field_counts(text, ",")
        self.rows += counts.size
        n = _first(counts != len(names))
        error: InputError | DataError | None = None
        if n < counts.size:
            one = counts[n] == 1
            error = InputError(
                f"{self.source}: row {row + n} has {counts[n]} comma-separated "
                f"{'field' if one else 'fields'}, which {'does' if one else 'do'} not fit "
                f"{self.msgtype} (its {len(names)} fields: {cut_list(list(names), 80)}); "
                f"{self._check_type}"
            )
            text = "\n".join(text.split("\n", n)[:n]) + "\n"
        cells = parse_columns(text, self.dialect, source=self.source, first_row=row)
        y_cells = cells[self._at]
        if self._type == "bool":
            y_cells = [_BOOLS.get(c, c) for c in y_cells]
        y = typed(y_cells, decimal_comma=False)
        if not isinstance(y, np.ndarray):  # the sample checks say which cell is no number
            y = pd.Series(y_cells, dtype=object)
        elif self._type == "float32":
            y = y.astype(np.float32)  # rclpy prints float32 as numpy does: the nearest
        columns = {self.signal_name: y}
        if self.time_name is not None:
            sec, nanosec = (_ints(cells[k]) for k in self._stamp)
            wrong = (sec < -(2**31)) | (sec >= 2**31) | (nanosec < 0) | (nanosec >= 2**32)
            if (bad := _first(wrong)) < n:
                n, (sec_text, nanosec_text) = bad, (cells[k][bad] for k in self._stamp)
                error = DataError(
                    f"{self.source}: row {row + n}: header.stamp is sec {quote(sec_text)}, "
                    f"nanosec {quote(nanosec_text)}, not a ROS 2 time (sec is an int32, nanosec "
                    f"a uint32); {self._check_type}"
                )
            ns = sec[:n] * 10**9 + nanosec[:n]
            if self._origin is None and n:
                self._origin = int(ns[0])
            # exact integers, one rounding
            columns = {self.time_name: (ns - (self._origin or 0)) / 1e9, **columns}
        return pd.DataFrame({k: v[:n] for k, v in columns.items()}), error


def read_ros2_csv(data: bytes | str, request: SignalRequest, *, source: str) -> Signal:
    """The field ``request.signal`` of a whole ``ros2 topic echo --csv`` log (or its text)."""
    text = decode_log(data, source=source) if isinstance(data, bytes) else data
    parser = Ros2CsvParser(request, source=source)
    frame, error = parser.parse(text)
    if error is not None:
        # Samples before the bad line may hold an earlier error: it wins, as in a stream.
        SampleBuilder(parser.request, source=source).add_frame(frame)
        raise error
    if not parser.rows:
        raise InputError(f"{source} {_NO_LINES}")
    signal = signal_from_frame(frame, parser.request, source=source)
    notes = parser.notes()
    return replace(signal, notes=(*notes, *signal.notes)) if notes else signal


class Ros2CsvStream(LineInput):
    """``ros2 topic echo --csv`` chunk by chunk (``--stream``), read as :func:`read_ros2_csv`."""

    def __init__(self, raw: BinaryIO, request: SignalRequest, *, source: str = "<stdin>") -> None:
        super().__init__(raw, request, source=source)
        self._parser = Ros2CsvParser(request, source=source)
        self._builder = SampleBuilder(self._parser.request, source=source)
        self.signal_name = self._parser.signal_name
        self.time_name = self._parser.time_name

    @property
    def notes(self) -> list[str]:
        """How the data were read, as the whole log's reading says it."""
        return [*self._parser.notes(), *self._builder.notes]

    def chunks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Yield ``(t, y)`` float64 arrays, one per block of complete lines."""
        for block in self.blocks():
            frame, error = self._parser.parse(decode(block))
            if len(frame):
                s = self._builder.add_frame(frame)
                yield s.t, s.y
            if error is not None:
                raise error
        if not self._parser.rows:
            raise InputError(f"{self.source} {_NO_LINES}")
        self._builder.check_length()


class Ros2CsvReader(BaseReader):
    """``ros2 topic echo --csv`` output."""

    name = "ros2_csv"
    stream = Ros2CsvStream
    kind = "ros2 topic echo --csv output"

    def read_signal_outcomes(
        self, source: Path | BinaryIO, requests: Sequence[SignalRequest]
    ) -> list[SignalOutcome]:
        """Several fields, each as read alone, the input read and decoded once."""
        name = source_name(source)
        try:
            text = decode_log(read_bytes(source), source=name)
        except VibtoolError as exc:
            return [SignalOutcome(error=exc) for _ in requests]
        return [attempt(partial(read_ros2_csv, text, r, source=name)) for r in requests]
